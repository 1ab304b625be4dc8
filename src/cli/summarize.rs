//! `uq summarize DIR [--json]`: a results folder's distribution, validation and sensitivity,
//! written to `DIR/summary/`; `--json` prints the headline numbers as one object.
//! `--compare OTHER` (repeatable) adds the comparison with other folders to that summary, or,
//! with `--out OUT`, writes the comparison alone into `OUT`.

use crate::summary::{self, Options, compare::Comparison, output};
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
    /// Fit the Gaussian-process surrogate whatever the number of runs (by default it is fitted
    /// from 10 runs per varied input on).
    #[arg(long, conflicts_with = "no_surrogate")]
    pub surrogate: bool,
    /// Do not fit the surrogate.
    #[arg(long)]
    pub no_surrogate: bool,
    /// Another results folder to compare DIR with (repeat for more): distributions side by side,
    /// two-sample tests, paired differences, the variance split of two one-factor studies.
    #[arg(long = "compare", value_name = "OTHER")]
    pub compare: Vec<PathBuf>,
    /// With --compare: write the comparison alone into this folder (e.g. results/table2/summary)
    /// and leave DIR/summary as it is.
    #[arg(long, value_name = "OUT", requires = "compare")]
    pub out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let surrogate = match (args.surrogate, args.no_surrogate) {
        (true, _) => summary::surrogate::Mode::Always,
        (_, true) => summary::surrogate::Mode::Never,
        _ => summary::surrogate::Mode::Auto,
    };
    let options = Options { bootstrap: args.bootstrap as usize, surrogate, ..Options::default() };
    if args.compare.is_empty() {
        let (results, s) = summary::summarize(&args.dir, &options)?;
        let target = output::write(&args.dir, &results, &s)?;
        report(&args, &s, &summary::headline::headline(&s), &target)?;
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(out) = &args.out {
        summary::compare::check_out(out)?;
    }
    let dirs: Vec<PathBuf> = std::iter::once(args.dir.clone()).chain(args.compare.iter().cloned()).collect();
    let comparison = Comparison::of(&dirs, &options)?;
    let first = &comparison.members[0];
    let (target, json) = match &args.out {
        Some(out) => {
            let section = comparison.section(1, Some(out))?;
            let json = section.json.clone();
            (output::write_folder(out, &output::section_files("uq comparison", section)?)?, json)
        }
        None => {
            let section = comparison.section(2, None)?;
            let mut json = summary::headline::headline(&first.summary);
            json["comparison"] = section.json.clone();
            let files = output::files_with(&first.results, &first.summary, vec![section])?;
            (output::write_folder(&args.dir.join(output::SUMMARY_DIR), &files)?, json)
        }
    };
    report(&args, &first.summary, &json, &target)?;
    for n in &comparison.notes {
        if !args.json {
            println!("note: {n}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn report(args: &Args, s: &summary::Summary, json: &serde_json::Value, target: &std::path::Path) -> anyhow::Result<()> {
    if args.json {
        println!("{}", serde_json::to_string(json)?);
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
    Ok(())
}
