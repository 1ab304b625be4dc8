//! The docs against the repository: every figure in docs/findings.md, in the README's headline
//! and in a topic page's `<!-- checked -->` blocks is checked against the committed result it cites, every repository path and `#anchor` cited in
//! README.md and docs/*.md exists, and docs/studies.md's table of shipped studies matches studies/
//! (its runs as `uq plan` counts them) and results/.
//!
//! A figure cites its source in an HTML comment right after it (invisible in the rendered page):
//!
//! ```text
//! mean 36.16 [35.80, 36.52]<!--= results/table2/placement: /distribution/angle_deg/mean;
//!     /distribution/angle_deg/mean_lo; /distribution/angle_deg/mean_hi -->
//! ```
//!
//! (on one line in a page). The sources, separated by `;`, bind in order to the numbers printed
//! since the previous annotation on the same line; their count must match. A source is a JSON
//! pointer into a file, or an arithmetic of such pointers and literals (`a / b`, `a * 100`,
//! `a ^ 0.5`, evaluated left to right; the operators stand between spaces). `FILE:` at the start
//! names the default file of pointers that begin with `/`; a pointer may name its own as
//! `FILE#/pointer`. A
//! folder means its `summary/summary.json`; a `.json` or `.toml` path is read as it is (TOML as its
//! JSON form). `FOLDER#/rows/...` is the folder's finished runs as `uq status --rows` prints them.
//! On an array a segment may select (`key=value`: the first element with it; `?key=value`,
//! `?key!=value`: all of them), sort (`sort:field`) or aggregate (`count`, `min:field`, `max:`,
//! `mean:`, `sum:`).
//! A printed figure matches when its source rounds to it: |printed - source| <= half a unit of
//! its last printed digit.
//!
//! Not figures, so not annotated: numbers inside code (fenced or `inline`), link targets, other
//! HTML comments' insides and headings, numbers glued to a preceding letter, `_`, `^` or `.`
//! (`S1`, `n_c`, `R^2`), and the names in [`NAMES`].

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;

/// Numbers that are part of a name, not a figure: the study's tables, a standard, a kernel, and
/// the levels of intervals (a setting of the estimator, named with each interval).
const NAMES: &[&str] = &[
    "table 1",
    "table-1",
    "table 2",
    "table-2",
    "Table 1",
    "Table 2",
    "V&V 20",
    "Matérn 5/2",
    "Ferson et al. 2008",
    "95 %",
    "90 %",
];

