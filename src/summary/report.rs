//! The report: one document (headings, paragraphs, tables, figures) rendered twice, as Markdown
//! (figures linked from `figures/`) and as a self-contained HTML page (figures inlined as SVG).

use super::figures::Figure;
use crate::results::Results;
use super::tables::{QUANTILES, conf};
use super::{Estimate, Summary};
use crate::xml::escape;

/// A piece of the report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    Heading(usize, String),
    Paragraph(String),
    /// A header row and body rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// Index into the figures.
    Figure(usize),
}

/// A number for a table: four significant digits, `-` for a missing value.
pub fn num(v: f64) -> String {
    significant(v, 4)
}

/// `v` to `digits` significant digits (at least 1): plain between 1e-4 and 1e6, else with an
/// exponent; `-` for a missing value.
pub fn significant(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let digits = digits.max(1);
    let mag = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        let decimals = digits - 1;
        return format!("{v:.decimals$e}");
    }
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    format!("{v:.decimals$}")
}

/// `value [lo, hi]`.
pub(crate) fn with_interval(e: &Estimate) -> String {
    if e.lo.is_finite() && e.hi.is_finite() { format!("{} [{}, {}]", num(e.value), num(e.lo), num(e.hi)) } else { num(e.value) }
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or("-".into(), |v| v.to_string())
}

