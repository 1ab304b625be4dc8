//! The resumable batch runner (`uq run`): work pool, atomic claims, Parquet part files.
//!
//! A run is recorded once its part file is in place ([`crate::results::parts`]); until then it is only claimed
//! ([`claims`]). So a process killed at any moment loses at most its unwritten runs, whose claims
//! the next worker takes over, and a second `uq run` does only what is missing.

pub mod claims;
mod pool;
pub mod progress;

use crate::results::{PartIndex, Results};
use claims::{Claims, Worker};
use pool::Pool;
use progress::{Counts, Progress, ProgressMode};
use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How long a worker waits on others' runs before it says so, and how often it says it again.
const WAIT_FIRST_REPORT: Duration = Duration::from_secs(2);
const WAIT_REPORT_EVERY: Duration = Duration::from_secs(30);

#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Worker threads.
    pub jobs: usize,
    /// Redo runs recorded with a non-`ok` status (each once per invocation).
    pub retry_failed: bool,
    /// Start at most this many runs in this process.
    pub max_runs: Option<u64>,
    /// A run longer than this is stopped and recorded as `timeout`.
    pub run_timeout: Option<Duration>,
    /// A claim without a heartbeat for this long is taken over (dead pids on this host at once).
    pub stale_after: Duration,
    /// A part file is written once this many runs are buffered ...
    pub batch_rows: usize,
    /// ... or once the oldest buffered run started this long ago (a slow model: one run a part).
    pub batch_age: Duration,
    /// Wait for runs other live workers hold (and take them over if those die).
    pub wait_for_others: bool,
    pub progress: ProgressMode,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            jobs: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            retry_failed: false,
            max_runs: None,
            run_timeout: None,
            stale_after: Duration::from_secs(60),
            batch_rows: 10_000,
            batch_age: Duration::from_secs(2),
            wait_for_others: true,
            progress: ProgressMode::Quiet,
        }
    }
}

/// How a `uq run` ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    pub counts: Counts,
    pub parts_written: u64,
    pub cancelled: bool,
    pub limit_reached: bool,
}

impl RunReport {
    /// Every run of the study is recorded (ok or not).
    pub fn complete(&self) -> bool {
        self.counts.ok + self.counts.failed == self.counts.total
    }
}

/// Runs what is missing in the results folder `dir` until nothing is left, `cancel` is set
/// (Ctrl-C: running runs stop and are given back) or `max_runs` is reached.
pub fn run(dir: &Path, opts: &RunOptions, cancel: &AtomicBool) -> anyhow::Result<RunReport> {
    let results = Results::open(dir)?;
    let model = results.model()?;
    // A model whose outputs grew (a newer version adding columns) still resumes a folder planned
    // by an older one: the new rows carry the extra columns, older rows read them as missing.
    // One that dropped or renamed a planned output does not.
    let now = model.output_names();
    if let Some(gone) = results.manifest.outputs.iter().find(|o| !now.contains(o)) {
        anyhow::bail!(
            "model {} no longer reports output {gone} (it reports {now:?}; the plan was made for {:?}): plan again with this code version",
            results.manifest.model,
            results.manifest.outputs
        );
    }
    let mut index = PartIndex::default();
    index.refresh(&results.runs_dir())?;
    let retry_of: HashMap<u64, u64> = if opts.retry_failed {
        index.latest.iter().filter(|(_, r)| !r.is_ok()).map(|(&id, r)| (id, r.attempt)).collect()
    } else {
        HashMap::new()
    };
    for d in [results.runs_dir(), results.claims_dir(), results.dir.join(crate::results::CACHE_DIR)] {
        std::fs::create_dir_all(d)?;
    }
    crate::failpoint::check_environment();
    for d in [results.runs_dir(), results.claims_dir()] {
        if let Err(e) = crate::results::atomic::remove_stale_temporaries(&d, opts.stale_after) {
            eprintln!("warning: removing killed writers' temporary files in {}: {e}", d.display());
        }
    }
    let claims = Claims::new(results.claims_dir(), Worker::this(), opts.stale_after);
    let progress = Progress::new(opts.progress, results.plan.len() as u64);
    let pool = Pool::new(&results, model.as_ref(), claims, opts, cancel, progress, index, retry_of);
    let threads = rayon::ThreadPoolBuilder::new().num_threads(opts.jobs.max(1)).build()?;

    let stop = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| pool.housekeeping(&stop));
        // Since when every run left has been held by others, and when that was last said.
        let mut waiting: Option<(Instant, Option<Instant>)> = None;
        loop {
            let todo = pool.todo();
            if todo.is_empty() || pool.stopping() {
                break;
            }
            let claimed = pool.pass(&threads, &todo);
            pool.flush(true);
            if pool.stopping() || !opts.wait_for_others {
                break;
            }
            if let Err(e) = pool.index.lock().unwrap().refresh(&results.runs_dir()) {
                eprintln!("warning: re-reading part files: {e:#}");
            }
            if claimed == 0 {
                // Everything left is held by other live workers: wait for them (or their death),
                // saying for whom after a moment and then at intervals.
                let (since, said) = waiting.get_or_insert((Instant::now(), None));
                let due = match said {
                    None => since.elapsed() >= WAIT_FIRST_REPORT.min(opts.stale_after / 2),
                    Some(t) => t.elapsed() >= WAIT_REPORT_EVERY,
                };
                if due {
                    pool.report_wait(&pool.todo(), since.elapsed());
                    *said = Some(Instant::now());
                }
                let poll = (opts.stale_after / 60).clamp(Duration::from_millis(250), Duration::from_secs(1));
                std::thread::sleep(poll);
            } else {
                waiting = None;
            }
        }
        pool.flush(true);
        stop.store(true, Ordering::Relaxed);
    });
    if let Some(e) = pool.take_error() {
        return Err(e);
    }
    let counts = pool.counts();
    let cancelled = cancel.load(Ordering::Relaxed);
    pool.progress.finish(&counts, cancelled);
    Ok(RunReport {
        counts,
        parts_written: pool.parts_written.load(Ordering::Relaxed),
        cancelled,
        limit_reached: pool.limit_reached.load(Ordering::Relaxed),
    })
}
