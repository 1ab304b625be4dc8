//! The work pool of one `uq run` process: N rayon workers claim runs, evaluate the model and
//! hand finished runs to a buffer that becomes a part file; one housekeeping thread keeps the
//! claims' heartbeats fresh, flushes a buffer that has waited long enough and draws progress.

use super::claims::{Acquire, Claims, Held};
use super::parts::{write_part, Finished, PartIndex};
use super::progress::{Counts, Progress};
use super::RunOptions;
use crate::model::{Model, RunContext, RunInputs, RunOutput, Status};
use crate::study::Results;
use std::collections::{HashMap, HashSet};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Finished runs waiting to be written, and when the oldest of them started.
#[derive(Default)]
struct Buffer {
    rows: Vec<Finished>,
    oldest: Option<Instant>,
}

pub(super) struct Pool<'a> {
    pub results: &'a Results,
    pub model: &'a dyn Model,
    pub outputs: Vec<String>,
    pub claims: Claims,
    pub opts: &'a RunOptions,
    pub cancel: &'a AtomicBool,
    pub progress: Progress,
    pub cache_dir: PathBuf,
    held: Mutex<HashMap<u64, Held>>,
    buffer: Mutex<Buffer>,
    pub index: Mutex<PartIndex>,
    /// Runs this process need not look at again (recorded by anyone, as far as we are concerned).
    finished: Mutex<HashSet<u64>>,
    /// Run id -> the failed attempt that `--retry-failed` redoes.
    pub retry_of: HashMap<u64, u64>,
    started_here: AtomicU64,
    finished_here: AtomicU64,
    running: AtomicU64,
    part_seq: AtomicU64,
    pub parts_written: AtomicU64,
    pub limit_reached: AtomicBool,
    error: Mutex<Option<anyhow::Error>>,
    failed_flag: AtomicBool,
}

