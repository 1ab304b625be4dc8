//! The surrogate section of a summary's report, its table (`surrogate.parquet`, always written,
//! empty without a surrogate), its part of `summary.json` (`surrogate`) and its figures (main
//! effects, leave-one-out parity).

use crate::summary::Summary;
use crate::summary::figures::{Figure, slug};
use crate::summary::report::{Block, num, with_interval};
use super::Surrogate;
use crate::summary::tables::Table;
use crate::plot::bands::{BandGrid, Curve};
use crate::plot::parity::Parity;
use anyhow::Result;
use serde_json::{Value, json};

/// A surrogate's length scale of input `i` in the input's own units (the fit's is in the unit
/// cube of the planned range).
fn length_scale(s: &Surrogate, i: usize) -> f64 {
    let (lo, hi) = s.model.ranges[i];
    s.gp.hyperparameters().length_scales[i] * (hi - lo)
}

/// The report's blocks (none without a surrogate).
pub fn blocks(summary: &Summary) -> Vec<Block> {
    if summary.surrogate.is_empty() {
        return Vec::new();
    }
    let level = format!("{:.0} %", 100.0 * summary.options.confidence);
    let mut blocks = vec![
        Block::Heading(2, "Surrogate (Gaussian process with a noise term)".into()),
        Block::Paragraph(format!(
            "For each output, a Gaussian process `y = f(x) + e` fitted to its ok runs (docs/statistics.md, \"Surrogate\"): an anisotropic kernel on the inputs scaled to the unit cube by their planned ranges, a mean, and the noise `e` estimated with the length scales by restricted maximum likelihood (REML). The kernel (Matérn 5/2 or squared exponential) is the one with the larger restricted likelihood under each mean, and the mean (constant or linear) the one with the larger leave-one-out log predictive density; the margins are the winner's lead in log units. The noise is the part of the output no input explains (here: the placement and the discharge's chaos). S1 and ST are the Sobol indices of the emulator's mean `f` over the inputs' planned distributions; their {level} intervals combine posterior realisations of `f` with parametric-bootstrap refits of the hyperparameters. The noise share is the noise variance over the noise plus the variance of `f`. Q² is the leave-one-out predictivity `1 - PRESS / SS`, each input point held out with all its runs (replicates of a point would otherwise predict each other); the coverage is the share of leave-one-out standardised residuals within ±1.96 (0.95 for an honest model). Length scales are in the input's own units: an input whose length scale is many times its range hardly moves the output."
        )),
    ];
    for s in &summary.surrogate {
        let hp = s.gp.hyperparameters();
        blocks.push(Block::Heading(3, format!("`{}`", s.output)));
        blocks.push(Block::Paragraph(format!(
            "{} runs at {} points, kernel {} (by {} in log restricted likelihood), mean {} (by {} in LOO log predictive density); signal sd {}, noise sd {}, variance of `f` over the inputs {}, noise share {}; Q² (LOO) {}, LOO coverage of the 95 % interval {}.",
            s.gp.n(),
            s.loo.points,
            s.kernel_name(),
            num(s.choice.kernel_margin),
            s.mean_name(),
            num(s.choice.mean_margin),
            num(hp.signal_sd),
            with_interval(&s.noise_sd),
            with_interval(&s.sobol.variance),
            with_interval(&s.sobol.noise_share),
            num(s.loo.q2),
            num(s.loo.coverage_95)
        )));
        if s.sobol.noise_share.lo > 0.99 {
            blocks.push(Block::Paragraph(
                "The inputs explain none of this output's variance that the runs can resolve (noise share above 0.99): its indices are shares of a variance that is not there and say nothing of the inputs.".into(),
            ));
        }
        let saltelli: Vec<_> = summary.sobol.iter().filter(|r| r.output == s.output).collect();
        let mut header = vec!["input".to_string(), "length scale".into(), "S1".into(), "ST".into()];
        if !saltelli.is_empty() {
            header.extend(["S1 (Saltelli)".to_string(), "ST (Saltelli)".to_string()]);
        }
        let rows = s
            .model
            .inputs
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let mut row = vec![format!("`{name}`"), num(length_scale(s, i)), with_interval(&s.sobol.s1[i]), with_interval(&s.sobol.st[i])];
                if !saltelli.is_empty() {
                    match saltelli.iter().find(|r| &r.input == name) {
                        Some(r) => row.extend([with_interval(&r.s1), with_interval(&r.st)]),
                        None => row.extend(["-".to_string(), "-".to_string()]),
                    }
                }
                row
            })
            .collect();
        blocks.push(Block::Table(header, rows));
        blocks.extend(reach_blocks(s, &level));
    }
    blocks
}