/// Paths a command writes, cited in the docs as where to find its output; not committed.
const WRITTEN_BY_COMMANDS: &[&str] = &[
    "results/quick",             // `uq study studies/quick.toml`, the README's main command
    "results/table2-parameters", // `uq plan studies/table2-parameters.toml` without `--out` (docs/external.md)
    "results/table2-engines",    // the comparison docs/external.md writes
    "target/debug/uq",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

// ---------------------------------------------------------------------------------------------
// Figures

/// A number as printed: its value and half a unit of its last digit.
#[derive(Debug, Clone, Copy)]
struct Printed {
    value: f64,
    half_unit: f64,
    /// byte offset of its first digit (or sign) in the scanned text
    at: usize,
    /// byte offset just after its last digit
    end: usize,
}

/// Blanks out what is not prose (inline code, link targets, names), keeping byte offsets.
fn prose(line: &str) -> String {
    let mut out: Vec<u8> = line.as_bytes().to_vec();
    let blank = |out: &mut Vec<u8>, a: usize, b: usize| {
        for c in &mut out[a..b] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
    };
    // inline code
    let mut i = 0;
    while let Some(a) = line[i..].find('`').map(|k| k + i) {
        let Some(b) = line[a + 1..].find('`').map(|k| k + a + 1) else {
            break;
        };
        blank(&mut out, a, b + 1);
        i = b + 1;
    }
    // link targets
    let mut i = 0;
    while let Some(a) = line[i..].find("](").map(|k| k + i) {
        let Some(b) = line[a..].find(')').map(|k| k + a) else {
            break;
        };
        blank(&mut out, a, b + 1);
        i = b + 1;
    }
    for name in NAMES {
        let mut i = 0;
        while let Some(a) = line[i..].find(name).map(|k| k + i) {
            blank(&mut out, a, a + name.len());
            i = a + name.len();
        }
    }
    String::from_utf8(out).expect("blanking keeps UTF-8: only whole ASCII-delimited spans")
}

/// The figures printed in a stretch of prose.
fn numbers(text: &str, base: usize) -> Vec<Printed> {
    let b = text.as_bytes();
    let glued = |c: u8| c.is_ascii_alphanumeric() || c == b'_' || c == b'^' || c == b'.';
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if !b[i].is_ascii_digit() || (i > 0 && glued(b[i - 1])) {
            // skip the rest of a glued token's digits
            if b[i].is_ascii_digit() {
                while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                    i += 1;
                }
            } else {
                i += 1;
            }
            continue;
        }
        let start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        let mut decimals = 0i32;
        if i + 1 < b.len() && b[i] == b'.' && b[i + 1].is_ascii_digit() {
            i += 1;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
                decimals += 1;
            }
        }
        let mut exponent = 0i32;
        let mut end = i;
        if i + 1 < b.len() && b[i] == b'e' {
            let mut j = i + 1;
            if j < b.len() && (b[j] == b'-' || b[j] == b'+') {
                j += 1;
            }
            let k = j;
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            if j > k {
                exponent = text[i + 1..j].parse().expect("digits");
                end = j;
            }
        }
        let mantissa: f64 = text[start..i].parse().expect("digits");
        // a sign, unless the dash joins a range (`1.2-5`) or a word
        let (negative, at) = if start >= 1 && b[start - 1] == b'-' {
            let before = if start >= 2 { b[start - 2] } else { b' ' };
            (
                !(before.is_ascii_alphanumeric() || before == b')' || before == b']'),
                start - 1,
            )
        } else if start >= 3 && text.get(start - 3..start) == Some("−") {
            (true, start - 3)
        } else {
            (false, start)
        };
        let value = mantissa * 10f64.powi(exponent) * if negative { -1.0 } else { 1.0 };
        out.push(Printed {
            value,
            half_unit: 0.5 * 10f64.powi(exponent - decimals),
            at: base + at,
            end: base + end,
        });
        i = end.max(i);
    }
    out
}

/// One source expression evaluated against the repository.
fn evaluate(expr: &str, default_file: Option<&str>, cache: &mut Sources) -> Result<f64, String> {
    let tokens: Vec<&str> = expr.split_whitespace().collect();
    if tokens.is_empty() || tokens.len() % 2 == 0 {
        return Err(format!("`{expr}`: not an operand (op operand)* expression"));
    }
    let mut acc = operand(tokens[0], default_file, cache)?;
    for pair in tokens[1..].chunks(2) {
        let x = operand(pair[1], default_file, cache)?;
        acc = match pair[0] {
            "+" => acc + x,
            "-" => acc - x,
            "*" => acc * x,
            "/" => acc / x,
            "^" => acc.powf(x),
            op => return Err(format!("`{expr}`: unknown operator `{op}`")),
        };
    }
    Ok(acc)
}

fn operand(token: &str, default_file: Option<&str>, cache: &mut Sources) -> Result<f64, String> {
    if let Ok(x) = token.parse::<f64>() {
        return Ok(x);
    }
    let (file, pointer) = match token.split_once('#') {
        Some((f, p)) => (f, p),
        None if token.starts_with('/') => (
            default_file.ok_or_else(|| format!("`{token}`: no file named for it"))?,
            token,
        ),
        None => return Err(format!("`{token}`: neither a number nor FILE#/pointer")),
    };
    let (doc, rest) = match pointer.strip_prefix("/rows") {
        Some(rest) => (cache.rows(file)?, rest),
        None => (cache.load(file)?, pointer),
    };
    let mut at = doc.clone();
    for segment in rest.split('/').skip(1) {
        at = step(&at, segment).ok_or_else(|| format!("{file}#{pointer}: no `{segment}` there"))?;
    }
    at.as_f64()
        .ok_or_else(|| format!("{file}#{pointer}: not a number ({at})"))
}

