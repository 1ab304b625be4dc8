//! What a calibration writes beside its rounds: `posterior.parquet` (the final posterior's
//! draws), `calibration.json` and `report.md` / `report.html` with their figures (marginals,
//! pairs, the posterior's path over the rounds, and the predictive check against the experiment).
//! They are written after every round; until the predictive check's runs are all recorded its
//! entry is `null` and the report says it is still to come.

use super::{Calibration, priors};
use crate::plot::chart::{Marker, Scale};
use crate::plot::histogram::Histogram;
use crate::plot::intervals::{Bar, BarSeries, IntervalPlot};
use crate::plot::scatter::ScatterGrid;
use crate::results::atomic;
use crate::summary::figures::{Figure, slug};
use crate::summary::report::{Block, html, markdown, num};
use anyhow::Result;
use polars::prelude::{Column, DataFrame, ParquetWriter};
use serde_json::{Value, json};

pub fn write(c: &Calibration) -> Result<()> {
    let json = headline(c)?;
    let figures = figures(c);
    let doc = document(c, &json, &figures);
    let title = format!("uq calibration: {}", c.spec.name);
    let mut files: Vec<(String, Vec<u8>)> = vec![
        ("calibration.json".into(), (serde_json::to_string_pretty(&json)? + "\n").into_bytes()),
        ("posterior.parquet".into(), posterior_table(c)?),
        ("report.md".into(), markdown(&doc, &figures).into_bytes()),
        ("report.html".into(), html(&title, &doc, &figures).into_bytes()),
    ];
    files.extend(figures.into_iter().map(|f| (format!("figures/{}", f.file), f.svg.into_bytes())));
    std::fs::create_dir_all(c.dir.join("figures"))?;
    for (name, bytes) in files {
        atomic::write(&c.dir.join(name), &bytes, atomic::Durability::Synced)?;
    }
    Ok(())
}

fn posterior_table(c: &Calibration) -> Result<Vec<u8>> {
    let s = &c.posterior.samples;
    let per = s.draws_per_chain();
    let mut cols = vec![
        Column::new("chain".into(), (0..s.chains.len()).flat_map(|k| std::iter::repeat_n(k as u64, per)).collect::<Vec<u64>>()),
        Column::new("draw".into(), (0..s.chains.len()).flat_map(|_| 0..per as u64).collect::<Vec<u64>>()),
    ];
    for (i, cal) in c.spec.calibrated.iter().enumerate() {
        let v: Vec<f64> = (0..s.chains.len()).flat_map(|k| (0..per).map(move |j| s.draw(k, j)[i])).collect();
        cols.push(Column::new(cal.name.as_str().into(), v));
    }
    let mut df = DataFrame::new(s.len(), cols)?;
    let mut bytes = Vec::new();
    ParquetWriter::new(&mut bytes).finish(&mut df)?;
    Ok(bytes)
}

/// The predictive check's headline numbers, from its own summary (`null` before it has run).
fn predictive(c: &Calibration) -> Result<Value> {
    let Some(folder) = &c.predictive else { return Ok(Value::Null) };
    let summary: Value = serde_json::from_slice(&std::fs::read(folder.join("summary/summary.json"))?)?;
    let v = &summary["validation"];
    let dist = summary["distribution"][c.spec.target.output.as_str()].clone();
    Ok(json!({
        "folder": folder.display().to_string(),
        "n_ok": summary["n_ok"], "n_runs": summary["n_runs"],
        "distribution": dist,
        "mean_diff_sd": v["mean_diff_sd"], "mean_diff_sd_lo": v["mean_diff_sd_lo"], "mean_diff_sd_hi": v["mean_diff_sd_hi"],
        "area_metric": v["area_metric"], "area_metric_lo": v["area_metric_lo"], "area_metric_hi": v["area_metric_hi"],
        "E": v["E"], "u_val": v["u_val"], "u_input": v["u_input"], "u_D": v["u_D"], "u_num": v["u_num"], "u_num_source": v["u_num_source"], "S": v["S"], "D": v["D"],
    }))
}