/// The inputs at a unit-cube point, `name = value` in their own units.
fn at_point(s: &Surrogate, x: &[f64]) -> String {
    s.model.inputs.iter().enumerate().map(|(i, n)| format!("`{n}` = {}", num(s.unscale(i, x[i])))).collect::<Vec<_>>().join(", ")
}

fn reach_blocks(s: &Surrogate, level: &str) -> Vec<Block> {
    if s.reach.is_empty() {
        return Vec::new();
    }
    let rows = s
        .reach
        .iter()
        .map(|(what, r)| {
            let region = match &r.region {
                Some(ranges) => ranges
                    .iter()
                    .enumerate()
                    .map(|(i, (lo, hi))| format!("`{}` {} to {}", s.model.inputs[i], num(s.unscale(i, *lo)), num(s.unscale(i, *hi))))
                    .collect::<Vec<_>>()
                    .join("; "),
                None => "nowhere".into(),
            };
            vec![
                what.clone(),
                num(r.target),
                with_interval(&r.max),
                at_point(s, &r.best_x),
                num(r.p_somewhere),
                format!("{:.3} [{:.3}, {:.3}]", r.share.value, r.share.lo, r.share.hi),
                region,
            ]
        })
        .collect();
    vec![
        Block::Paragraph(format!(
            "Whether `f`, the mean of `{}` over what the inputs do not fix, reaches each reference value anywhere in the inputs' planned ranges (docs/statistics.md, \"Reaching a target\"): the largest value of `f` with the {level} interval of the maximum over posterior realisations and where the emulator's mean is largest; the probability that `f` reaches the value somewhere; the share of the inputs' distribution where it does; and the inputs' ranges where the emulator's mean reaches it.",
            s.output
        )),
        Block::Table(
            ["reference", "value", "largest f", "at", "P(reached somewhere)", "share of the inputs", "where the mean reaches it"].map(String::from).to_vec(),
            rows,
        ),
    ]
}

/// Each surrogate's main effects and leave-one-out parity.
pub fn figures(summary: &Summary) -> Vec<Figure> {
    summary.surrogate.iter().flat_map(surrogate_figures).collect()
}

fn surrogate_figures(s: &Surrogate) -> Vec<Figure> {
    let panels = (0..s.model.inputs.len())
        .map(|i| {
            let m = &s.main_effects[i];
            Curve { label: s.model.inputs[i].clone(), x: s.grid(i), y: m.mean.clone(), lo: m.lo.clone(), hi: m.hi.clone() }
        })
        .collect();
    let title = format!("Main effects E[{} | input] of the surrogate, with 95 % bands", s.output);
    let effects = BandGrid { title: &title, y_label: &s.output, panels }.render();
    let z = 1.959_963_984_540_054;
    let points = s.y.iter().zip(s.loo.mean.iter().zip(&s.loo.sd)).map(|(&y, (&m, &sd))| (y, m, m - z * sd, m + z * sd)).collect();
    let title = format!("Leave-one-out predictions of {} against the runs, with 95 % intervals", s.output);
    let parity = Parity { title: &title, label: &s.output, points }.render();
    vec![
        Figure { file: format!("surrogate_main_effects_{}.svg", slug(&s.output)), caption: format!("Main effects of the surrogate of `{}`", s.output), svg: effects },
        Figure { file: format!("surrogate_loo_{}.svg", slug(&s.output)), caption: format!("Leave-one-out check of the surrogate of `{}`", s.output), svg: parity },
    ]
}

