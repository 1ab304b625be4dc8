//! `uq calibrate FILE [--out DIR] [--jobs N] [--max-runs K]`: calibrate inputs against an
//! experiment in rounds of runs (the library's `calibrate` does the work; this is the shell:
//! files, Ctrl-C, output).

use crate::calibrate::{self, Outcome, spec::CalibrationSpec};
use crate::runner::RunOptions;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The calibration file (TOML; docs/calibration.md).
    pub file: PathBuf,
    /// The calibration folder (default: results/<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads for the rounds' runs (default: all cores).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Start at most K runs over all rounds, then stop (a time-boxed job's share of a long
    /// calibration; the report so far is written).
    #[arg(long, value_name = "K")]
    pub max_runs: Option<u64>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let spec = CalibrationSpec::load(&args.file)?;
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("results").join(&spec.name));
    let cancel = super::run::stop_on_signal()?;
    let mut opts = RunOptions::default();
    if let Some(j) = args.jobs {
        opts.jobs = j.max(1);
    }
    opts.max_runs = args.max_runs;
    let mut log = |line: &str| println!("{line}");
    match calibrate::calibrate(&spec, &dir, &opts, &cancel, &mut log)? {
        Outcome::Stopped { folder } => {
            if dir.join("calibration.json").exists() {
                println!("the posterior so far: {}/report.md", dir.display());
            }
            println!("stopped in {}; `uq calibrate {}` continues", folder.display(), args.file.display());
            Ok(ExitCode::from(if cancel.load(std::sync::atomic::Ordering::Relaxed) { 130 } else { 0 }))
        }
        Outcome::Done(c) => {
            println!("wrote {}/ (calibration.json, posterior.parquet, report.md, report.html)", c.dir.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}