/// A field as the text a selector compares with: strings bare, anything else as JSON (`null`).
fn as_text(v: Option<&Value>) -> String {
    match v {
        Some(Value::String(s)) => s.clone(),
        Some(x) => x.to_string(),
        None => "null".into(),
    }
}

/// One pointer segment. On an array, besides an index: `key=value` (the first element whose
/// field is that), `?key=value` / `?key!=value` (the elements that match), `sort:field`
/// (ascending), `count`, and `min:` / `max:` / `mean:` / `sum:field`.
fn step(at: &Value, segment: &str) -> Option<Value> {
    match at {
        Value::Object(m) => m.get(segment).cloned(),
        Value::Array(a) => {
            let field = |e: &Value, f: &str| e.get(f).and_then(Value::as_f64);
            if let Some(filter) = segment.strip_prefix('?') {
                let (k, v, keep) = match filter.split_once("!=") {
                    Some((k, v)) => (k, v, false),
                    None => {
                        let (k, v) = filter.split_once('=')?;
                        (k, v, true)
                    }
                };
                return Some(Value::Array(
                    a.iter().filter(|e| (as_text(e.get(k)) == v) == keep).cloned().collect(),
                ));
            }
            if let Some(f) = segment.strip_prefix("sort:") {
                let mut v: Vec<Value> = a.iter().filter(|e| field(e, f).is_some()).cloned().collect();
                v.sort_by(|x, y| field(x, f).unwrap().total_cmp(&field(y, f).unwrap()));
                return Some(Value::Array(v));
            }
            if segment == "count" {
                return Some(Value::from(a.len()));
            }
            if let Some((agg, f)) = segment.split_once(':') {
                let xs: Vec<f64> = a.iter().filter_map(|e| field(e, f)).collect();
                let sum: f64 = xs.iter().sum();
                let x = match agg {
                    "min" => xs.iter().copied().reduce(f64::min)?,
                    "max" => xs.iter().copied().reduce(f64::max)?,
                    "sum" => sum,
                    "mean" if !xs.is_empty() => sum / xs.len() as f64,
                    _ => return None,
                };
                return Some(Value::from(x));
            }
            match segment.split_once('=') {
                Some((k, v)) => a.iter().find(|e| as_text(e.get(k)) == v).cloned(),
                None => a.get(segment.parse::<usize>().ok()?).cloned(),
            }
        }
        _ => None,
    }
}

#[derive(Default)]
struct Sources {
    files: BTreeMap<String, Value>,
}

impl Sources {
    /// A folder's finished runs, one object a row, as `uq status DIR --rows` prints them (the
    /// row that counts for each run: the shell's own reading, so no Parquet reader here).
    fn rows(&mut self, folder: &str) -> Result<&Value, String> {
        let key = format!("{folder}#rows");
        if !self.files.contains_key(&key) {
            let out = std::process::Command::new(env!("CARGO_BIN_EXE_uq"))
                .args(["status", folder, "--rows"])
                .current_dir(root())
                .output()
                .map_err(|e| format!("uq status {folder} --rows: {e}"))?;
            if !out.status.success() {
                return Err(format!(
                    "uq status {folder} --rows: {}",
                    String::from_utf8_lossy(&out.stderr)
                ));
            }
            let rows: Result<Vec<Value>, _> = String::from_utf8_lossy(&out.stdout)
                .lines()
                .map(serde_json::from_str)
                .collect();
            self.files.insert(
                key.clone(),
                Value::Array(rows.map_err(|e| format!("{folder} rows: {e}"))?),
            );
        }
        Ok(&self.files[&key])
    }

    fn load(&mut self, file: &str) -> Result<&Value, String> {
        if !self.files.contains_key(file) {
            let path = if file.ends_with(".json") || file.ends_with(".toml") {
                root().join(file)
            } else {
                root().join(file).join("summary/summary.json")
            };
            let text = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let value: Value = if file.ends_with(".toml") {
                toml::from_str(&text).map_err(|e| format!("{file}: {e}"))?
            } else {
                serde_json::from_str(&text).map_err(|e| format!("{file}: {e}"))?
            };
            self.files.insert(file.to_string(), value);
        }
        Ok(&self.files[file])
    }
}