impl<'a> Pool<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        results: &'a Results,
        model: &'a dyn Model,
        claims: Claims,
        opts: &'a RunOptions,
        cancel: &'a AtomicBool,
        progress: Progress,
        index: PartIndex,
        retry_of: HashMap<u64, u64>,
    ) -> Pool<'a> {
        Pool {
            results,
            model,
            outputs: model.output_names(),
            claims,
            opts,
            cancel,
            progress,
            cache_dir: results.dir.join("cache"),
            held: Mutex::default(),
            buffer: Mutex::default(),
            index: Mutex::new(index),
            finished: Mutex::default(),
            retry_of,
            started_here: AtomicU64::new(0),
            finished_here: AtomicU64::new(0),
            running: AtomicU64::new(0),
            part_seq: AtomicU64::new(0),
            parts_written: AtomicU64::new(0),
            limit_reached: AtomicBool::new(false),
            error: Mutex::default(),
            failed_flag: AtomicBool::new(false),
        }
    }

    pub fn stopping(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
            || self.failed_flag.load(Ordering::Relaxed)
            || self.limit_reached.load(Ordering::Relaxed)
    }

    fn fail(&self, e: anyhow::Error) {
        let mut slot = self.error.lock().unwrap();
        if slot.is_none() {
            *slot = Some(e);
        }
        self.failed_flag.store(true, Ordering::Relaxed);
    }

    pub fn take_error(&self) -> Option<anyhow::Error> {
        self.error.lock().unwrap().take()
    }

    pub fn counts(&self) -> Counts {
        let index = self.index.lock().unwrap();
        Counts {
            total: self.results.runs.len() as u64,
            ok: index.n_ok(),
            failed: index.n_failed(),
            running: self.running.load(Ordering::Relaxed),
            finished_here: self.finished_here.load(Ordering::Relaxed),
        }
    }

    /// The runs (indices into the plan) this process still has to see through.
    pub fn todo(&self) -> Vec<usize> {
        let index = self.index.lock().unwrap();
        let finished = self.finished.lock().unwrap();
        self.results
            .runs
            .iter()
            .enumerate()
            .filter(|(_, r)| !finished.contains(&r.run_id))
            .filter(|(_, r)| match (index.latest.get(&r.run_id), self.retry_of.get(&r.run_id)) {
                (None, _) => true,
                (Some(rec), Some(&a)) => rec.attempt == a && !rec.is_ok(),
                (Some(_), None) => false,
            })
            .map(|(i, _)| i)
            .collect()
    }

    /// One pass of every worker over `todo`; returns how many runs this pass claimed.
    pub fn pass(&self, pool: &rayon::ThreadPool, todo: &[usize]) -> u64 {
        let cursor = AtomicUsize::new(0);
        let claimed = AtomicU64::new(0);
        pool.broadcast(|_| self.worker(todo, &cursor, &claimed));
        claimed.load(Ordering::Relaxed)
    }

    fn worker(&self, todo: &[usize], cursor: &AtomicUsize, claimed: &AtomicU64) {
        while !self.stopping() {
            let i = cursor.fetch_add(1, Ordering::Relaxed);
            let Some(&k) = todo.get(i) else { break };
            let run = &self.results.runs[k];
            if let Some(max) = self.opts.max_runs {
                if self.started_here.fetch_add(1, Ordering::SeqCst) >= max {
                    self.started_here.fetch_sub(1, Ordering::SeqCst);
                    self.limit_reached.store(true, Ordering::Relaxed);
                    break;
                }
            }
            let unreserve = || {
                if self.opts.max_runs.is_some() {
                    self.started_here.fetch_sub(1, Ordering::SeqCst);
                }
            };
            let retry_of = self.retry_of.get(&run.run_id).copied();
            let attempt = retry_of.map_or(1, |a| a + 1);
            match self.claims.acquire(run.run_id, attempt, retry_of) {
                Ok(Acquire::Got(h)) => {
                    claimed.fetch_add(1, Ordering::Relaxed);
                    self.held.lock().unwrap().insert(run.run_id, h);
                    self.execute(k, h);
                }
                Ok(Acquire::Busy(_)) => unreserve(),
                Ok(Acquire::Done(c)) => {
                    unreserve();
                    let status = c.status.unwrap_or_else(|| "failed".into());
                    self.index.lock().unwrap().record(run.run_id, c.attempt, &status);
                    self.finished.lock().unwrap().insert(run.run_id);
                }
                Err(e) => {
                    unreserve();
                    self.fail(anyhow::Error::from(e).context(format!("claiming run {}", run.run_id)));
                }
            }
        }
    }

    fn execute(&self, k: usize, h: Held) {
        let run = &self.results.runs[k];
        self.running.fetch_add(1, Ordering::Relaxed);
        let start = Instant::now();
        let ctx = RunContext {
            deadline: self.opts.run_timeout.map(|t| start + t),
            cancel: self.cancel,
            cache_dir: Some(&self.cache_dir),
        };
        let inputs = RunInputs { names: &self.results.input_names, values: &run.values, seeds: run.seeds };
        let mut output = catch_unwind(AssertUnwindSafe(|| self.model.evaluate(&inputs, &ctx))).unwrap_or_else(|p| {
            let why = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            RunOutput { status: Status::Failed, message: format!("the model panicked: {why}"), outputs: vec![] }
        });
        let wall = start.elapsed();
        self.running.fetch_sub(1, Ordering::Relaxed);

        if self.cancel.load(Ordering::Relaxed) && output.status == Status::Timeout {
            // Stopped by Ctrl-C, not by the run itself: give it back for next time.
            if let Err(e) = self.claims.release(&h) {
                self.fail(e.into());
            }
            self.held.lock().unwrap().remove(&run.run_id);
            return;
        }
        if let Some(limit) = self.opts.run_timeout {
            if wall > limit && output.status == Status::Ok {
                output.status = Status::Timeout;
                output.message = format!(
                    "took {:.3} s, beyond --run-timeout {:.3} s (the model did not stop itself)",
                    wall.as_secs_f64(),
                    limit.as_secs_f64()
                );
            }
        }
        let finished = Finished { run: run.clone(), output, wall_s: wall.as_secs_f64(), attempt: h.attempt };
        let due = {
            let mut b = self.buffer.lock().unwrap();
            b.oldest = Some(b.oldest.map_or(start, |t| t.min(start)));
            b.rows.push(finished);
            self.due(&b)
        };
        if due {
            self.flush(false);
        }
    }

    fn due(&self, b: &Buffer) -> bool {
        b.rows.len() >= self.opts.batch_rows || b.oldest.is_some_and(|t| t.elapsed() >= self.opts.batch_age)
    }

    /// Writes the buffered runs as one part file (if due, or always with `force`), then marks
    /// their claims done. Runs whose claim was taken over meanwhile are dropped: their new owner
    /// records them.
    pub fn flush(&self, force: bool) {
        let rows = {
            let mut b = self.buffer.lock().unwrap();
            if b.rows.is_empty() || !(force || self.due(&b)) {
                return;
            }
            b.oldest = None;
            std::mem::take(&mut b.rows)
        };
        let held: Vec<(Finished, Held)> = {
            let map = self.held.lock().unwrap();
            rows.into_iter().filter_map(|f| map.get(&f.run.run_id).copied().map(|h| (f, h))).collect()
        };
        let (mut kept, lost): (Vec<_>, Vec<_>) = held.into_iter().partition(|(_, h)| self.claims.owns(h));
        for (f, _) in &lost {
            self.progress.run_failed(f.run.run_id, "dropped", "its claim was taken over by another worker");
            self.held.lock().unwrap().remove(&f.run.run_id);
        }
        if kept.is_empty() {
            return;
        }
        kept.sort_by_key(|(f, _)| f.run.run_id);
        let rows: Vec<Finished> = kept.iter().map(|(f, _)| f.clone()).collect();
        let worker = self.claims.worker();
        let seq = self.part_seq.fetch_add(1, Ordering::Relaxed);
        if let Err(e) = write_part(
            &self.results.runs_dir(),
            &self.results.input_names,
            &self.outputs,
            &worker.id(),
            &worker.file_tag(),
            seq,
            &rows,
        ) {
            self.fail(e.context("writing a part file"));
            return;
        }
        self.parts_written.fetch_add(1, Ordering::Relaxed);
        for (f, h) in &kept {
            let status = f.output.status.as_str();
            if let Err(e) = self.claims.mark_done(h, status) {
                self.fail(anyhow::Error::from(e).context(format!("marking run {} done", f.run.run_id)));
            }
            self.held.lock().unwrap().remove(&f.run.run_id);
            self.index.lock().unwrap().record(f.run.run_id, f.attempt, status);
            self.finished.lock().unwrap().insert(f.run.run_id);
            self.finished_here.fetch_add(1, Ordering::Relaxed);
            if f.output.status != Status::Ok {
                self.progress.run_failed(f.run.run_id, status, &f.output.message);
            }
        }
    }

    /// Refreshes the heartbeat of every claim this process holds.
    pub fn heartbeat(&self) {
        let held: Vec<Held> = self.held.lock().unwrap().values().copied().collect();
        for h in held {
            match self.claims.heartbeat(&h) {
                Ok(true) => {}
                Ok(false) => {} // taken over: `flush` drops the run when it is finished
                Err(e) => self.fail(anyhow::Error::from(e).context("refreshing a claim's heartbeat")),
            }
        }
    }

    /// The housekeeping loop, until `stop` is set: heartbeats, overdue flushes, progress.
    pub fn housekeeping(&self, stop: &AtomicBool) {
        let tick = Duration::from_millis(100);
        let beat = (self.opts.stale_after / 6).clamp(Duration::from_millis(200), Duration::from_secs(10));
        let mut last_beat = Instant::now();
        while !stop.load(Ordering::Relaxed) {
            std::thread::sleep(tick);
            if last_beat.elapsed() >= beat {
                self.heartbeat();
                last_beat = Instant::now();
            }
            self.flush(false);
            self.progress.update(&self.counts());
        }
    }
}
