//! `uq study STUDY.toml`: the whole chain in one command — plan (or reuse the existing plan of
//! this very study), run what is missing, summarize. Each step is the same code as its own
//! subcommand, with that subcommand's defaults; only the flags named here are passed on.

use super::{plan, run, summarize};
use crate::study::Study;
use crate::results::default_dir;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The study file (TOML).
    pub study: PathBuf,
    /// The results folder (default: results/<study name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads for `uq run` (default: all cores).
    #[arg(long, short)]
    pub jobs: Option<usize>,
}

/// Builds a subcommand's `Args` from words, so its defaults are exactly the subcommand's own.
fn args_of<A: clap::Args + clap::FromArgMatches>(name: &'static str, words: Vec<String>) -> anyhow::Result<A> {
    let command = A::augment_args(clap::Command::new(name).no_binary_name(true));
    let matches = command.try_get_matches_from(words)?;
    Ok(A::from_arg_matches(&matches)?)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let study = Study::load(&args.study)?;
    let dir = args.out.clone().unwrap_or_else(|| default_dir(&study));
    let dir_word = dir.to_string_lossy().into_owned();

    let mut plan_words = vec![args.study.to_string_lossy().into_owned(), "--out".into(), dir_word.clone()];
    let code = plan::run(args_of("plan", std::mem::take(&mut plan_words))?)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }

    let mut run_words = vec![dir_word.clone()];
    if let Some(j) = args.jobs {
        run_words.extend(["--jobs".to_string(), j.to_string()]);
    }
    let code = run::run(args_of("run", run_words)?)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }

    summarize::run(args_of("summarize", vec![dir_word])?)
}
