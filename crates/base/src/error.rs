//! Bad input: one error type that names the file, the field and what is allowed.
//!
//! Anything a user wrote wrong (a study or scene file, a `--set`, a flag) becomes an
//! [`InputError`]; the CLI prints it on one line and exits with code 2, before anything is written.

use std::fmt;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file the bad value came from, if any (a `--set` on the command line has none).
    pub file: Option<PathBuf>,
    /// The field, in the dotted form a user writes it (`pp.restitution`, `design.n`).
    pub field: String,
    /// What is wrong and what is allowed, e.g. `1.2 is outside the allowed range (0, 1]`.
    pub message: String,
}

impl InputError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        InputError { file: None, field: field.into(), message: message.into() }
    }

    /// The same error, attributed to `file`.
    pub fn in_file(mut self, file: &Path) -> Self {
        self.file = Some(file.to_path_buf());
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}: ", file.display())?;
        }
        if self.field.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for InputError {}

/// The closest of `candidates` to `name` by edit distance, for "did you mean" hints.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (levenshtein(name, c), c))
        .filter(|(d, c)| *d <= (c.len().max(name.len()) / 2).max(2))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_suggests_close_names_only() {
        let names = ["pp.restitution", "pp.static_friction_deg", "pw.restitution"];
        assert_eq!(nearest("pp.restitucion", names), Some("pp.restitution"));
        assert_eq!(nearest("pw.restitutio", names), Some("pw.restitution"));
        assert_eq!(nearest("gravity", names), None);
    }

    #[test]
    fn display_names_file_and_field() {
        let e = InputError::new("pp.restitution", "1.2 is outside the allowed range (0, 1]")
            .in_file(Path::new("studies/x.toml"));
        assert_eq!(e.to_string(), "studies/x.toml: pp.restitution: 1.2 is outside the allowed range (0, 1]");
    }
}
