//! The per-level analysis ([`super`]) as report blocks, figures, Parquet tables and JSON.

use crate::summary::figures::{Figure, slug};
use super::level_value;
use crate::summary::report::{Block, num};
use crate::summary::tables::Table;
use crate::summary::{Estimate, Summary};
use crate::plot::chart::{Marker, Scale};
use crate::plot::intervals::{Bar, BarSeries, IntervalPlot};
use anyhow::Result;
use polars::prelude::DataFrame;
use serde_json::{Map, Value, json};

fn interval(e: &Estimate) -> String {
    if e.lo.is_finite() || e.hi.is_finite() { format!("{} [{}, {}]", num(e.value), bound(e.lo), bound(e.hi)) } else { num(e.value) }
}

/// An interval end; an infinite one reaches beyond the swept range.
fn bound(v: f64) -> String {
    if v == f64::NEG_INFINITY {
        "below range".into()
    } else if v == f64::INFINITY {
        "above range".into()
    } else {
        num(v)
    }
}

/// The report's section on the levels.
pub fn blocks(s: &Summary) -> Vec<Block> {
    let Some(lv) = &s.levels else { return Vec::new() };
    let level = format!("{:.0} %", 100.0 * s.options.confidence);
    let mut doc = vec![Block::Heading(2, format!("Levels of {}", lv.inputs.iter().map(|i| format!("`{i}`")).collect::<Vec<_>>().join(", ")))];
    doc.push(Block::Paragraph(format!(
        "`{}` at each level of the sweep: its mean with a {level} bootstrap interval, its sd, and the mean cost per run where the model reports it. {}",
        lv.output,
        if lv.paired {
            "Placements are shared by the levels and resampled jointly: a settled pile's own effect cancels from the differences between levels, the chaos of what follows it (docs/numerics.md) does not."
        } else {
            "Each level's runs are resampled on their own."
        }
    )));
    let conv = lv.convergence.as_ref();
    let mut header: Vec<String> = lv.inputs.iter().map(|i| format!("`{i}`")).collect();
    header.extend(["runs", "ok", "mean", "sd"].map(String::from));
    if lv.has_wall_s {
        header.push("wall s/run".into());
    }
    if lv.has_cpu_s {
        header.push("CPU s/run".into());
    }
    if lv.has_particle_steps {
        header.push("particle-steps/run".into());
    }
    let other_cost = lv.cost.as_ref().filter(|c| !matches!(c.as_str(), "wall_s" | super::CPU_S));
    if let Some(c) = other_cost {
        header.push(format!("`{c}`/run"));
    }
    if conv.is_some() {
        header.extend(["bias".to_string(), "|bias| bound".into(), "below tolerance".into()]);
    }
    let rows = lv
        .levels
        .iter()
        .enumerate()
        .map(|(l, x)| {
            let mut r: Vec<String> = x.values.iter().map(|v| level_value(*v)).collect();
            r.extend([x.n_runs.to_string(), x.n_ok.to_string(), interval(&x.mean), num(x.sd)]);
            if lv.has_wall_s {
                r.push(num(x.wall_s));
            }
            if lv.has_cpu_s {
                r.push(num(x.cpu_s));
            }
            if lv.has_particle_steps {
                r.push(num(x.particle_steps));
            }
            if other_cost.is_some() {
                r.push(num(x.cost));
            }
            if let Some(c) = conv {
                let reference = if l == c.reference { " (reference)" } else { "" };
                r.push(format!("{}{reference}", interval(&x.bias)));
                r.push(num(x.bias_bound));
                r.push(if c.qualifying.contains(&l) { "yes".into() } else { "no".into() });
            }
            r
        })
        .collect();
    doc.push(Block::Table(header, rows));
    if let Some(c) = conv {
        let tol = c.tolerance.map_or("-".into(), num);
        let recommendation = match (c.recommended, c.tolerance, &lv.cost) {
            (Some(l), _, Some(cost)) => format!(
                "Recommended setting: {}, the cheapest level (by `{cost}` per run, {}) whose |bias| bound {} is below the tolerance {tol}{}.",
                lv.label(l),
                num(lv.levels[l].cost),
                num(lv.levels[l].bias_bound),
                if l == c.reference { "; no cheaper level qualifies" } else { "" }
            ),
            (None, Some(_), Some(_)) => format!("No level's |bias| bound is below the tolerance {tol}: more replicates would narrow the intervals, or the reference is not converged."),
            (_, None, _) => "No tolerance, so no recommended setting: give levels.convergence.tolerance or a [validation] experiment.".into(),
            (_, _, None) => format!(
                "No cost measure (the model reports no `wall_s`; name one with levels.cost), so the cheapest cannot be told; below the tolerance {tol}: {}.",
                c.qualifying.iter().map(|&l| lv.label(l)).collect::<Vec<_>>().join("; ")
            ),
        };
        let resolution = c.resolution.as_ref().map_or(String::new(), |r| {
            format!(
                " The sweep cannot resolve a bias that small: its narrowest bias interval ({}, {} ok runs) spans +/-{}, {} times the tolerance. Intervals narrow as 1/sqrt(runs), so telling a bias of {tol} from none needs about {} ok runs a level.",
                lv.label(r.level),
                lv.levels[r.level].n_ok,
                num(r.half_width),
                num(r.half_width / c.tolerance.unwrap_or(f64::NAN)),
                r.runs_needed
            )
        });
        doc.push(Block::Paragraph(format!(
            "Bias: each level's mean minus the reference level's ({}), with the {level} bootstrap interval of the difference (none when either level has fewer than two ok runs: such a level cannot qualify). The |bias| bound is the larger end of that interval in absolute value; the tolerance is {tol}, {}. {recommendation}{resolution}",
            lv.label(c.reference),
            c.tolerance_source
        )));
        if let Some(sr) = &c.series {
            let g = &sr.gci[0];
            let r = if sr.constant_ratio { format!("constant refinement ratio r = {}", num(g.r21)) } else { format!("refinement ratios r21 = {}, r32 = {} (not constant: Celik et al.'s iteration)", num(g.r21), num(g.r32)) };
            doc.push(Block::Paragraph(format!(
                "Richardson extrapolation and Roache's grid convergence index (safety factor 1.25, Celik et al. 2008) along `{}`, step h = {} ({}), {r}. Observed order p and the extrapolated value carry {level} intervals over the {:.0} % of resamples whose three finest means converge monotonically.",
                sr.refine,
                if sr.spacing.as_str() == "value" { "x" } else { "1/x" },
                if sr.spacing_inferred { "inferred: the reference is the finest level" } else { "levels.convergence.spacing" },
                100.0 * sr.monotone_fraction
            )));
            let header = ["h1, h2, h3", "f1, f2, f3", "R = e21/e32", "behaviour", "p", "extrapolated", "GCI (fine)", "GCI / |f1|"].map(String::from).to_vec();
            let rows = sr
                .gci
                .iter()
                .enumerate()
                .map(|(i, g)| {
                    let (p, ext) = if i == 0 { (interval(&sr.p), interval(&sr.extrapolated)) } else { (num(g.p), num(g.extrapolated)) };
                    vec![
                        g.h.map(num).join(", "),
                        g.f.map(num).join(", "),
                        num(g.ratio),
                        g.behaviour.as_str().into(),
                        p,
                        ext,
                        num(g.gci),
                        num(g.gci_relative),
                    ]
                })
                .collect();
            doc.push(Block::Table(header, rows));
        }
        if let Some(n) = &c.series_note {
            doc.push(Block::Paragraph(format!("GCI: {n}.")));
        }
    }
    for c in &lv.calibration {
        let at = if c.fixed.is_empty() { String::new() } else { format!(" at {}", c.fixed.iter().map(|(n, v)| format!("{n} = {}", level_value(*v))).collect::<Vec<_>>().join(", ")) };
        let text = match &c.result {
            None => format!("Calibration of `{}`{at}: fewer than two levels with ok runs.", c.input),
            Some(r) => {
                use crate::stats::sweep_calibration::Crossing;
                let found = match r.crossing {
                    Crossing::At(x) => format!("the mean reaches {} at `{}` = {}, {level} interval [{}, {}]", num(c.target), c.input, num(x), bound(r.interval.lo), bound(r.interval.hi)),
                    Crossing::BelowRange | Crossing::AboveRange => format!(
                        "the target {} is outside the swept range: the fitted means span [{}, {}], so it would be reached {} the swept values of `{}` (no extrapolation)",
                        num(c.target),
                        num(r.fitted.iter().copied().fold(f64::INFINITY, f64::min)),
                        num(r.fitted.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
                        if r.crossing == Crossing::BelowRange { "below" } else { "above" },
                        c.input
                    ),
                };
                format!(
                    "Calibration of `{}`{at} to the target {} ({}): {found}. Monotone ({}) interpolation between the level means{}; the interval re-interpolates {} bootstrap resamples of the level means, {:.1} % of which miss the target inside the range.",
                    c.input,
                    num(c.target),
                    c.target_source,
                    if r.increasing { "increasing" } else { "decreasing" },
                    if r.pooled { ", after pooling levels whose means were out of order (isotonic regression)" } else { "" },
                    s.options.bootstrap,
                    100.0 * r.outside_fraction
                )
            }
        };
        doc.push(Block::Paragraph(text));
    }
    doc
}

/// The mean against the first swept input (with the calibration target and value), and |bias|
/// against cost on log axes.
pub fn figures(s: &Summary) -> Vec<Figure> {
    let Some(lv) = &s.levels else { return Vec::new() };
    let mut out = Vec::new();
    let j = lv.calibration.first().and_then(|c| lv.inputs.iter().position(|n| *n == c.input)).unwrap_or(0);
    let x_name = &lv.inputs[j];
    // One series per combination of the other swept inputs.
    let mut series: Vec<(String, Vec<Bar>)> = Vec::new();
    for l in &lv.levels {
        let key = lv.inputs.iter().zip(&l.values).enumerate().filter(|(i, _)| *i != j).map(|(_, (n, v))| format!("{n} = {}", level_value(*v))).collect::<Vec<_>>().join(", ");
        let bar = Bar { x: l.values[j], y: l.mean.value, lo: l.mean.lo, hi: l.mean.hi };
        match series.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(bar),
            None => series.push((key, vec![bar])),
        }
    }
    let (mut hlines, mut vlines) = (Vec::new(), Vec::new());
    if let Some(c) = lv.calibration.first() {
        hlines.push(Marker { label: format!("target {}", num(c.target)), value: c.target });
        if let Some(r) = c.result.as_ref().filter(|r| r.crossing.value().is_finite()) {
            let label = format!("calibrated {} [{}, {}]", num(r.crossing.value()), bound(r.interval.lo), bound(r.interval.hi));
            vlines.push(Marker { label, value: r.crossing.value() });
        }
    }
    let positive = lv.levels.iter().all(|l| l.values[j] > 0.0);
    let spread = lv.levels.iter().map(|l| l.values[j]).fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let x_scale = if positive && spread.1 / spread.0 >= 20.0 { Scale::Log10 } else { Scale::Linear };
    let plot = IntervalPlot {
        title: &format!("{}: mean at each level", lv.output),
        x: (x_scale, x_name),
        y: (Scale::Linear, &lv.output),
        series: series.into_iter().map(|(k, points)| BarSeries { label: if k.is_empty() { "mean".into() } else { k }, points }).collect(),
        hlines,
        vlines,
    };
    out.push(Figure {
        file: format!("levels_{}.svg", slug(&lv.output)),
        caption: format!("Mean of `{}` at each level of `{x_name}` with {:.0} % bootstrap intervals{}.", lv.output, 100.0 * s.options.confidence, if lv.calibration.is_empty() { "" } else { "; the target and the calibrated value as dashed lines" }),
        svg: plot.render(),
    });
    if let (Some(c), Some(cost)) = (&lv.convergence, &lv.cost) {
        let points: Vec<Bar> = lv
            .levels
            .iter()
            .enumerate()
            .filter(|(l, _)| *l != c.reference)
            .map(|(_, l)| {
                // The interval of |bias|: from the nearer end of the bias interval to the farther,
                // from 0 when the interval holds 0 (then the bar reaches the axis' bottom).
                let (lo, hi) = (l.bias.lo, l.bias.hi);
                let near = if lo * hi > 0.0 { lo.abs().min(hi.abs()) } else { 0.0 };
                Bar { x: l.cost, y: l.bias.value.abs(), lo: if l.bias_bound.is_finite() { near } else { f64::NAN }, hi: l.bias_bound }
            })
            .collect();
        let hlines = c.tolerance.map(|t| Marker { label: format!("tolerance {}", num(t)), value: t }).into_iter().collect();
        let plot = IntervalPlot {
            title: &format!("{}: |bias| against cost", lv.output),
            x: (Scale::Log10, &format!("{cost} per run")),
            y: (Scale::Log10, &format!("|bias| of {}", lv.output)),
            series: vec![BarSeries { label: format!("|bias| vs {}", lv.label(c.reference)), points }],
            hlines,
            vlines: Vec::new(),
        };
        out.push(Figure {
            file: format!("levels_bias_{}.svg", slug(&lv.output)),
            caption: format!("|bias| of `{}` against `{cost}` per run, log axes, with the interval of |bias| (to the bottom when the bias interval holds 0); the dashed line is the tolerance.", lv.output),
            svg: plot.render(),
        });
    }
    out
}

