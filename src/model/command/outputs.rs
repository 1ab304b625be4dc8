//! Reading a run's outputs back: a JSON path, a `key = value` file or a regular expression.

use super::*;

/// How one output is read, as written: exactly one of `json`, `key_value`, `regex`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OutputSpec {
    #[serde(default)]
    pub(super) json: Option<String>,
    #[serde(default)]
    pub(super) key_value: Option<String>,
    #[serde(default)]
    pub(super) regex: Option<String>,
    /// For `regex`: the file searched (default: the commands' stdout).
    #[serde(default)]
    pub(super) file: Option<String>,
    /// For `json` (a dotted path) and `key_value`: the key (default: the output's name).
    #[serde(default)]
    pub(super) key: Option<String>,
}

/// A validated output reader.
#[derive(Debug, Clone)]
pub(super) enum Reader {
    Json { file: String, path: Vec<String> },
    KeyValue { file: String, key: String },
    /// The last match's first capture group (a log prints a value many times; the last is final).
    Regex { file: Option<String>, re: regex::Regex, pattern: String },
}

pub(super) fn reader(spec: &OutputSpec, name: &str) -> Result<Reader, String> {
    let key = spec.key.clone().unwrap_or_else(|| name.to_string());
    match (&spec.json, &spec.key_value, &spec.regex) {
        (Some(f), None, None) if spec.file.is_none() => {
            Ok(Reader::Json { file: f.clone(), path: key.split('.').map(String::from).collect() })
        }
        (None, Some(f), None) if spec.file.is_none() => Ok(Reader::KeyValue { file: f.clone(), key }),
        (None, None, Some(p)) if spec.key.is_none() => {
            let re = regex::Regex::new(p).map_err(|e| format!("regex {p:?} does not compile: {e}"))?;
            if re.captures_len() < 2 {
                return Err(format!("regex {p:?} has no capture group; expected one, around the number"));
            }
            Ok(Reader::Regex { file: spec.file.clone(), re, pattern: p.clone() })
        }
        _ => Err("expected exactly one of json = \"FILE\" (with key), key_value = \"FILE\" (with key), or regex = \"PATTERN\" (with file, default stdout)".into()),
    }
}

impl Reader {
    pub(super) fn source(&self) -> String {
        match self {
            Reader::Json { file, .. } | Reader::KeyValue { file, .. } => file.clone(),
            Reader::Regex { file: Some(f), .. } => f.clone(),
            Reader::Regex { file: None, .. } => "stdout".into(),
        }
    }

    pub(super) fn expected(&self) -> String {
        match self {
            Reader::Json { path, .. } => format!("a JSON object with a number at {}", path.join(".")),
            Reader::KeyValue { key, .. } => format!("a line `{key} = NUMBER`"),
            Reader::Regex { pattern, .. } => format!("a match of /{pattern}/ whose first group is a number"),
        }
    }
}

/// The raw text of one output.
pub(super) fn read_output(r: &Reader, dir: &Path) -> Result<String, String> {
    let read = |f: &str| fs::read_to_string(dir.join(f)).map_err(|e| format!("cannot read {f}: {e}"));
    match r {
        Reader::Json { file, path } => {
            let v: serde_json::Value = serde_json::from_str(&read(file)?).map_err(|e| format!("not JSON: {e}"))?;
            let mut at = &v;
            for k in path {
                at = at.get(k).ok_or(format!("no key {k:?}"))?;
            }
            match at {
                serde_json::Value::Number(n) => Ok(n.to_string()),
                serde_json::Value::String(s) => Ok(s.clone()),
                serde_json::Value::Null => Ok("nan".into()),
                other => Err(format!("found {other}")),
            }
        }
        Reader::KeyValue { file, key } => {
            let text = read(file)?;
            text.lines()
                .rev()
                .filter_map(|l| l.split_once('=').or_else(|| l.split_once(':')))
                .find(|(k, _)| k.trim() == key)
                .map(|(_, v)| v.trim().to_string())
                .ok_or(format!("no line {key} = ..."))
        }
        Reader::Regex { file, re, .. } => {
            let text = read(file.as_deref().unwrap_or("stdout.txt"))?;
            re.captures_iter(&text)
                .last()
                .and_then(|c| c.get(1))
                .map(|m| m.as_str().to_string())
                .ok_or("no match".to_string())
        }
    }
}

pub(super) fn parse_number(s: &str) -> Option<f64> {
    let s = s.trim().trim_matches('"');
    match s.to_ascii_lowercase().as_str() {
        "nan" | "null" => Some(f64::NAN),
        _ => s.parse().ok(),
    }
}
