//! Templates: text with `{name}` placeholders, rendered with numbers that read back exactly.

use super::*;

/// A piece of a template: literal text or a placeholder.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Piece {
    Text(String),
    /// A placeholder and the line it is on (for errors).
    Slot(String, usize),
}

#[derive(Debug, Clone)]
pub(super) struct Template {
    /// The file name in the run folder.
    pub(super) name: String,
    pub(super) pieces: Vec<Piece>,
}

/// Splits a template into text and `{name}` placeholders. `{{` and `}}` are literal braces, and
/// `${...}` (shell, LAMMPS and LIGGGHTS variables) passes through untouched.
pub(super) fn parse_template(text: &str) -> Result<Vec<Piece>, String> {
    let mut pieces = Vec::new();
    let mut lit = String::new();
    let mut chars = text.char_indices().peekable();
    let line_of = |i: usize| text[..i].matches('\n').count() + 1;
    while let Some((i, c)) = chars.next() {
        match c {
            '$' if chars.peek().is_some_and(|&(_, n)| n == '{') => {
                let end = text[i..].find('}').ok_or(format!("line {}: unclosed ${{", line_of(i)))?;
                lit.push_str(&text[i..i + end + 1]);
                while chars.peek().is_some_and(|&(j, _)| j <= i + end) {
                    chars.next();
                }
            }
            '{' if chars.peek().is_some_and(|&(_, n)| n == '{') => {
                chars.next();
                lit.push('{');
            }
            '}' if chars.peek().is_some_and(|&(_, n)| n == '}') => {
                chars.next();
                lit.push('}');
            }
            '{' => {
                let end = text[i..].find('}').ok_or(format!("line {}: unclosed {{ (write {{{{ for a literal brace)", line_of(i)))?;
                let name = &text[i + 1..i + end];
                if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.') {
                    return Err(format!(
                        "line {}: {{{name}}} is not a placeholder; expected {{name}} with letters, digits, '_' and '.' (write {{{{ for a literal brace)",
                        line_of(i)
                    ));
                }
                if !lit.is_empty() {
                    pieces.push(Piece::Text(std::mem::take(&mut lit)));
                }
                pieces.push(Piece::Slot(name.to_string(), line_of(i)));
                while chars.peek().is_some_and(|&(j, _)| j <= i + end) {
                    chars.next();
                }
            }
            '}' => return Err(format!("line {}: a lone }} (write }}}} for a literal brace)", line_of(i))),
            _ => lit.push(c),
        }
    }
    if !lit.is_empty() {
        pieces.push(Piece::Text(lit));
    }
    Ok(pieces)
}

pub(super) fn render(pieces: &[Piece], values: &BTreeMap<String, String>) -> String {
    pieces
        .iter()
        .map(|p| match p {
            Piece::Text(t) => t.as_str(),
            // Every placeholder was checked against the known names when the model was built.
            Piece::Slot(s, _) => values.get(s).map(String::as_str).unwrap_or("nan"),
        })
        .collect()
}

/// The shortest text that reads back as exactly `v` (Rust's `{:e}` round-trips), in a form every
/// simulator's parser takes; whole numbers are written as integers.
pub(super) fn format_number(v: f64) -> String {
    if v.is_finite() && v == v.trunc() && v.abs() < 1e15 {
        format!("{v:.0}") // a count stays an integer (LAMMPS refuses `800.0` atoms)
    } else if (1e-5..1e15).contains(&v.abs()) {
        format!("{v}") // shortest round-trip decimal: 0.809, 3.5e-1 would read badly
    } else {
        format!("{v:e}") // shortest round-trip with an exponent: 1e-9, not 0.000000001
    }
}

/// A seed in `[1, 2^31 - 1]`, for codes that take a positive 32-bit seed (LAMMPS).
pub(super) fn seed31(seed: u64) -> u64 {
    seed % 0x7FFF_FFFF + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn templates_split_into_text_and_placeholders() {
        let p = parse_template("a {pp.restitution} b {{x}} ${lmp} $x {seed}").unwrap();
        assert_eq!(
            p,
            vec![
                Piece::Text("a ".into()),
                Piece::Slot("pp.restitution".into(), 1),
                Piece::Text(" b {x} ${lmp} $x ".into()),
                Piece::Slot("seed".into(), 1),
            ]
        );
        assert!(parse_template("x {a b}").unwrap_err().contains("line 1"));
        assert!(parse_template("x\n{oops").unwrap_err().contains("line 2"));
        assert!(parse_template("x }").is_err());
    }

    #[test]
    fn numbers_render_so_they_read_back_exactly() {
        for v in [0.809, 2.0e8, 1.0e-9, 1.0 / 3.0, 35.5, 0.0, -2.5e-17, 7.0] {
            let s = format_number(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{v} -> {s}");
        }
        assert_eq!(format_number(2.0e8), "200000000");
        assert_eq!(format_number(800.0), "800");
    }
}
