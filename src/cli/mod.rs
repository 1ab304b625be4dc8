//! The command line: one file per subcommand, each with its own `Args` and `run`.
//! `main` stays thin; a command's work lives in the library modules it calls.

pub mod bench;
pub mod calibrate;
pub mod plan;
pub mod predict;
pub mod run;
pub mod sim;
pub mod slurm;
pub mod status;
pub mod study;
pub mod summarize;
pub mod verify;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(name = "uq", version, about = "Verification and validation of DEM angle-of-repose simulations")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run the engine's verification cases against analytic solutions.
    Verify(verify::Args),
    /// Measure engine throughput and memory on settled piles.
    Bench(bench::Args),
    /// Simulate one scene (e.g. the repose box) and measure its angle of repose.
    Sim(sim::Args),
    /// Freeze a study file into a plan of runs.
    Plan(plan::Args),
    /// Execute a plan's missing runs on a work pool (resumable, cooperative).
    Run(run::Args),
    /// Run a study on a Slurm cluster: a job array of `uq run --worker` tasks.
    Slurm(slurm::Args),
    /// Show done / failed / claimed / pending runs of a results folder.
    Status(status::Args),
    /// Turn a results folder into distribution, validation and sensitivity reports.
    Summarize(summarize::Args),
    /// Evaluate a folder's saved surrogate: the predicted mean, its sd and the noise sd.
    Predict(predict::Args),
    /// Calibrate inputs against an experiment: rounds of runs, a surrogate, a posterior, a check.
    Calibrate(calibrate::Args),
    /// Plan (or reuse the plan), run what is missing, and summarize: a whole study in one command.
    Study(study::Args),
}

/// Runs the command. Input errors ([`crate::error::InputError`]) exit with 2, other errors with 1.
pub fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so `uq bench | head` would panic on the closed pipe; a Unix tool ends
    // quietly there. Safe to restore: results are written to a temporary file and renamed, so a
    // run killed mid-write leaves its last complete file (and a claim that goes stale).
    #[cfg(unix)]
    // SAFETY: called before any thread exists; SIG_DFL is a valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    // `UQ_ISA=baseline` runs the engine's baseline copy on an AVX2 machine (the same numbers:
    // for checking that, and for measuring the difference; docs/performance.md).
    match std::env::var("UQ_ISA").as_deref() {
        Err(_) | Ok("auto") => {}
        Ok("baseline") => crate::dem::isa::force_baseline(true),
        Ok(other) => {
            eprintln!("error: environment variable UQ_ISA: {other:?} is not one of \"auto\" (the default), \"baseline\"");
            return ExitCode::from(2);
        }
    }
    let result = match cli.command {
        Command::Verify(a) => verify::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Sim(a) => sim::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Run(a) => run::run(a),
        Command::Slurm(a) => slurm::run(a),
        Command::Status(a) => status::run(a),
        Command::Summarize(a) => summarize::run(a),
        Command::Predict(a) => predict::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Study(a) => study::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            let input = e.chain().any(|c| c.downcast_ref::<crate::error::InputError>().is_some());
            eprintln!("error: {e:#}");
            ExitCode::from(if input { 2 } else { 1 })
        }
    }
}