/// `levels.parquet` (one row per level), `gci.parquet` (one row per three consecutive levels of
/// the refinement series), `calibration.parquet` (one row per calibrated curve). Always written.
/// Nothing for a study that does not sweep levels (its folder gets no empty level tables).
pub fn tables(s: &Summary) -> Result<Vec<(&'static str, DataFrame)>> {
    let Some(lv) = s.levels.as_ref() else { return Ok(Vec::new()) };
    let levels: Vec<&super::Level> = lv.levels.iter().collect();
    let conv = lv.convergence.as_ref();
    let mut t = Table::default()
        .str("output", levels.iter().map(|_| lv.output.clone()))
        .str("level", (0..levels.len()).map(|l| lv.label(l)));
    for (j, name) in lv.inputs.iter().enumerate() {
        t = t.f64(name, levels.iter().map(|l| l.values[j]));
    }
    t = t
        .u64("n_runs", levels.iter().map(|l| l.n_runs as u64))
        .u64("n_ok", levels.iter().map(|l| l.n_ok as u64))
        .est("mean", levels.iter().map(|l| &l.mean))
        .f64("sd", levels.iter().map(|l| l.sd));
    if lv.has_wall_s {
        t = t.f64("wall_s", levels.iter().map(|l| l.wall_s));
    }
    if lv.has_cpu_s {
        t = t.f64("cpu_s", levels.iter().map(|l| l.cpu_s));
    }
    if lv.has_particle_steps {
        t = t.f64("particle_steps", levels.iter().map(|l| l.particle_steps));
    }
    let level_table = t
        .f64("cost", levels.iter().map(|l| l.cost))
        .est("bias", levels.iter().map(|l| &l.bias))
        .f64("bias_bound", levels.iter().map(|l| l.bias_bound))
        .u64("reference", (0..levels.len()).map(|l| u64::from(conv.is_some_and(|c| c.reference == l))))
        .u64("below_tolerance", (0..levels.len()).map(|l| u64::from(conv.is_some_and(|c| c.qualifying.contains(&l)))))
        .u64("recommended", (0..levels.len()).map(|l| u64::from(conv.is_some_and(|c| c.recommended == Some(l)))))
        .frame()?;
    let series = conv.and_then(|c| c.series.as_ref());
    let g: Vec<_> = series.map(|s| s.gci.iter().collect()).unwrap_or_default();
    let gci_table = Table::default()
        .str("input", g.iter().map(|_| series.map(|s| s.refine.clone()).unwrap_or_default()))
        .f64("h1", g.iter().map(|g| g.h[0]))
        .f64("h2", g.iter().map(|g| g.h[1]))
        .f64("h3", g.iter().map(|g| g.h[2]))
        .f64("f1", g.iter().map(|g| g.f[0]))
        .f64("f2", g.iter().map(|g| g.f[1]))
        .f64("f3", g.iter().map(|g| g.f[2]))
        .f64("r21", g.iter().map(|g| g.r21))
        .f64("r32", g.iter().map(|g| g.r32))
        .f64("ratio", g.iter().map(|g| g.ratio))
        .str("behaviour", g.iter().map(|g| g.behaviour.as_str().to_string()))
        .f64("p", g.iter().map(|g| g.p))
        .f64("extrapolated", g.iter().map(|g| g.extrapolated))
        .f64("gci", g.iter().map(|g| g.gci))
        .f64("gci_relative", g.iter().map(|g| g.gci_relative))
        .frame()?;
    let curves: Vec<_> = lv.calibration.iter().collect();
    let result = |c: &super::Curve, f: &dyn Fn(&crate::stats::sweep_calibration::Calibration) -> f64| c.result.as_ref().map_or(f64::NAN, f);
    let calibration_table = Table::default()
        .str("input", curves.iter().map(|c| c.input.clone()))
        .str("at", curves.iter().map(|c| c.fixed.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",")))
        .f64("target", curves.iter().map(|c| c.target))
        .str("status", curves.iter().map(|c| status(c).to_string()))
        .f64("value", curves.iter().map(|c| result(c, &|r| r.crossing.value())))
        .f64("value_lo", curves.iter().map(|c| result(c, &|r| r.interval.lo)))
        .f64("value_hi", curves.iter().map(|c| result(c, &|r| r.interval.hi)))
        .f64("outside_fraction", curves.iter().map(|c| result(c, &|r| r.outside_fraction)))
        .frame()?;
    Ok(vec![("levels.parquet", level_table), ("gci.parquet", gci_table), ("calibration.parquet", calibration_table)])
}

