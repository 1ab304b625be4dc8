//! The p-box section: for a nested design, what is fixed but unknown in the experiment kept
//! apart from what varies from trial to trial.
//!
//! Each parameter sample of a nested design is one value of the fixed unknowns (the drawn
//! inputs, all of kind `fixed_unknown`), and its placements are trials. So each sample's runs
//! predict the experiment's trial-to-trial distribution were the unknowns at that sample, and
//! the family of those inner CDFs, bounded pointwise by its central 90 %, is the prediction
//! ([`crate::stats::pbox`]). Against it the section gives:
//! - the area of the experiment's CDF outside the p-box (zero inside it);
//! - the trial-to-trial sd, pooled within samples over `N - G` degrees of freedom, with its
//!   chi-square interval, and its variance ratio to the experiment's sd (F, with the
//!   experiment's `n - 1` degrees of freedom when its `n` is given) — the comparison the
//!   experiment's trial-to-trial sd supports, where the sd of all runs pools the unknowns'
//!   spread with the trials';
//! - each sample's own mean and sd, so a trial-to-trial spread that depends on the unknowns
//!   shows;
//! - the unknowns' variance of the mean, the one-way ANOVA component of the variance split.
//!
//! It draws no random numbers, so it moves no other section's interval.

use super::figures::{Figure, curve, slug};
use super::report::{Block, num, with_interval};
use super::selection::{Design, Selection};
use super::tables::Table;
use super::{Estimate, Options, ValidationSpec};
use crate::plot::chart::Series;
use crate::plot::pbox::PBoxPlot;
use crate::results::Results;
use crate::stats;
use crate::study::file::DesignKind;
use crate::study::inputs::Kind;
use serde_json::{Map, Value, json};

/// The central fraction of the inner CDFs the p-box holds at each value.
pub const COVERAGE: f64 = 0.9;

/// One outer sample: its inner runs' values and their mean and sd.
#[derive(Debug, Clone, PartialEq)]
pub struct OuterSample {
    pub sample: u64,
    pub values: Vec<f64>,
    pub mean: f64,
    /// With its chi-square interval on `n - 1` degrees of freedom.
    pub sd: Estimate,
}

