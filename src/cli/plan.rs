//! `uq plan STUDY.toml [--out DIR]`: freeze a study into a results folder.

use crate::results::{default_dir, write_plan, PlanOutcome};
use crate::study::{Plan, Study};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The study file (TOML).
    pub study: PathBuf,
    /// The results folder (default: results/<study name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let study = Study::load(&args.study)?;
    let plan = Plan::new(&study).map_err(|e| study.locate(e))?;
    let dir = args.out.unwrap_or_else(|| default_dir(&study));
    match write_plan(&study, &plan, &dir)? {
        PlanOutcome::AlreadyPlanned => {
            println!("{} already holds this plan ({} runs): nothing to do", dir.display(), plan.runs.len());
        }
        PlanOutcome::SummaryTablesUpdated => {
            println!("{} holds this plan ({} runs); its [validation] and [levels] were updated, no run changed", dir.display(), plan.runs.len());
        }
        PlanOutcome::Written => {
            let varied: Vec<&str> = study.varied().map(|i| i.name.as_str()).collect();
            println!(
                "planned {} runs of {} ({} design, {} samples x {} replicates; varied: {}) into {}",
                plan.runs.len(),
                study.model,
                study.design.kind.as_str(),
                plan.n_samples,
                study.design.replicates,
                if varied.is_empty() { "none".to_string() } else { varied.join(", ") },
                dir.display()
            );
            for note in plan.inputs.iter().filter(|n| !n.dist.is_fixed()) {
                // Six significant digits: fixed decimals print a sweep of 1e-7..1e-10 as zeros.
                let sig = |v: f64| crate::summary::report::significant(v, 6);
                println!(
                    "  {:<28} mean {:<12} sd {:<12} planned [{}, {}]",
                    note.name,
                    sig(note.mean),
                    sig(note.sd),
                    sig(note.planned_min),
                    sig(note.planned_max)
                );
                if let crate::study::inputs::Dist::SameAs { input } = &note.dist {
                    println!("  {:<28} (the value of {input} in every run)", "");
                }
            }
            for f in &plan.friction {
                let policy = match f.policy {
                    crate::study::file::FrictionPolicy::Clamp => "clamped to dynamic = static",
                    crate::study::file::FrictionPolicy::Resample => "redrawn",
                };
                println!("  {}: dynamic > static in {} of {} samples, {policy}", f.contact, f.touched, f.samples);
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
