//! The summary's figures (SVG), for each analysed output: histogram and CDF against the
//! experiment, each varied input against the output, and tornados of the sensitivity measures.

use super::distribution::values;
use crate::results::Results;
use super::Summary;
use crate::plot::cdf::CdfPlot;
use crate::plot::chart::{Marker, Series};
use crate::plot::histogram::Histogram;
use crate::plot::scatter::ScatterGrid;
use crate::plot::tornado::{BarSeries, Tornado};
use crate::stats::Distribution;

/// One figure: its file name (under `figures/`), a caption and the SVG document.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub file: String,
    pub caption: String,
    pub svg: String,
}

/// Outputs drawn at most: a figure per diagnostic column would bury the ones that matter.
const MAX_OUTPUTS: usize = 6;

pub fn figures(results: &Results, summary: &Summary) -> Vec<Figure> {
    let mut out = Vec::new();
    for name in summary.outputs.iter().take(MAX_OUTPUTS) {
        let k = results.outputs.iter().position(|o| o == name).expect("analysed outputs are outputs");
        let x = values(results, &summary.selection, k);
        if x.is_empty() {
            continue;
        }
        out.extend(distribution_figures(summary, name, &x));
        if !super::sensitivity::varies(&x) {
            continue;
        }
        out.extend(scatter(results, summary, name, k));
        out.extend(tornados(summary, name));
    }
    out.extend(super::pbox::figures(&summary.pbox, summary.spec.as_ref()));
    out.extend(super::levels::report::figures(summary));
    out.extend(super::surrogate::report::figures(summary));
    out
}

/// A file-name-safe form of a column name (`pp.restitution` -> `pp_restitution`).
pub fn slug(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect()
}

/// Points of `f` over `[lo, hi]`.
pub(crate) fn curve(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    const N: usize = 200;
    (0..=N).map(|i| lo + (hi - lo) * i as f64 / N as f64).map(|x| (x, f(x))).collect()
}

/// The density of `d` by a central difference of its CDF (works for every distribution kind).
fn density(d: &Distribution, x: f64, h: f64) -> f64 {
    (d.cdf(x + h) - d.cdf(x - h)) / (2.0 * h)
}

fn distribution_figures(summary: &Summary, name: &str, x: &[f64]) -> Vec<Figure> {
    let validated = summary.validation.as_ref().filter(|v| v.output == name);
    let spec = summary.spec.as_ref().filter(|s| s.output == name);
    let (mut pdfs, mut cdfs, mut markers) = (Vec::new(), Vec::new(), Vec::new());
    if let (Some(v), Some(spec)) = (validated, spec) {
        let exp = spec.experiment_distribution();
        let (lo, hi) = (v.d - 4.0 * v.experiment.sd, v.d + 4.0 * v.experiment.sd);
        let (xlo, xhi) = x.iter().fold((lo, hi), |(a, b), &v| (a.min(v), b.max(v)));
        let h = 1e-4 * v.experiment.sd;
        let label = format!("experiment: {}", v.assumption);
        pdfs.push(Series::new(&label, curve(xlo, xhi, |t| density(&exp, t, h))));
        cdfs.push(Series::new(&label, curve(xlo, xhi, |t| exp.cdf(t))));
        markers.push(Marker { label: format!("experiment mean {}", v.d), value: v.d });
        if let Some(s) = &v.study_simulation {
            markers.push(Marker { label: format!("study simulation mean {}", s.mean), value: s.mean });
            let z = |t: f64| crate::stats::normal::cdf((t - s.mean) / s.sd);
            cdfs.push(Series::new(&format!("study simulation: normal({}, {})", s.mean, s.sd), curve(xlo, xhi, z)));
        }
    }
    let uq_label = format!("uq: {}", summary.study);
    let hist = Histogram { title: &format!("{name}: distribution over {} runs", x.len()), x_label: name, values: x, label: &uq_label, curves: pdfs, markers };
    let cdf = CdfPlot { title: &format!("{name}: cumulative distribution"), x_label: name, samples: vec![(uq_label.clone(), x.to_vec())], curves: cdfs };
    let against = if validated.is_some() { " against the experiment" } else { "" };
    vec![
        Figure { file: format!("hist_{}.svg", slug(name)), caption: format!("Histogram of `{name}`{against}."), svg: hist.render() },
        Figure {
            file: format!("cdf_{}.svg", slug(name)),
            caption: if validated.is_some() {
                format!("Empirical CDF of `{name}`{against}; the area between the uq and experiment curves is the area metric.")
            } else {
                format!("Empirical CDF of `{name}`.")
            },
            svg: cdf.render(),
        },
    ]
}