/// The p-box of one output.
#[derive(Debug, Clone, PartialEq)]
pub struct PBoxOutput {
    pub output: String,
    pub pbox: stats::pbox::PBox,
    pub samples: Vec<OuterSample>,
    pub n_runs: usize,
    /// The trial-to-trial sd pooled within samples, with its chi-square interval.
    pub sd_within: Estimate,
    pub df_within: f64,
    /// The unknowns' variance of the mean: the variance split's parameter component, which
    /// the summary fills in (it is that section's estimate, not this one's).
    pub var_epistemic: Option<Estimate>,
    /// Against the experiment, for the validated output.
    pub experiment: Option<AgainstExperiment>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct AgainstExperiment {
    pub sd: f64,
    /// `n - 1`, or infinite when the experiment's `n` is not given (its sd taken as known).
    pub df: f64,
    /// `sd_within^2 / sd_D^2` with its F interval.
    pub variance_ratio: Estimate,
    /// The area of the experiment's assumed CDF outside the p-box, in the output's units.
    pub area_metric: f64,
    pub assumption: String,
}

/// The p-box of each analysed output of a nested design whose samples are draws (mc, lhs,
/// sobol) and whose drawn inputs are all fixed unknowns; nothing for other designs.
pub fn analyse(
    results: &Results,
    selection: &Selection,
    outputs: &[String],
    spec: Option<&ValidationSpec>,
    options: &Options,
    notes: &mut Vec<String>,
) -> Vec<PBoxOutput> {
    // A grid's levels are settings chosen, not draws of what the experiment holds unknown: its
    // spread over them is no prediction of the experiment
    if selection.design != Design::Nested || results.manifest.design.kind == DesignKind::Grid {
        return Vec::new();
    }
    let varies: Vec<&str> = results
        .manifest
        .inputs
        .iter()
        .filter(|i| i.dist.is_varied() && i.kind == Kind::Varies)
        .map(|i| i.name.as_str())
        .collect();
    if !varies.is_empty() {
        notes.push(format!(
            "no p-box: a nested design holds each sample's drawn inputs over its placements, so it reads them as fixed unknowns, but {} {} kind = \"varies\"",
            varies.iter().map(|n| format!("inputs.{n}")).collect::<Vec<_>>().join(", "),
            if varies.len() == 1 { "has" } else { "have" }
        ));
        return Vec::new();
    }
    let mut out = Vec::new();
    for name in outputs {
        let k = results.outputs.iter().position(|o| o == name).expect("analysed outputs are outputs");
        let mut by_sample: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
        for &i in &selection.rows {
            let v = results.finished[&results.plan[i].run_id].outputs[k];
            if v.is_finite() {
                by_sample.entry(results.plan[i].sample).or_default().push(v);
            }
        }
        by_sample.retain(|_, v| v.len() >= 2);
        let groups: Vec<Vec<f64>> = by_sample.values().cloned().collect();
        let Some(pbox) = stats::pbox::PBox::new(&groups, COVERAGE) else {
            notes.push(format!("`{name}`: fewer than 2 parameter samples with 2 ok placements: no p-box"));
            continue;
        };
        let samples = by_sample
            .into_iter()
            .map(|(sample, values)| {
                let (mean, sd) = stats::describe::mean_sd(&values);
                let sd = stats::variance_interval::sd_interval(sd, (values.len() - 1) as f64, options.confidence);
                OuterSample { sample, values, mean, sd }
            })
            .collect();
        let (sd, df_within) = stats::variance_interval::pooled_within_sd(&groups);
        let sd_within = stats::variance_interval::sd_interval(sd, df_within, options.confidence);
        let experiment = spec.filter(|s| s.output == *name).map(|spec| {
            let e = &spec.experiment;
            let df = e.n.map_or(f64::INFINITY, |n| n as f64 - 1.0);
            AgainstExperiment {
                sd: e.sd,
                df,
                variance_ratio: stats::variance_interval::variance_ratio_interval(sd, df_within, e.sd, df, options.confidence),
                area_metric: pbox.area_outside(&spec.experiment_distribution()),
                assumption: spec.assume.describe(e),
            }
        });
        out.push(PBoxOutput {
            output: name.clone(),
            n_runs: groups.iter().map(Vec::len).sum(),
            pbox,
            samples,
            sd_within,
            df_within,
            var_epistemic: None,
            experiment,
        });
    }
    out
}

pub fn blocks(p: &[PBoxOutput], options: &Options) -> Vec<Block> {
    use Block::*;
    if p.is_empty() {
        return Vec::new();
    }
    let level = format!("{:.0} %", 100.0 * options.confidence);
    let mut doc = vec![Heading(2, "P-box: the fixed unknowns outside, the trials inside".into())];
    doc.push(Paragraph(format!(
        "Each parameter sample holds the drawn inputs (kind `fixed_unknown`: one value in the experiment, not known) over placements of its own (trials), so its runs' CDF predicts the experiment's trial-to-trial distribution at that sample. The p-box bounds that family pointwise by its central {:.0} % (type-7 quantiles of the inner CDFs at each value). The area metric is the area of the experiment's CDF outside the p-box (Ferson et al. 2008): 0 when it lies inside. The trial-to-trial sd is pooled within samples; it, not the sd of all runs, is what the experiment's sd measures. Its {level} interval and that of its variance ratio to the experiment are chi-square and F intervals, exact for normal trials and too narrow for heavier tails.",
        100.0 * COVERAGE
    )));
    let rows = p
        .iter()
        .map(|o| {
            let (ratio, area) = match &o.experiment {
                Some(e) => (with_interval(&e.variance_ratio), num(e.area_metric)),
                None => ("-".into(), "-".into()),
            };
            vec![
                format!("`{}`", o.output),
                format!("{} ({} runs)", o.samples.len(), o.n_runs),
                format!("{} ({} df)", with_interval(&o.sd_within), o.df_within),
                ratio,
                area,
                o.var_epistemic.as_ref().map_or("-".into(), with_interval),
            ]
        })
        .collect();
    let header = ["output", "outer samples", "trial-to-trial sd", "its variance / the experiment's", "area outside the p-box", "unknowns' variance of the mean"];
    doc.push(Table(header.iter().map(|h| h.to_string()).collect(), rows));
    for o in p {
        let sds = o.samples.iter().map(|s| s.sd.value);
        let (lo, hi) = sds.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let mut text = format!(
            "`{}`: the samples' own sds run from {} to {} ({} placements each at most); their means from {} to {}.",
            o.output,
            num(lo),
            num(hi),
            o.samples.iter().map(|s| s.values.len()).max().unwrap_or(0),
            num(o.samples.iter().map(|s| s.mean).fold(f64::INFINITY, f64::min)),
            num(o.samples.iter().map(|s| s.mean).fold(f64::NEG_INFINITY, f64::max)),
        );
        if let Some(e) = &o.experiment {
            text.push_str(&format!(" The experiment's distribution is assumed {}, sd {}.", e.assumption, num(e.sd)));
        }
        doc.push(Paragraph(text));
    }
    doc
}

pub fn figures(p: &[PBoxOutput], spec: Option<&ValidationSpec>) -> Vec<Figure> {
    p.iter()
        .map(|o| {
            let inner: Vec<Vec<f64>> = o.samples.iter().map(|s| s.values.clone()).collect();
            let reference = spec.filter(|s| s.output == o.output).map(|spec| {
                let d = spec.experiment_distribution();
                let (m, sd) = (spec.experiment.mean, spec.experiment.sd);
                let (lo, hi) = inner.iter().flatten().fold((m - 4.0 * sd, m + 4.0 * sd), |(a, b), &v| (a.min(v), b.max(v)));
                Series::new(&format!("experiment: {}", spec.assume.describe(&spec.experiment)), curve(lo, hi, |t| d.cdf(t)))
            });
            let title = format!("P-box of {}", o.output);
            let svg = PBoxPlot {
                title: &title,
                x_label: &o.output,
                inner: &inner,
                x: &o.pbox.x,
                cdf_lo: &o.pbox.cdf_lo,
                cdf_hi: &o.pbox.cdf_hi,
                band_label: format!("p-box: central {:.0} % of the inner CDFs", 100.0 * COVERAGE),
                reference,
            }
            .render();
            Figure {
                file: format!("pbox_{}.svg", slug(&o.output)),
                caption: format!(
                    "P-box of `{}`: one empirical CDF per parameter sample (its placements), the band holding the central {:.0} % of them at each value{}.",
                    o.output,
                    100.0 * COVERAGE,
                    if spec.is_some_and(|s| s.output == o.output) { ", and the experiment's assumed CDF" } else { "" }
                ),
                svg,
            }
        })
        .collect()
}

/// `pbox.parquet`: the bounds of each output as steps, one row per knot.
pub fn table(p: &[PBoxOutput]) -> anyhow::Result<polars::prelude::DataFrame> {
    let rows: Vec<(&str, f64, f64, f64)> =
        p.iter().flat_map(|o| (0..o.pbox.x.len()).map(move |i| (o.output.as_str(), o.pbox.x[i], o.pbox.cdf_lo[i], o.pbox.cdf_hi[i]))).collect();
    Table::default()
        .str("output", rows.iter().map(|r| r.0.to_string()))
        .f64("x", rows.iter().map(|r| r.1))
        .f64("cdf_lo", rows.iter().map(|r| r.2))
        .f64("cdf_hi", rows.iter().map(|r| r.3))
        .frame()
}

fn est(name: &str, e: &Estimate, into: &mut Map<String, Value>) {
    into.insert(name.to_string(), json!(e.value));
    into.insert(format!("{name}_lo"), json!(e.lo));
    into.insert(format!("{name}_hi"), json!(e.hi));
}

pub fn headline(p: &[PBoxOutput]) -> Value {
    p.iter()
        .map(|o| {
            let mut m = Map::new();
            m.insert("output".into(), json!(o.output));
            m.insert("coverage".into(), json!(o.pbox.coverage));
            m.insert("n_samples".into(), json!(o.samples.len()));
            m.insert("n_runs".into(), json!(o.n_runs));
            est("sd_within", &o.sd_within, &mut m);
            m.insert("df_within".into(), json!(o.df_within));
            if let Some(v) = &o.var_epistemic {
                est("var_epistemic", v, &mut m);
            }
            if let Some(e) = &o.experiment {
                m.insert("area_metric".into(), json!(e.area_metric));
                est("variance_ratio", &e.variance_ratio, &mut m);
                m.insert("experiment_sd".into(), json!(e.sd));
                m.insert("experiment_df".into(), if e.df.is_finite() { json!(e.df) } else { Value::Null });
            }
            let samples: Vec<Value> = o
                .samples
                .iter()
                .map(|s| json!({ "sample": s.sample, "n": s.values.len(), "mean": s.mean, "sd": s.sd.value, "sd_lo": s.sd.lo, "sd_hi": s.sd.hi }))
                .collect();
            m.insert("samples".into(), Value::Array(samples));
            Value::Object(m)
        })
        .collect()
}
