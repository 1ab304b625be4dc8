//! `uq run DIR`: execute a plan's missing runs on a work pool (resumable, cooperative).

use crate::runner::progress::ProgressMode;
use crate::runner::{self, RunOptions};
use crate::results::default_dir;
use crate::study::Study;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The results folder (or the study file, meaning its default results folder).
    pub dir: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Redo the runs recorded with a non-ok status (each once).
    #[arg(long)]
    pub retry_failed: bool,
    /// Start at most this many runs, then stop.
    #[arg(long)]
    pub max_runs: Option<u64>,
    /// Stop a run after this many seconds and record it as `timeout`.
    #[arg(long)]
    pub run_timeout: Option<f64>,
    /// Take over a claim whose worker sent no heartbeat for this many seconds.
    #[arg(long, default_value_t = 60.0)]
    pub stale_after: f64,
    /// Write a part file at the latest after this many runs.
    #[arg(long, default_value_t = 10_000)]
    pub batch_rows: usize,
    /// Do not wait for runs that other live workers hold.
    #[arg(long)]
    pub no_wait: bool,
    /// Progress as JSON lines on stdout.
    #[arg(long)]
    pub json: bool,
    /// Run as a batch worker (what `uq slurm` submits): progress as JSON lines for the task's
    /// log, `--jobs` from `SLURM_CPUS_PER_TASK`, and a first line saying who and where it is.
    #[arg(long)]
    pub worker: bool,
}

/// A study file names its default results folder, which must hold a plan of exactly this study.
fn resolve(path: &Path) -> anyhow::Result<PathBuf> {
    if !path.is_file() {
        return Ok(path.to_path_buf());
    }
    let study = Study::load(path)?;
    let dir = default_dir(&study);
    let manifest = crate::results::manifest::read_manifest(&dir)
        .map_err(|_| anyhow::anyhow!("{} is not planned yet: run `uq plan {}` first", path.display(), path.display()))?;
    let frozen = std::fs::read_to_string(dir.join(crate::results::STUDY_FILE)).unwrap_or_default();
    if manifest.study_sha256 != crate::results::sha256_hex(study.source.as_bytes())
        && crate::results::study_identity(&frozen, &study.source) != crate::results::StudyIdentity::Same
    {
        return Err(crate::error::InputError::new(
            "",
            format!("the study changed since it was planned into {}; plan it into a new folder (--out), or `uq plan` it again if only its [validation] or [levels] changed", dir.display()),
        )
        .in_file(path)
        .into());
    }
    Ok(dir)
}

fn seconds(field: &str, s: f64) -> anyhow::Result<Duration> {
    Duration::try_from_secs_f64(s)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| crate::error::InputError::new(field, format!("{s} is not a positive number of seconds")).into())
}

/// The cores Slurm gave this task (`SLURM_CPUS_PER_TASK`), if it runs under Slurm.
fn slurm_cpus() -> anyhow::Result<Option<usize>> {
    match std::env::var("SLURM_CPUS_PER_TASK") {
        Ok(s) => s.trim().parse::<usize>().map(Some).map_err(|_| {
            crate::error::InputError::new("SLURM_CPUS_PER_TASK", format!("{s:?} is not a whole number of cores")).into()
        }),
        Err(_) => Ok(None),
    }
}

/// The first line of a worker's log: which host, pid, Slurm task and folder.
fn worker_banner(dir: &Path, jobs: usize) -> String {
    let me = crate::runner::claims::Worker::this();
    let var = |k: &str| std::env::var(k).ok();
    let task = match (var("SLURM_ARRAY_JOB_ID"), var("SLURM_ARRAY_TASK_ID"), var("SLURM_JOB_ID")) {
        (Some(a), Some(t), _) => format!(", Slurm task {a}_{t}"),
        (_, _, Some(j)) => format!(", Slurm job {j}"),
        _ => String::new(),
    };
    format!("uq worker {}{task}: {jobs} jobs on {} ({})", me.id(), dir.display(), crate::CODE_VERSION)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let dir = resolve(&args.dir)?;
    let mut opts = RunOptions::default();
    if let Some(j) = args.jobs.or(if args.worker { slurm_cpus()? } else { None }) {
        if j == 0 {
            return Err(crate::error::InputError::new("--jobs", "must be at least 1").into());
        }
        opts.jobs = j;
    }
    opts.retry_failed = args.retry_failed;
    opts.max_runs = args.max_runs;
    opts.run_timeout = args.run_timeout.map(|s| seconds("--run-timeout", s)).transpose()?;
    opts.stale_after = seconds("--stale-after", args.stale_after)?;
    opts.batch_rows = args.batch_rows.max(1);
    opts.wait_for_others = !args.no_wait;
    opts.progress = if args.json || args.worker {
        ProgressMode::Json
    } else if std::io::stderr().is_terminal() {
        ProgressMode::Bar
    } else {
        ProgressMode::Quiet
    };

    if args.worker {
        eprintln!("{}", worker_banner(&dir, opts.jobs));
    }

    let cancel = stop_on_signal()?;

    let report = runner::run(&dir, &opts, &cancel)?;
    Ok(if report.cancelled { ExitCode::from(130) } else { ExitCode::SUCCESS })
}

/// First Ctrl-C or SIGTERM (Slurm's time limit, preemption, scancel): the flag is raised, so
/// workers stop claiming, running runs stop and give their claims back and what is done is
/// written. Second: leave at once (the claims of this dead pid are taken over by the next run).
pub(crate) fn stop_on_signal() -> anyhow::Result<Arc<AtomicBool>> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("stopping: finishing part files, giving unfinished runs back (signal again to leave at once)");
    })?;
    Ok(cancel)
}
