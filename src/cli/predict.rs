//! `uq predict DIR --set name=value ...`: the surrogate `uq summarize` saved for a results folder
//! (`DIR/summary/surrogate-<output>.json`), evaluated at the given inputs: the predicted mean of
//! the output, the sd of that mean (the surrogate's own uncertainty) and the noise sd (the spread
//! of single runs about it).

use crate::error::{InputError, nearest};
use crate::results::SUMMARY_DIR;
use crate::stats::gp::Gp;
use crate::summary::figures::slug;
use crate::summary::surrogate::Saved;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The results folder, summarized with a surrogate.
    pub dir: PathBuf,
    /// An input's value, e.g. --set pp.restitution=0.8 (every varied input of the study).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// The output whose surrogate to use (default: the first one saved, the study's primary output).
    #[arg(long)]
    pub output: Option<String>,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The prediction at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    pub mean: f64,
    /// Sd of the predicted mean.
    pub sd: f64,
    /// Sd of a single run about the mean.
    pub noise_sd: f64,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let saved = load(&args.dir, args.output.as_deref())?;
    let values = values(&saved, &args.set)?;
    let p = predict(&saved, &values)?;
    if args.json {
        let inputs: serde_json::Map<String, serde_json::Value> = saved.inputs.iter().zip(&values).map(|(n, v)| (n.clone(), json!(v))).collect();
        println!("{}", json!({"study": saved.study, "output": saved.output, "inputs": inputs, "mean": p.mean, "sd": p.sd, "noise_sd": p.noise_sd, "predictive_sd": p.sd.hypot(p.noise_sd)}));
    } else {
        println!("{} of {} at {}", saved.output, saved.study, saved.inputs.iter().zip(&values).map(|(n, v)| format!("{n} = {v}")).collect::<Vec<_>>().join(", "));
        println!("  mean        {:.6}  (sd of the mean {:.4})", p.mean, p.sd);
        println!("  noise sd    {:.4}  (a single run's spread about the mean)", p.noise_sd);
        println!("  one run     {:.6} +/- {:.4} (95 %)", p.mean, 1.959_963_984_540_054 * p.sd.hypot(p.noise_sd));
    }
    Ok(ExitCode::SUCCESS)
}

/// The saved surrogate of `output` (or the first one saved) in `dir`'s summary.
pub fn load(dir: &Path, output: Option<&str>) -> anyhow::Result<Saved> {
    let summary = dir.join(SUMMARY_DIR);
    let file = match output {
        Some(o) => summary.join(format!("surrogate-{}.json", slug(o))),
        None => first_saved(&summary)?,
    };
    let text = std::fs::read_to_string(&file).map_err(|_| {
        let field = if output.is_some() { "--output" } else { "" };
        InputError::new(field, format!("{} has no saved surrogate{} (run `uq summarize {}`, with --surrogate for fewer than 10 runs an input)", dir.display(), output.map(|o| format!(" of {o}")).unwrap_or_default(), dir.display()))
    })?;
    Ok(serde_json::from_str(&text).map_err(|e| InputError::new("", format!("not a saved surrogate: {e}")).in_file(&file))?)
}

/// The saved surrogates are written in the summary's output order; the primary output first.
fn first_saved(summary: &Path) -> anyhow::Result<PathBuf> {
    let json: serde_json::Value = std::fs::read(summary.join("summary.json")).ok().and_then(|b| serde_json::from_slice(&b).ok()).unwrap_or_default();
    let first = json["surrogate"].as_array().and_then(|a| a.first()).and_then(|s| s["output"].as_str()).map(str::to_string);
    Ok(summary.join(format!("surrogate-{}.json", slug(&first.unwrap_or_default()))))
}

/// The `--set` values in the surrogate's input order; every input must be given once, inside its
/// planned range (the surrogate knows nothing outside it).
pub fn values(saved: &Saved, sets: &[String]) -> Result<Vec<f64>, InputError> {
    let mut values = vec![f64::NAN; saved.inputs.len()];
    for s in sets {
        let (name, text) = s.split_once('=').ok_or_else(|| InputError::new("--set", format!("`{s}`: expected name=value, e.g. {}=...", saved.inputs[0])))?;
        let name = name.trim();
        let Some(i) = saved.inputs.iter().position(|n| n == name) else {
            let hint = nearest(name, saved.inputs.iter().map(String::as_str)).map(|n| format!("; did you mean {n}?")).unwrap_or_default();
            return Err(InputError::new(format!("--set {name}"), format!("is not an input of the surrogate of {} (its inputs: {}){hint}", saved.output, saved.inputs.join(", "))));
        };
        let v: f64 = text.trim().parse().map_err(|_| InputError::new(format!("--set {name}"), format!("`{}` is not a number", text.trim())))?;
        let (lo, hi) = saved.ranges[i];
        if !(v >= lo && v <= hi) {
            return Err(InputError::new(format!("--set {name}"), format!("{v} is outside the planned range [{lo}, {hi}], where the surrogate was fitted")));
        }
        values[i] = v;
    }
    let missing: Vec<&str> = saved.inputs.iter().zip(&values).filter(|(_, v)| v.is_nan()).map(|(n, _)| n.as_str()).collect();
    if !missing.is_empty() {
        return Err(InputError::new("--set", format!("give every input of the surrogate; missing: {}", missing.join(", "))));
    }
    Ok(values)
}

pub fn predict(saved: &Saved, values: &[f64]) -> anyhow::Result<Prediction> {
    let gp = Gp::from_data(saved.gp.clone()).map_err(|e| anyhow::anyhow!("the saved surrogate does not load: {}", e.message))?;
    let p = gp.predict(&saved.scale(values));
    Ok(Prediction { mean: p.mean[0], sd: p.sd[0], noise_sd: gp.noise_sd() })
}