fn status(c: &super::Curve) -> &'static str {
    use crate::stats::sweep_calibration::Crossing;
    match c.result.as_ref().map(|r| r.crossing) {
        None => "too_few_levels",
        Some(Crossing::At(_)) => "inside",
        Some(Crossing::BelowRange) => "below_range",
        Some(Crossing::AboveRange) => "above_range",
    }
}

/// The `levels` object of the headline JSON (`null` without a per-level analysis).
pub fn headline(s: &Summary) -> Value {
    let Some(lv) = &s.levels else { return Value::Null };
    let est = |e: &Estimate| json!({ "value": e.value, "lo": e.lo, "hi": e.hi });
    let levels: Vec<Value> = lv
        .levels
        .iter()
        .enumerate()
        .map(|(l, x)| {
            let values: Map<String, Value> = lv.inputs.iter().zip(&x.values).map(|(n, v)| (n.clone(), json!(v))).collect();
            json!({
                "level": lv.label(l), "values": values, "n_runs": x.n_runs, "n_ok": x.n_ok, "mean": est(&x.mean), "sd": x.sd,
                "wall_s": x.wall_s, "cpu_s": x.cpu_s, "particle_steps": x.particle_steps, "cost": x.cost, "bias": est(&x.bias), "bias_bound": x.bias_bound,
            })
        })
        .collect();
    let convergence = lv.convergence.as_ref().map(|c| {
        let series = c.series.as_ref().map(|sr| {
            json!({
                "input": sr.refine, "spacing": sr.spacing.as_str(), "constant_ratio": sr.constant_ratio,
                "behaviour": sr.gci[0].behaviour.as_str(), "p": est(&sr.p), "extrapolated": est(&sr.extrapolated),
                "gci": sr.gci[0].gci, "gci_relative": sr.gci[0].gci_relative, "monotone_fraction": sr.monotone_fraction,
            })
        });
        json!({
            "reference": lv.label(c.reference), "tolerance": c.tolerance, "tolerance_source": c.tolerance_source,
            "below_tolerance": c.qualifying.iter().map(|&l| lv.label(l)).collect::<Vec<_>>(),
            "recommended": c.recommended.map(|l| lv.label(l)), "series": series, "series_note": c.series_note,
            "resolution": c.resolution.as_ref().map(|r| json!({ "level": lv.label(r.level), "half_width": r.half_width, "runs_needed": r.runs_needed })),
        })
    });
    let calibration: Vec<Value> = lv
        .calibration
        .iter()
        .map(|c| {
            let r = c.result.as_ref();
            let finite = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
            json!({
                "input": c.input, "target": c.target, "target_source": c.target_source, "status": status(c),
                "value": r.map(|r| finite(r.crossing.value())), "lo": r.map(|r| finite(r.interval.lo)), "hi": r.map(|r| finite(r.interval.hi)),
                "lo_below_range": r.is_some_and(|r| r.interval.lo == f64::NEG_INFINITY), "hi_above_range": r.is_some_and(|r| r.interval.hi == f64::INFINITY),
                "outside_fraction": r.map(|r| r.outside_fraction), "pooled": r.map(|r| r.pooled),
            })
        })
        .collect();
    json!({
        "output": lv.output, "inputs": lv.inputs, "paired": lv.paired, "cost": lv.cost,
        "levels": levels, "convergence": convergence, "calibration": calibration,
    })
}