pub fn headline(c: &Calibration) -> Result<Value> {
    let priors = priors(&c.spec);
    let last = c.rounds.last().expect("at least one round");
    let names: Vec<&str> = c.spec.calibrated.iter().map(|x| x.name.as_str()).collect();
    let inputs: Vec<Value> = c
        .spec
        .calibrated
        .iter()
        .zip(&last.summary.marginals)
        .zip(&priors)
        .map(|((cal, m), p)| {
            let (lo, hi) = p.bounds();
            json!({
                "name": cal.name, "prior_lo": lo, "prior_hi": hi, "prior_mean": m.prior_mean, "prior_sd": m.prior_sd,
                "post_mean": m.post_mean, "post_sd": m.post_sd, "post_q05": m.post_q05, "post_q95": m.post_q95,
                "shrinkage": m.shrinkage, "r_hat": m.r_hat, "ess": m.ess, "at_bound": m.at_bound.map(|b| format!("{b:?}").to_lowercase()),
            })
        })
        .collect();
    let rounds: Vec<Value> = c
        .rounds
        .iter()
        .map(|r| {
            let marg: Vec<Value> = names.iter().zip(&r.summary.marginals).map(|(n, m)| json!({"name": n, "post_mean": m.post_mean, "post_sd": m.post_sd, "post_q05": m.post_q05, "post_q95": m.post_q95})).collect();
            json!({"round": r.round, "n_runs": r.n_runs, "inputs": marg, "shifts": r.shifts.as_ref().map(|s| s.iter().map(|(a, b)| json!({"mean": a, "sd": b})).collect::<Vec<_>>())})
        })
        .collect();
    let hp = c.emulator.gp.hyperparameters();
    let loo = c.emulator.gp.loo();
    Ok(json!({
        "calibration": c.spec.name,
        "target": {"output": c.spec.target.output, "mean": c.spec.target.experiment.mean, "sd": c.spec.target.experiment.sd, "n": c.spec.target.experiment.n, "sd_is_target": c.spec.target.sd},
        "rounds": c.rounds.len(),
        "n_runs": last.n_runs,
        "converged": c.converged,
        "complete": c.predictive.is_some(),
        "tolerance": c.spec.rounds.tolerance,
        "inputs": inputs,
        "correlation": last.summary.correlation,
        "warnings": last.summary.warnings(&priors, &names),
        "acceptance": c.posterior.acceptance,
        "surrogate": {"inputs": c.emulator.columns,
                      "kernel": crate::summary::surrogate::kernel_name(c.emulator.gp.data().kernel),
                      "mean": crate::summary::surrogate::mean_name(c.emulator.gp.data().mean),
                      "noise_sd": hp.noise_sd, "signal_sd": hp.signal_sd, "q2_loo": loo.q2, "coverage_95_loo": loo.coverage_95, "loo_points": loo.points, "n_train": c.emulator.gp.n()},
        "path": rounds,
        "conditionals": c.conditionals.iter().map(|k| {
            let given: serde_json::Map<String, Value> = k.given.iter().map(|(n, v)| (n.clone(), json!(v))).collect();
            let inputs: Vec<Value> = k
                .free
                .iter()
                .zip(&k.summary.marginals)
                .map(|(n, m)| json!({"name": n, "post_mean": m.post_mean, "post_sd": m.post_sd, "post_q05": m.post_q05, "post_q95": m.post_q95, "shrinkage": m.shrinkage, "r_hat": m.r_hat}))
                .collect();
            json!({"given": given, "inputs": inputs})
        }).collect::<Vec<Value>>(),
        "predictive": predictive(c)?,
    }))
}