/// Every problem with the figures of one line; empty when each has a source it rounds from.
fn check_line(line: &str, cache: &mut Sources) -> Vec<String> {
    let text = prose(line);
    let mut problems = Vec::new();
    let mut from = 0;
    loop {
        let Some(open) = text[from..].find("<!--").map(|k| k + from) else {
            break;
        };
        let Some(close) = text[open..].find("-->").map(|k| k + open) else {
            problems.push("an unclosed HTML comment".into());
            return problems;
        };
        let body = &line[open + 4..close];
        let printed = numbers(&text[from..open], from);
        if let Some(annotation) = body.strip_prefix('=') {
            let (default_file, list) = match annotation.trim().split_once(": ") {
                Some((f, rest)) => (Some(f.trim()), rest),
                None => (None, annotation),
            };
            let sources: Vec<&str> = list.split(';').map(str::trim).filter(|s| !s.is_empty()).collect();
            if sources.len() != printed.len() {
                problems.push(format!(
                    "{} figure(s) before `<!--{body}-->` but {} source(s): {:?}",
                    printed.len(),
                    sources.len(),
                    printed
                        .iter()
                        .map(|p| &line[p.at..])
                        .map(|s| s.chars().take(12).collect::<String>())
                        .collect::<Vec<_>>()
                ));
            } else {
                for (p, src) in printed.iter().zip(&sources) {
                    match evaluate(src, default_file, cache) {
                        Ok(x) if (p.value - x).abs() <= p.half_unit * (1.0 + 1e-9) + 1e-12 => {}
                        Ok(x) => problems.push(format!(
                            "`{}` is printed as {} but its source `{src}` is {x}",
                            line[p.at..].chars().take(10).collect::<String>(),
                            p.value
                        )),
                        Err(e) => problems.push(e),
                    }
                }
            }
        } else {
            for p in printed {
                problems.push(unsourced(line, p));
            }
        }
        from = close + 3;
    }
    for p in numbers(&text[from..], from) {
        problems.push(unsourced(line, p));
    }
    problems
}

fn unsourced(line: &str, p: Printed) -> String {
    format!(
        "a figure without a source: `{}`",
        line[p.at..].chars().take(16).collect::<String>()
    )
}

/// The lines whose figures are checked: the page's prose outside code blocks and headings.
fn checked_lines(page: &str) -> Vec<(usize, &str)> {
    let mut in_code = false;
    let mut out = Vec::new();
    for (i, line) in page.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code || line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        // a comment alone on a line is a marker (`<!-- headline -->`), not prose
        if line.trim_start().starts_with("<!--")
            && !line.trim_start().starts_with("<!--=")
            && line.trim_end().ends_with("-->")
            && line.matches("<!--").count() == 1
        {
            continue;
        }
        out.push((i + 1, line));
    }
    out
}

fn check_page(name: &str, page: &str) -> Vec<String> {
    let mut cache = Sources::default();
    let mut problems = Vec::new();
    for (n, line) in checked_lines(page) {
        for p in check_line(line, &mut cache) {
            problems.push(format!("{name}:{n}: {p}"));
        }
    }
    problems
}

/// The lines of each `<!-- checked -->` ... `<!-- /checked -->` block of a page, joined: a topic
/// page's figures that come from a committed benchmark output, checked as findings' are.
fn checked_blocks(page: &str) -> String {
    let mut out = Vec::new();
    let mut inside = false;
    for line in page.lines() {
        match line.trim() {
            "<!-- checked -->" => inside = true,
            "<!-- /checked -->" => inside = false,
            _ if inside => out.push(line),
            _ => {}
        }
    }
    assert!(!inside, "a `<!-- checked -->` block without its end");
    out.join("\n")
}