fn scatter(results: &Results, summary: &Summary, name: &str, k: usize) -> Option<Figure> {
    if summary.varied_inputs.is_empty() {
        return None;
    }
    let rows: Vec<usize> = summary
        .selection
        .rows
        .iter()
        .copied()
        .filter(|&i| results.finished.get(&results.plan[i].run_id).is_some_and(|r| r.outputs[k].is_finite()))
        .collect();
    let y: Vec<f64> = rows.iter().map(|&i| results.finished[&results.plan[i].run_id].outputs[k]).collect();
    let panels = summary
        .varied_inputs
        .iter()
        .map(|input| {
            let j = results.inputs.iter().position(|n| n == input).expect("varied inputs are inputs");
            (input.clone(), rows.iter().map(|&i| results.plan[i].values[j]).collect())
        })
        .collect();
    let g = ScatterGrid { title: &format!("{name} against each varied input"), y_label: name, panels, y: &y };
    Some(Figure { file: format!("scatter_{}.svg", slug(name)), caption: format!("Each varied input against `{name}`."), svg: g.render() })
}

fn tornados(summary: &Summary, name: &str) -> Vec<Figure> {
    let mut out = Vec::new();
    let c: Vec<_> = summary.sensitivity.iter().filter(|c| c.output == name).collect();
    if !c.is_empty() {
        let series = |label: &str, f: &dyn Fn(&super::sensitivity::Correlations) -> super::Estimate| BarSeries {
            label: label.to_string(),
            values: c.iter().map(|r| f(r).value).collect(),
            lo: c.iter().map(|r| f(r).lo).collect(),
            hi: c.iter().map(|r| f(r).hi).collect(),
        };
        let t = Tornado {
            title: &format!("{name}: sensitivity (R^2 of the linear fit {:.3})", c[0].r2.value),
            x_label: "coefficient",
            inputs: c.iter().map(|r| r.input.clone()).collect(),
            series: vec![series("Spearman", &|r| r.spearman), series("PRCC", &|r| r.prcc), series("SRC", &|r| r.src)],
            limit: (-1.05, 1.05),
        };
        out.push(Figure {
            file: format!("tornado_{}.svg", slug(name)),
            caption: format!("Spearman, partial rank (PRCC) and standardized regression (SRC) coefficients of `{name}`, with bootstrap intervals."),
            svg: t.render(),
        });
    }
    let s: Vec<_> = summary.sobol.iter().filter(|s| s.output == name).collect();
    if !s.is_empty() {
        let series = |label: &str, f: &dyn Fn(&super::sensitivity::SobolRow) -> super::Estimate| BarSeries {
            label: label.to_string(),
            values: s.iter().map(|r| f(r).value).collect(),
            lo: s.iter().map(|r| f(r).lo).collect(),
            hi: s.iter().map(|r| f(r).hi).collect(),
        };
        let t = Tornado {
            title: &format!("{name}: Sobol indices (N = {})", s[0].n),
            x_label: "index",
            inputs: s.iter().map(|r| r.input.clone()).collect(),
            series: vec![series("S1", &|r| r.s1), series("ST", &|r| r.st)],
            limit: (-0.1, 1.1),
        };
        out.push(Figure {
            file: format!("sobol_{}.svg", slug(name)),
            caption: format!("Sobol first-order (S1, Saltelli 2010) and total (ST, Jansen) indices of `{name}`, with bootstrap intervals."),
            svg: t.render(),
        });
    }
    out
}