fn figures(c: &Calibration) -> Vec<Figure> {
    let s = &c.posterior.samples;
    let priors = priors(&c.spec);
    let mut out = Vec::new();
    for (i, cal) in c.spec.calibrated.iter().enumerate() {
        let draws = s.pooled_input(i);
        let (lo, hi) = priors[i].bounds();
        let title = format!("Posterior of {}", cal.name);
        let svg = Histogram {
            title: &title,
            x_label: &cal.name,
            values: &draws,
            label: "posterior draws",
            curves: Vec::new(),
            markers: vec![Marker { label: "prior bounds".into(), value: lo }, Marker { label: "".into(), value: hi }],
        }
        .render();
        out.push(Figure { file: format!("posterior_{}.svg", slug(&cal.name)), caption: format!("Posterior of `{}` (prior bounds marked)", cal.name), svg });
        let path = IntervalPlot {
            title: &format!("{}: posterior mean and 90 % interval by round", cal.name),
            x: (Scale::Linear, "round"),
            y: (Scale::Linear, &cal.name),
            series: vec![BarSeries {
                label: "posterior".into(),
                points: c.rounds.iter().map(|r| { let m = &r.summary.marginals[i]; Bar { x: r.round as f64, y: m.post_mean, lo: m.post_q05, hi: m.post_q95 } }).collect(),
            }],
            hlines: Vec::new(),
            vlines: Vec::new(),
        }
        .render();
        out.push(Figure { file: format!("path_{}.svg", slug(&cal.name)), caption: format!("The posterior of `{}` over the rounds", cal.name), svg: path });
    }
    let d = c.spec.calibrated.len();
    for i in 0..d {
        for j in i + 1..d {
            let thin = s.len().div_ceil(2000).max(1);
            let x: Vec<f64> = s.pooled_input(i).into_iter().step_by(thin).collect();
            let y: Vec<f64> = s.pooled_input(j).into_iter().step_by(thin).collect();
            let (a, b) = (&c.spec.calibrated[i].name, &c.spec.calibrated[j].name);
            let title = format!("Posterior draws: {b} against {a}");
            let svg = ScatterGrid { title: &title, y_label: b, panels: vec![(a.clone(), x)], y: &y }.render();
            out.push(Figure { file: format!("pair_{}_{}.svg", slug(a), slug(b)), caption: format!("Joint posterior of `{a}` and `{b}`"), svg });
        }
    }
    let cdf = c.predictive.as_ref().map(|p| p.join("summary/figures").join(format!("cdf_{}.svg", slug(&c.spec.target.output))));
    if let Some(svg) = cdf.and_then(|f| std::fs::read_to_string(f).ok()) {
        out.push(Figure { file: format!("predictive_cdf_{}.svg", slug(&c.spec.target.output)), caption: "The predictive check's runs against the experiment".into(), svg });
    }
    out
}

fn document(c: &Calibration, json: &Value, figures: &[Figure]) -> Vec<Block> {
    use Block::*;
    let t = &c.spec.target;
    let mut doc = vec![
        Heading(1, format!("Calibration `{}`", c.spec.name)),
        Paragraph(format!(
            "The posterior of {} given the experiment's mean of `{}` ({} over {} trials, standard error {}){}, on a Gaussian-process surrogate of every round's runs with the other inputs drawn as nuisance (docs/calibration.md). {} rounds, {} runs; {}.",
            c.spec.calibrated.iter().map(|x| format!("`{}`", x.name)).collect::<Vec<_>>().join(", "),
            t.output,
            num(t.experiment.mean),
            t.experiment.n.unwrap_or(0),
            num(t.experiment.sd / (t.experiment.n.unwrap_or(1) as f64).sqrt()),
            if t.sd { format!(" and its sd ({})", num(t.experiment.sd)) } else { String::new() },
            c.rounds.len(),
            json["n_runs"],
            match (c.converged, c.design_done()) {
                (true, _) => format!("converged (no posterior mean or sd moved more than {} of its prior's width in the last round)", c.spec.rounds.tolerance),
                (false, true) => format!("not converged within {} rounds", c.spec.rounds.max_rounds),
                (false, false) => format!("not converged yet (at most {} rounds)", c.spec.rounds.max_rounds),
            }
        )),
        Heading(2, "Posterior".into()),
    ];
    let rows = json["inputs"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|i| {
            let f = |k: &str| num(i[k].as_f64().unwrap_or(f64::NAN));
            vec![format!("`{}`", i["name"].as_str().unwrap_or("")), format!("[{}, {}]", f("prior_lo"), f("prior_hi")), f("post_mean"), f("post_sd"), format!("[{}, {}]", f("post_q05"), f("post_q95")), f("shrinkage"), f("r_hat")]
        })
        .collect();
    doc.push(Table(["input", "prior", "mean", "sd", "90 % interval", "sd / prior sd", "R-hat"].map(String::from).to_vec(), rows));
    for w in json["warnings"].as_array().into_iter().flatten() {
        doc.push(Paragraph(format!("**Warning**: {}", w.as_str().unwrap_or(""))));
    }
    let s = &json["surrogate"];
    doc.push(Paragraph(format!(
        "Surrogate: {} runs at {} points, noise sd {}, Q² (leave-one-point-out) {}, its coverage {}; sampler acceptance {}.",
        s["n_train"],
        s["loo_points"],
        num(s["noise_sd"].as_f64().unwrap_or(f64::NAN)),
        num(s["q2_loo"].as_f64().unwrap_or(f64::NAN)),
        num(s["coverage_95_loo"].as_f64().unwrap_or(f64::NAN)),
        num(json["acceptance"].as_f64().unwrap_or(f64::NAN))
    )));
    for k in &c.conditionals {
        let given: Vec<String> = k.given.iter().map(|(n, v)| format!("`{n}` = {}", num(*v))).collect();
        doc.push(Heading(2, format!("Given {}", given.join(", "))));
        doc.push(Paragraph(format!(
            "The posterior of the other calibrated inputs with {} held, on the same surrogate and likelihood (no new runs; any other nuisance still averaged over): what the calibration says where {} known.",
            given.join(", "),
            if given.len() == 1 { "that input is" } else { "those inputs are" }
        )));
        let rows = k
            .free
            .iter()
            .zip(&k.summary.marginals)
            .map(|(n, m)| vec![format!("`{n}`"), num(m.post_mean), num(m.post_sd), format!("[{}, {}]", num(m.post_q05), num(m.post_q95)), num(m.shrinkage), num(m.r_hat)])
            .collect();
        doc.push(Table(["input", "mean", "sd", "90 % interval", "sd / prior sd", "R-hat"].map(String::from).to_vec(), rows));
    }
    doc.push(Heading(2, "Predictive check".into()));
    match &c.predictive {
        Some(folder) => predictive_section(&mut doc, c, folder, &json["predictive"]),
        None if c.design_done() => doc.push(Paragraph(format!(
            "Not in yet: the design rounds are done, and the check's {} runs at draws from this posterior are in `{}` (`uq status` on it says how far they are; `uq calibrate` again continues them and adds the check here).",
            c.spec.rounds.predictive_runs,
            c.dir.join(super::rounds::Round::Predictive.folder()).display()
        ))),
        None => doc.push(Paragraph(format!(
            "Not run yet: this is the calibration as it stands after {} of at most {} rounds. `uq calibrate` again continues it; the predictive check, {} runs at draws from the final posterior, follows the last round.",
            c.rounds.len(),
            c.spec.rounds.max_rounds,
            c.spec.rounds.predictive_runs
        ))),
    }
    doc.push(Heading(2, "Figures".into()));
    doc.extend((0..figures.len()).map(Figure));
    doc.push(Paragraph(format!("Made by `uq calibrate` ({}).", crate::CODE_VERSION)));
    doc
}