#[test]
fn every_figure_in_a_checked_block_of_the_docs_matches_its_source() {
    let mut blocks = 0;
    for entry in fs::read_dir(root().join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            let name = format!("docs/{}", path.file_name().unwrap().to_string_lossy());
            let block = checked_blocks(&read(&name));
            blocks += usize::from(!block.is_empty());
            let problems = check_page(&name, &block);
            assert!(problems.is_empty(), "{}", problems.join("\n"));
        }
    }
    // docs/performance.md's memory table is one; a marker lost in an edit must not pass unseen
    assert!(blocks >= 1, "no checked block in docs/*.md");
}

/// The README's headline: the lines between its two markers.
fn headline(readme: &str) -> String {
    let a = readme
        .find("<!-- headline -->")
        .expect("README.md has a `<!-- headline -->` marker");
    let b = readme
        .find("<!-- /headline -->")
        .expect("README.md has a `<!-- /headline -->` marker");
    readme[a..b].lines().skip(1).collect::<Vec<_>>().join("\n")
}

#[test]
fn every_figure_in_findings_matches_its_source() {
    let problems = check_page("docs/findings.md", &read("docs/findings.md"));
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn every_figure_in_the_readme_headline_matches_its_source() {
    let readme = read("README.md");
    let head = headline(&readme);
    let lines = head.lines().filter(|l| !l.trim().is_empty()).count();
    assert!(lines <= 15, "the headline is {lines} lines, at most 15");
    let problems = check_page("README.md headline", &head);
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    for item in head.lines().filter(|l| l.starts_with("- ")) {
        assert!(item.contains("]("), "a headline item without its link: {item}");
    }
}

const MEAN: &str = "/distribution/angle_deg/mean";

#[test]
fn the_checker_accepts_a_figure_that_rounds_from_its_source() {
    let mut c = Sources::default();
    // the placement study's mean is 36.1642
    for line in [
        format!("mean 36.16<!--= results/table2/placement: {MEAN} -->"),
        format!("mean 36.2<!--= results/table2/placement#{MEAN} --> deg"),
        format!("mean 36<!--= results/table2/placement: {MEAN} -->"),
        format!("n = 48 and E = -4.74<!--= results/table2/placement: /distribution/angle_deg/n; /validation/E -->"),
        "1.8 times<!--= results/table2/parameters#/distribution/angle_deg/sd / results/table2/placement#/distribution/angle_deg/sd -->".to_string(),
        "the second mean 36.14<!--= results/table2/summary/summary.json: /table2/reference=table2-parameters/mean/value -->".into(),
        "seed 2001<!--= results/table2/placement/study.toml#/seed --> in S1 and n_c, table 2, `0.5`".into(),
    ] {
        assert_eq!(check_line(&line, &mut c), Vec::<String>::new(), "{line}");
    }
}

#[test]
fn the_checker_rejects_a_changed_figure_a_missing_source_and_a_miscount() {
    let mut c = Sources::default();
    for line in [
        format!("mean 36.17<!--= results/table2/placement: {MEAN} -->"),
        format!("mean 36.1<!--= results/table2/placement: {MEAN} -->"),
        format!("mean -36.16<!--= results/table2/placement: {MEAN} -->"),
        "mean 36.16 with no source".to_string(),
        format!("36.16 and 48<!--= results/table2/placement: {MEAN} -->"),
        format!("36.16<!--= results/table2/placement: {MEAN} --> and then 48 unsourced"),
        "36.16<!--= results/table2/placement: /distribution/angle_deg/no_such_field -->".into(),
        "36.16<!--= results/no-such-folder: /x -->".into(),
        "5 deg<!-- a plain comment is no source -->".into(),
    ] {
        assert!(!check_line(&line, &mut c).is_empty(), "accepted: {line}");
    }
}

/// The published page itself, with one digit of one of its figures changed, fails.
#[test]
fn a_findings_line_with_one_digit_changed_is_rejected() {
    let page = read("docs/findings.md");
    let mut c = Sources::default();
    let mut tried = 0;
    for (_, line) in checked_lines(&page)
        .into_iter()
        .filter(|(_, l)| l.contains("<!--="))
        .take(40)
    {
        let text = prose(line);
        let open = text.find("<!--").unwrap();
        let Some(first) = numbers(&text[..open], 0).into_iter().next() else {
            continue;
        };
        // the figure's last digit, moved by 5 so it cannot stay within half a unit
        let last = first.end - 1;
        let d = line.as_bytes()[last] - b'0';
        let changed = format!("{}{}{}", &line[..last], (d + 5) % 10, &line[last + 1..]);
        assert!(check_line(line, &mut c).is_empty(), "the page's own line fails: {line}");
        assert!(
            !check_line(&changed, &mut c).is_empty(),
            "accepted a changed figure: {changed}"
        );
        tried += 1;
    }
    assert!(tried >= 10, "only {tried} annotated lines in docs/findings.md");
}

// ---------------------------------------------------------------------------------------------
// Paths

/// The lines of a page outside its fenced code blocks.
fn prose_lines(page: &str) -> impl Iterator<Item = &str> {
    let mut in_code = false;
    page.lines().filter(move |line| {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            return false;
        }
        !in_code
    })
}