fn strs(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The report's blocks.
pub fn document(results: &Results, s: &Summary, figures: &[Figure]) -> Vec<Block> {
    use Block::*;
    let sel = &s.selection;
    let level = format!("{:.0} %", 100.0 * s.options.confidence);
    let mut doc = vec![Heading(1, format!("Summary of study `{}`", s.study))];
    let failed: Vec<String> = sel.failed_by_status.iter().map(|(k, v)| format!("{v} {k}")).collect();
    doc.push(Paragraph(format!(
        "Design: {}. Runs: {} planned, {} finished ({} ok, {} failed{}), {} pending. Used: {} runs; {}. Intervals: {level} bootstrap percentile intervals, {} resamples, seed {}.",
        sel.design.name(),
        sel.n_planned,
        sel.n_done,
        sel.n_ok,
        sel.n_failed,
        if failed.is_empty() { String::new() } else { format!(": {}", failed.join(", ")) },
        sel.n_pending,
        sel.n_used,
        sel.rule,
        s.options.bootstrap,
        s.seed
    )));
    if sel.n_pending > 0 {
        doc.push(Paragraph(format!("This study is not finished: {} of {} runs are still to run; figures below use the {} finished runs the design can use so far.", sel.n_pending, sel.n_planned, sel.n_used)));
    }

    doc.push(Heading(2, "Distribution (the table-2 layout)".into()));
    let header = strs(&["", "n", "min", "max", "mean", "sd"]);
    let mut rows = Vec::new();
    if let Some(v) = &s.validation {
        let fig = |label: String, f: &super::spec::Figures| {
            vec![label, opt(f.n), opt(f.min.map(num)), opt(f.max.map(num)), num(f.mean), num(f.sd)]
        };
        rows.push(fig(format!("experiment ({})", v.experiment.source), &v.experiment));
        if let Some(sim) = &v.study_simulation {
            rows.push(fig(format!("study simulation ({})", sim.source), sim));
        }
    }
    for d in s.distribution.iter().filter(|d| s.outputs.contains(&d.output)) {
        rows.push(vec![format!("uq `{}`", d.output), d.n.to_string(), num(d.min), num(d.max), with_interval(&d.mean), with_interval(&d.sd)]);
    }
    doc.push(Table(header, rows));
    doc.push(Paragraph(format!("uq's mean and sd carry {level} bootstrap intervals. Quantiles of every output:")));
    let mut header = strs(&["output", "n", "mean", "sd"]);
    header.extend(QUANTILES.iter().map(|(p, _)| format!("q{}", p * 100.0)));
    let rows = s
        .distribution
        .iter()
        .map(|d| {
            let mut r = vec![format!("`{}`", d.output), d.n.to_string(), num(d.mean.value), num(d.sd.value)];
            r.extend(d.quantiles.iter().map(|q| num(*q)));
            r
        })
        .collect();
    doc.push(Table(header, rows));

    if let Some(v) = &s.validation {
        doc.push(Heading(2, format!("Validation of `{}` against the experiment", v.output)));
        doc.push(Paragraph(format!(
            "The experiment is known by its summary figures only ({}); its distribution is assumed to be {}. The area metric (Ferson et al. 2008) is the area between uq's empirical CDF and that distribution's CDF, in the output's units.",
            v.experiment.source, v.assumption
        )));
        let u_num = match &v.u_num {
            Some(u) => format!("{}{}", num(u.value), u.source.as_ref().map(|s| format!(" ({s})")).unwrap_or_default()),
            None => "missing".into(),
        };
        let rows = vec![
            vec!["runs compared".into(), v.n.to_string()],
            vec!["simulation mean S (sd)".into(), format!("{} ({})", num(v.s), num(v.sd_s))],
            vec!["experiment mean D (sd)".into(), format!("{} ({})", num(v.d), num(v.experiment.sd))],
            vec!["(S - D) / sd_D".into(), with_interval(&v.mean_diff_sd)],
            vec!["variance ratio sd_S^2 / sd_D^2".into(), with_interval(&v.variance_ratio)],
            vec!["area metric".into(), with_interval(&v.area_metric)],
            vec!["V&V 20: E = S - D".into(), num(v.e)],
            vec!["u_num".into(), u_num],
            vec!["u_input".into(), num(v.u_input)],
            vec!["u_D = sd_D / sqrt(n_D)".into(), num(v.u_d)],
            vec![if v.u_num.is_some() { "u_val".into() } else { "u_val (without u_num, missing)".into() }, num(v.u_val)],
        ];
        doc.push(Table(strs(&["measure", "value"]), rows));
        let verdict = if v.e.abs() <= v.u_val {
            format!("|E| = {} is within u_val = {}: the model error cannot be told apart from the uncertainties at this level.", num(v.e.abs()), num(v.u_val))
        } else {
            format!("|E| = {} exceeds u_val = {}: the difference is larger than the stated uncertainties explain, an estimate of the model error.", num(v.e.abs()), num(v.u_val))
        };
        let placement_only = matches!(sel.design, super::selection::Design::Placement);
        doc.push(Paragraph(format!(
            "u_val = sqrt(u_num^2 + u_input^2 + u_D^2) (ASME V&V 20-2009). u_num, the numerical error, is epistemic (a lack of knowledge of one value); {} u_D, the standard uncertainty of the experimental mean, is the trials' spread averaged. {verdict}",
            if placement_only {
                "u_input is only the sampling error of the simulated mean (no input varies), which shrinks with more runs;"
            } else {
                "u_input, the sd of the runs, is epistemic as far as it is the drawn inputs' spread (their kind is fixed_unknown unless the study says varies), and the placements add their trial-to-trial spread to it;"
            }
        )));
        // a grid sweeps settings chosen, which no experiment draws: its runs pool nothing unknown
        if !placement_only && results.manifest.design.kind != crate::study::file::DesignKind::Grid {
            doc.push(Paragraph("The sd of these runs pools what is fixed but unknown in the experiment (the drawn inputs) with what varies from trial to trial (the placement, the discharge's chaos): the variance ratio compares that pool with the experiment's trial-to-trial sd, which is not like with like. A nested design (placements within parameter samples) keeps the two apart: its p-box and its pooled within-sample sd are the comparison.".into()));
        }
    }

    doc.extend(super::levels::report::blocks(s));
    if !s.sensitivity.is_empty() {
        doc.push(Heading(2, "Sensitivity".into()));
        doc.push(Paragraph(format!("Spearman rank correlation, partial rank correlation (PRCC) and standardized regression coefficients (SRC, with the linear fit's R^2), each with a {level} bootstrap interval.")));
        let rows = s
            .sensitivity
            .iter()
            .map(|c| vec![format!("`{}`", c.output), format!("`{}`", c.input), with_interval(&c.spearman), with_interval(&c.prcc), with_interval(&c.src), with_interval(&c.r2)])
            .collect();
        doc.push(Table(strs(&["output", "input", "Spearman", "PRCC", "SRC", "R^2"]), rows));
    }
    if !s.sobol.is_empty() {
        doc.push(Heading(2, "Sobol indices".into()));
        doc.push(Paragraph(format!(
            "First-order S1 (Saltelli et al. 2010) and total ST (Jansen 1999) from N = {} complete Saltelli samples; S1_conf and ST_conf are half the width of the {level} bootstrap intervals (SALib's names).",
            s.sobol[0].n
        )));
        let rows = s
            .sobol
            .iter()
            .map(|r| vec![format!("`{}`", r.output), format!("`{}`", r.input), num(r.s1.value), num(conf(&r.s1)), num(r.st.value), num(conf(&r.st))])
            .collect();
        doc.push(Table(strs(&["output", "input", "S1", "S1_conf", "ST", "ST_conf"]), rows));
    }
    doc.extend(super::surrogate::report::blocks(s));
    if !s.variance_split.is_empty() {
        doc.push(Heading(2, "Variance split: placement against parameters".into()));
        doc.push(Paragraph(if s.variance_split[0].method == "nested" {
            format!("One-way random-effects ANOVA of the nested design (each parameter sample has placements of its own): the within-sample mean square is the initial placement's variance, `(MSB - MSW) / n0` the parameters' (set to 0 when negative). {level} intervals from a bootstrap that resamples whole parameter samples.")
        } else {
            format!("Two-way random-effects ANOVA of the crossed design (every parameter sample runs the same placements): parameter, placement and interaction components, each set to 0 when negative. {level} intervals from the pigeonhole bootstrap (samples and placements resampled independently).")
        }));
        let rows = s
            .variance_split
            .iter()
            .map(|v| {
                vec![
                    format!("`{}`", v.output),
                    format!("{} ({} runs)", v.n_samples, v.n_runs),
                    with_interval(&v.placement),
                    with_interval(&v.parameters),
                    with_interval(&v.interaction),
                    with_interval(&v.parameter_fraction),
                ]
            })
            .collect();
        doc.push(Table(strs(&["output", "parameter samples", "placement variance", "parameter variance", "interaction", "parameters' share"]), rows));
    }
    doc.extend(super::pbox::blocks(&s.pbox, &s.options));
    if !figures.is_empty() {
        doc.push(Heading(2, "Figures".into()));
        doc.extend((0..figures.len()).map(Figure));
    }
    if !s.notes.is_empty() {
        doc.push(Heading(2, "Notes".into()));
        doc.extend(s.notes.iter().map(|n| Paragraph(format!("- {n}"))));
    }
    doc.push(Paragraph(format!("Made by `uq summarize {}` ({}).", results.dir.display(), crate::CODE_VERSION)));
    doc
}

pub fn markdown(doc: &[Block], figures: &[Figure]) -> String {
    let mut out = String::new();
    for b in doc {
        match b {
            Block::Heading(level, text) => out.push_str(&format!("{} {text}\n\n", "#".repeat(*level))),
            Block::Paragraph(text) => out.push_str(&format!("{text}\n\n")),
            Block::Table(header, rows) => {
                let line = |cells: &[String]| format!("| {} |\n", cells.iter().map(|c| c.replace('|', "\\|")).collect::<Vec<_>>().join(" | "));
                out.push_str(&line(header));
                out.push_str(&format!("|{}\n", "---|".repeat(header.len())));
                for r in rows {
                    out.push_str(&line(r));
                }
                out.push('\n');
            }
            Block::Figure(i) => out.push_str(&format!("![{}](figures/{})\n\n{}\n\n", figures[*i].caption, figures[*i].file, figures[*i].caption)),
        }
    }
    out
}

/// Inline markup of a Markdown-ish text: `code` spans, everything else escaped.
fn inline(text: &str) -> String {
    escape(text)
        .split('`')
        .enumerate()
        .map(|(i, part)| if i % 2 == 1 { format!("<code>{part}</code>") } else { part.to_string() })
        .collect()
}

pub fn html(title: &str, doc: &[Block], figures: &[Figure]) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\n{}</style>\n</head>\n<body>\n",
        escape(title),
        STYLE
    );
    for b in doc {
        match b {
            Block::Heading(level, text) => out.push_str(&format!("<h{level}>{}</h{level}>\n", inline(text))),
            Block::Paragraph(text) => out.push_str(&format!("<p>{}</p>\n", inline(text))),
            Block::Table(header, rows) => {
                out.push_str("<table>\n<tr>");
                for h in header {
                    out.push_str(&format!("<th>{}</th>", inline(h)));
                }
                out.push_str("</tr>\n");
                for r in rows {
                    out.push_str("<tr>");
                    for c in r {
                        out.push_str(&format!("<td>{}</td>", inline(c)));
                    }
                    out.push_str("</tr>\n");
                }
                out.push_str("</table>\n");
            }
            Block::Figure(i) => {
                out.push_str(&format!("<figure>\n{}<figcaption>{}</figcaption>\n</figure>\n", figures[*i].svg, inline(&figures[*i].caption)));
            }
        }
    }
    out.push_str("</body>\n</html>\n");
    out
}

const STYLE: &str = "body { font-family: sans-serif; max-width: 60em; margin: 2em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
th { background: #f3f3f3; }
figure { margin: 1.5em 0; }
figure svg { max-width: 100%; height: auto; }
figcaption { font-size: 0.9em; color: #555; }
code { background: #f3f3f3; padding: 0 0.2em; }
";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(num(40.9123), "40.91");
        assert_eq!(num(0.0123456), "0.01235");
        assert_eq!(num(1234.4), "1234");
        assert_eq!(num(f64::NAN), "-");
        assert_eq!(num(2.5e-7), "2.500e-7");
    }

    #[test]
    fn significant_digits_at_any_magnitude() {
        assert_eq!(significant(2.575e-8, 6), "2.57500e-8");
        assert_eq!(significant(555500000.0, 6), "5.55500e8");
        assert_eq!(significant(31.0, 6), "31.0000");
        assert_eq!(significant(-0.25, 2), "-0.25");
        assert_eq!(significant(0.0, 6), "0");
    }

    #[test]
    fn html_escapes_and_marks_code() {
        assert_eq!(inline("a `b<c` d"), "a <code>b&lt;c</code> d");
    }
}
