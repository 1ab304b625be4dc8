//! `uq summarize DIR [--json]`: a results folder's distribution, validation and sensitivity,
//! written to `DIR/summary/`; `--json` prints the headline numbers as one object.

use crate::summary::{self, Options};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The results folder (made by `uq plan`, filled by `uq run`).
    pub dir: PathBuf,
    /// Print the headline numbers as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Bootstrap resamples for every interval.
    #[arg(long, default_value_t = Options::default().bootstrap as u64, value_parser = clap::value_parser!(u64).range(10..=1_000_000))]
    pub bootstrap: u64,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let options = Options { bootstrap: args.bootstrap as usize, ..Options::default() };
    let (results, s) = summary::summarize(&args.dir, &options)?;
    let target = summary::output::write(&args.dir, &results, &s)?;
    if args.json {
        println!("{}", serde_json::to_string(&summary::headline::headline(&s))?);
    } else {
        let sel = &s.selection;
        println!(
            "{}: {} runs planned, {} finished ({} ok, {} failed), {} pending; {} used ({}).",
            s.study, sel.n_planned, sel.n_done, sel.n_ok, sel.n_failed, sel.n_pending, sel.n_used, sel.rule
        );
        for n in &s.notes {
            println!("note: {n}");
        }
        println!("wrote {}/ (report.md, report.html, tables as Parquet, summary.json)", target.display());
    }
    Ok(ExitCode::SUCCESS)
}