/// The targets of a line's markdown links, `[text](target)`, as written.
fn link_targets(line: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(a) = line[i..].find("](").map(|k| k + i) {
        let Some(b) = line[a..].find(')').map(|k| k + a) else {
            break;
        };
        out.push(line[a + 2..b].trim());
        i = b + 1;
    }
    out
}

/// Every repository path a page cites: its relative link targets (resolved against the page) and
/// the inline-code spans that start with a top-level folder of the repository.
fn cited_paths(page_rel: &str, page: &str) -> Vec<String> {
    let dir = Path::new(page_rel).parent().unwrap_or(Path::new(""));
    let tops = [
        "results/", "studies/", "docs/", "scripts/", "tests/", "src/", "crates/", "benches/", ".ci/",
    ];
    let mut out = Vec::new();
    for line in prose_lines(page) {
        for target in link_targets(line) {
            let target = target.split('#').next().unwrap_or("").trim();
            if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
                out.push(normalise(&dir.join(target)));
            }
        }
        let mut i = 0;
        while let Some(a) = line[i..].find('`').map(|k| k + i) {
            let Some(b) = line[a + 1..].find('`').map(|k| k + a + 1) else {
                break;
            };
            let span = &line[a + 1..b];
            i = b + 1;
            if !tops.iter().any(|t| span.starts_with(t)) || span.contains([' ', '<', '*', '$', '=']) {
                continue;
            }
            out.extend(expand_braces(span));
        }
    }
    out
}

/// The `#anchor`s a page links to, each with the page it names (resolved against the linking page).
fn cited_anchors(page_rel: &str, page: &str) -> Vec<(String, String)> {
    let dir = Path::new(page_rel).parent().unwrap_or(Path::new(""));
    let mut out = Vec::new();
    for line in prose_lines(page) {
        for target in link_targets(line) {
            if let Some((file, anchor)) = target.split_once('#') {
                if !file.contains("://") && (file.is_empty() || file.ends_with(".md")) {
                    let file = if file.is_empty() { page_rel.to_string() } else { normalise(&dir.join(file)) };
                    out.push((file, anchor.to_string()));
                }
            }
        }
    }
    out
}

/// The anchors GitHub gives a page's headings: lower case, punctuation dropped, spaces as `-`; a
/// repeated heading's later copies get `-1`, `-2`, ...
fn heading_anchors(page: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for line in prose_lines(page) {
        if !line.starts_with('#') {
            continue;
        }
        let text = line.trim_start_matches('#').trim();
        let slug: String = text
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let n = seen.entry(slug.clone()).or_insert(0);
        out.insert(if *n == 0 { slug.clone() } else { format!("{slug}-{n}") });
        *n += 1;
    }
    out
}

fn normalise(p: &Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir => {
                parts.pop();
            }
            std::path::Component::CurDir => {}
            c => parts.push(c.as_os_str().to_string_lossy().into_owned()),
        }
    }
    parts.join("/")
}