fn predictive_section(doc: &mut Vec<Block>, c: &Calibration, folder: &std::path::Path, p: &Value) {
    use Block::*;
    let t = &c.spec.target;
    let g = |k: &str| num(p[k].as_f64().unwrap_or(f64::NAN));
    let dist = &p["distribution"];
    let h = |k: &str| num(dist[k].as_f64().unwrap_or(f64::NAN));
    let at = if super::predictive_planned_here(c) {
        "at draws from the final posterior".to_string()
    } else {
        // a frozen plan from an earlier version of uq (the design rounds' maximin pick, from
        // the posterior of its day): saying "draws from this posterior" would not be true
        format!("at the points of its frozen plan (`{}.toml`, planned by an earlier version of uq: not draws from this posterior)", super::rounds::Round::Predictive.folder())
    };
    doc.push(Paragraph(format!("{} runs {at} (`{}`), against the experiment:", p["n_ok"], folder.display())));
    doc.push(Table(
        ["", "n", "min", "max", "mean", "sd"].map(String::from).to_vec(),
        vec![
            vec!["experiment".into(), t.experiment.n.map_or("-".into(), |n| n.to_string()), t.experiment.min.map_or("-".into(), num), t.experiment.max.map_or("-".into(), num), num(t.experiment.mean), num(t.experiment.sd)],
            vec!["calibrated model".into(), p["n_ok"].to_string(), h("min"), h("max"), h("mean"), h("sd")],
        ],
    ));
    let u_num = match (p["u_num"].as_f64(), p["u_num_source"].as_str()) {
        (Some(u), Some(src)) => format!("u_num {} from {src}", num(u)),
        (Some(u), None) => format!("u_num {}", num(u)),
        _ => "u_num not included: `[target] u_num` gives it".into(),
    };
    doc.push(Paragraph(format!(
        "(S - D) / sd_D = {} [{}, {}]; area metric {} [{}, {}]; V&V 20: E = S - D = {} against u_val = {} (u_input {}, u_D {}, {u_num}).",
        g("mean_diff_sd"), g("mean_diff_sd_lo"), g("mean_diff_sd_hi"), g("area_metric"), g("area_metric_lo"), g("area_metric_hi"), g("E"), g("u_val"), g("u_input"), g("u_D")
    )));
}