/// `surrogate.parquet`: one row per (output, input).
pub fn table(summary: &Summary) -> Result<polars::prelude::DataFrame> {
    let rows: Vec<(&Surrogate, usize)> = summary.surrogate.iter().flat_map(|s| (0..s.model.inputs.len()).map(move |i| (s, i))).collect();
    Table::default()
        .str("output", rows.iter().map(|(s, _)| s.output.clone()))
        .str("input", rows.iter().map(|(s, i)| s.model.inputs[*i].clone()))
        .u64("n_train", rows.iter().map(|(s, _)| s.gp.n() as u64))
        .str("kernel", rows.iter().map(|(s, _)| s.kernel_name().to_string()))
        .f64("length_scale", rows.iter().map(|(s, i)| length_scale(s, *i)))
        .f64("signal_sd", rows.iter().map(|(s, _)| s.gp.hyperparameters().signal_sd))
        .est("noise_sd", rows.iter().map(|(s, _)| &s.noise_sd))
        .f64("q2_loo", rows.iter().map(|(s, _)| s.loo.q2))
        .f64("coverage_95_loo", rows.iter().map(|(s, _)| s.loo.coverage_95))
        .u64("loo_points", rows.iter().map(|(s, _)| s.loo.points as u64))
        .est("noise_share", rows.iter().map(|(s, _)| &s.sobol.noise_share))
        .est("S1", rows.iter().map(|(s, i)| &s.sobol.s1[*i]))
        .est("ST", rows.iter().map(|(s, i)| &s.sobol.st[*i]))
        .frame()
}

/// `summary.json`'s `surrogate`: one object per output.
pub fn headline(summary: &Summary) -> Value {
    Value::Array(
        summary
            .surrogate
            .iter()
            .map(|s| {
                let hp = s.gp.hyperparameters();
                let scales: serde_json::Map<String, Value> = s.model.inputs.iter().enumerate().map(|(i, n)| (n.clone(), json!(length_scale(s, i)))).collect();
                let sobol: Vec<Value> = s
                    .model
                    .inputs
                    .iter()
                    .enumerate()
                    .map(|(i, n)| {
                        let (a, b) = (&s.sobol.s1[i], &s.sobol.st[i]);
                        json!({"input": n, "S1": a.value, "S1_lo": a.lo, "S1_hi": a.hi, "ST": b.value, "ST_lo": b.lo, "ST_hi": b.hi})
                    })
                    .collect();
                let reach: Vec<Value> = s
                    .reach
                    .iter()
                    .map(|(what, r)| {
                        let best: serde_json::Map<String, Value> = s.model.inputs.iter().enumerate().map(|(i, n)| (n.clone(), json!(s.unscale(i, r.best_x[i])))).collect();
                        let region = r.region.as_ref().map(|ranges| {
                            ranges.iter().enumerate().map(|(i, (lo, hi))| (s.model.inputs[i].clone(), json!([s.unscale(i, *lo), s.unscale(i, *hi)]))).collect::<serde_json::Map<String, Value>>()
                        });
                        json!({
                            "reference": what, "target": r.target,
                            "max": r.max.value, "max_lo": r.max.lo, "max_hi": r.max.hi, "max_at": best,
                            "mean_max": r.mean_max,
                            "p_somewhere": r.p_somewhere,
                            "share": r.share.value, "share_lo": r.share.lo, "share_hi": r.share.hi,
                            "region": region,
                        })
                    })
                    .collect();
                json!({
                    "output": s.output,
                    "n_train": s.gp.n(),
                    "kernel": s.kernel_name(),
                    "mean": s.mean_name(),
                    "kernel_margin_log_reml": finite_or_null(s.choice.kernel_margin),
                    "mean_margin_loo_lpd": finite_or_null(s.choice.mean_margin),
                    "candidates": s.choice.candidates.iter().map(|c| json!({
                        "kernel": super::kernel_name(c.kernel), "mean": super::mean_name(c.mean),
                        "log_reml": c.log_reml, "loo_lpd": c.loo_lpd, "noise_sd": c.noise_sd,
                    })).collect::<Vec<_>>(),
                    "length_scales": scales,
                    "signal_sd": hp.signal_sd,
                    "noise_sd": s.noise_sd.value, "noise_sd_lo": s.noise_sd.lo, "noise_sd_hi": s.noise_sd.hi,
                    "q2_loo": s.loo.q2,
                    "coverage_95_loo": s.loo.coverage_95,
                    "loo_points": s.loo.points,
                    "variance": s.sobol.variance.value, "variance_lo": s.sobol.variance.lo, "variance_hi": s.sobol.variance.hi,
                    "noise_share": s.sobol.noise_share.value, "noise_share_lo": s.sobol.noise_share.lo, "noise_share_hi": s.sobol.noise_share.hi,
                    "sobol": sobol,
                    "reach": reach,
                })
            })
            .collect(),
    )
}

/// JSON has no infinity: a margin over a candidate that could not be fitted is `null`.
fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}