/// `results/numerics-{dt,rest}-reduced/` as the paths it names.
fn expand_braces(span: &str) -> Vec<String> {
    match (span.find('{'), span.find('}')) {
        (Some(a), Some(b)) if a < b => span[a + 1..b]
            .split(',')
            .flat_map(|alt| expand_braces(&format!("{}{}{}", &span[..a], alt, &span[b + 1..])))
            .collect(),
        _ => vec![span.trim_end_matches(['.', ',', ':']).to_string()],
    }
}

#[test]
fn every_path_cited_in_the_readme_and_docs_exists() {
    let mut pages = vec!["README.md".to_string()];
    let mut docs: Vec<String> = fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| format!("docs/{}", e.unwrap().file_name().to_string_lossy()))
        .filter(|p| p.ends_with(".md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    let mut missing = Vec::new();
    let mut seen = 0;
    for page in &pages {
        for path in cited_paths(page, &read(page)) {
            seen += 1;
            let written = WRITTEN_BY_COMMANDS
                .iter()
                .any(|w| path == *w || path.starts_with(&format!("{w}/")));
            if !written && !root().join(&path).exists() {
                missing.push(format!("{page}: {path}"));
            }
        }
    }
    assert!(seen > 50, "only {seen} cited paths found: the scan is broken");
    assert!(
        missing.is_empty(),
        "cited paths that do not exist:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_anchor_cited_in_the_readme_and_docs_exists() {
    let mut pages = vec!["README.md".to_string()];
    for e in fs::read_dir(root().join("docs")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".md") {
            pages.push(format!("docs/{name}"));
        }
    }
    let mut missing = Vec::new();
    let mut seen = 0;
    for page in &pages {
        for (file, anchor) in cited_anchors(page, &read(page)) {
            seen += 1;
            let Ok(target) = fs::read_to_string(root().join(&file)) else {
                continue; // a missing page is the path check's to report
            };
            if !heading_anchors(&target).contains(&anchor) {
                missing.push(format!("{page}: {file}#{anchor}"));
            }
        }
    }
    assert!(seen > 10, "only {seen} cited anchors found: the scan is broken");
    assert!(
        missing.is_empty(),
        "cited anchors with no such heading:\n{}",
        missing.join("\n")
    );
}

#[test]
fn anchors_are_made_as_github_makes_them() {
    let page =
        "# Findings\n## The V&V 20 statement\n```\n## not a heading\n```\n## Sources of spread\n## Sources of spread\n";
    let want: BTreeSet<String> = [
        "findings",
        "the-vv-20-statement",
        "sources-of-spread",
        "sources-of-spread-1",
    ]
    .map(String::from)
    .into();
    assert_eq!(heading_anchors(page), want);
    let links = cited_anchors(
        "README.md",
        "[a](docs/findings.md#sources-of-spread) [b](#findings) [c](https://x.org/#y)",
    );
    assert_eq!(
        links,
        vec![
            ("docs/findings.md".to_string(), "sources-of-spread".to_string()),
            ("README.md".to_string(), "findings".to_string())
        ]
    );
}

#[test]
fn the_path_scan_finds_links_code_spans_and_brace_groups() {
    let page = "see [it](../results/README.md#x) and `results/numerics-{dt,rest}-reduced/` but not `uq run DIR`";
    let got: BTreeSet<String> = cited_paths("docs/a.md", page).into_iter().collect();
    let want: BTreeSet<String> = [
        "results/README.md",
        "results/numerics-dt-reduced/",
        "results/numerics-rest-reduced/",
    ]
    .map(String::from)
    .into();
    assert_eq!(got, want);
}

// ---------------------------------------------------------------------------------------------
// The shipped studies

/// The rows of docs/studies.md's "Shipped studies" table: study file, model, runs, committed.
fn shipped_table() -> Vec<[String; 4]> {
    let page = read("docs/studies.md");
    let start = page
        .find("## Shipped studies")
        .expect("docs/studies.md has a `## Shipped studies` section");
    let section = &page[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |k| k + 3)];
    let mut rows = Vec::new();
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<String> = line
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_string())
            .collect();
        assert!(
            cells.len() >= 5,
            "a row of the shipped studies without five cells: {line}"
        );
        let last = cells.len() - 1;
        rows.push([
            cells[0].clone(),
            cells[1].clone(),
            cells[2].clone(),
            cells[last].clone(),
        ]);
    }
    rows
}

fn unquote(s: &str) -> &str {
    s.trim().trim_matches('`')
}

#[test]
fn the_shipped_studies_table_matches_studies_and_results() {
    let rows = shipped_table();
    let listed: Vec<String> = rows.iter().map(|r| unquote(&r[0]).to_string()).collect();
    let mut files: Vec<String> = fs::read_dir(root().join("studies"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".toml"))
        .collect();
    files.sort();
    let mut sorted = listed.clone();
    sorted.sort();
    assert_eq!(
        sorted, files,
        "docs/studies.md lists a study once for each studies/*.toml"
    );

    // the committed folders: every results/**/study.toml, by the study's name
    let mut committed: BTreeMap<String, String> = BTreeMap::new();
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() && p.file_name().is_some_and(|n| n != "runs" && n != "summary") {
                walk(&p, out);
            } else if p.file_name().is_some_and(|n| n == "study.toml") {
                out.push(p);
            }
        }
    }
    let mut found = Vec::new();
    walk(&root().join("results"), &mut found);
    for p in found {
        let v: toml::Value = toml::from_str(&fs::read_to_string(&p).unwrap()).unwrap();
        let folder = p
            .parent()
            .unwrap()
            .strip_prefix(root())
            .unwrap()
            .to_string_lossy()
            .into_owned();
        committed.insert(v["name"].as_str().unwrap().to_string(), folder);
    }

    let scratch = std::env::temp_dir().join(format!("uq-docs-studies-{}", std::process::id()));
    let mut problems = Vec::new();
    for [file, model, runs, folder] in &rows {
        let file = unquote(file);
        let study: toml::Value = toml::from_str(&read(&format!("studies/{file}"))).unwrap();
        let name = study["name"].as_str().unwrap();
        if unquote(model) != study["model"].as_str().unwrap() {
            problems.push(format!(
                "{file}: model `{}`, the file says `{}`",
                unquote(model),
                study["model"]
            ));
        }
        let calibration = study.get("calibrate").is_some();
        // a calibration writes its rounds under its folder: `<folder>/round-0`, ...
        let expected = committed.get(name).cloned().or_else(|| {
            let prefix = format!("{name}-round-");
            committed
                .iter()
                .find(|(n, _)| calibration && n.starts_with(&prefix))
                .map(|(_, f)| f.rsplit_once('/').unwrap().0.to_string())
        });
        let expected = expected.unwrap_or_else(|| "-".into());
        if unquote(folder) != expected {
            problems.push(format!(
                "{file}: committed `{}`, but results/ holds `{expected}`",
                unquote(folder)
            ));
        }
        let planned = if calibration {
            let r = &study["rounds"];
            r["max_rounds"].as_integer().unwrap() * r["runs_per_round"].as_integer().unwrap()
                + r["predictive_runs"].as_integer().unwrap()
        } else {
            // what `uq plan` freezes: the study's runs, counted by the planner itself
            let out = scratch.join(name);
            let status = std::process::Command::new(env!("CARGO_BIN_EXE_uq"))
                .args(["plan", &format!("studies/{file}"), "--out"])
                .arg(&out)
                .current_dir(root())
                .stdout(std::process::Stdio::null())
                .status()
                .unwrap();
            assert!(status.success(), "uq plan studies/{file} failed");
            let manifest: Value =
                serde_json::from_str(&fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
            manifest["n_runs"].as_i64().unwrap()
        };
        if runs.replace(' ', "") != planned.to_string() {
            problems.push(format!("{file}: {runs} runs, the plan has {planned}"));
        }
    }
    let _ = fs::remove_dir_all(&scratch);
    assert!(
        problems.is_empty(),
        "docs/studies.md, \"Shipped studies\":\n{}",
        problems.join("\n")
    );
}
