//! The work pool of one `uq run` process: N rayon workers claim chunks of runs, evaluate the
//! model and hand finished runs to a buffer that becomes a part file; one housekeeping thread
//! keeps the claims' heartbeats fresh, flushes a buffer that has waited long enough and draws
//! progress.
//!
//! A chunk's claim is settled only once every run it started is in a part file: `done` if all
//! its runs are recorded, `released` if some were left (Ctrl-C, `--max-runs`), so whoever takes it
//! next never redoes a recorded run.

use super::claims::{Acquire, Claims, Held};
use crate::results::parts::{write_part, Finished};
use crate::results::{PartIndex, Recorded};
use super::progress::{Counts, Progress};
use super::RunOptions;
use crate::model::{Model, RunContext, RunInputs, RunOutput, Status};
use crate::results::Results;
use std::collections::{HashMap, HashSet};
use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

fn held_unreadable(progress: &Progress, first: u64, e: &std::io::Error) {
    progress.note("waiting", &format!("  the claim of the runs from {first} cannot be read ({e}): no worker can take it over until it is removed"));
}

/// Finished runs waiting to be written, and when the oldest of them started.
#[derive(Default)]
struct Buffer {
    rows: Vec<Finished>,
    oldest: Option<Instant>,
}

/// A chunk this process holds: its runs still to be written, and whether it gave some up.
struct HeldChunk {
    held: Held,
    outstanding: usize,
    abandoned: bool,
    /// Still being worked on by its worker (no more runs will be added once false).
    open: bool,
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
    chunk: u64,
    held: Mutex<HashMap<u64, HeldChunk>>,
    buffer: Mutex<Buffer>,
    pub index: Mutex<PartIndex>,
    /// Chunks this process need not look at again.
    finished: Mutex<HashSet<u64>>,
    /// Run id -> the failed attempt that `--retry-failed` redoes.
    pub retry_of: HashMap<u64, u64>,
    started_here: AtomicU64,
    /// Taken while a worker claims its next chunk and reserves its runs.
    turn: Mutex<()>,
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
            chunk: results.manifest.claim_chunk.max(1),
            held: Mutex::default(),
            buffer: Mutex::default(),
            index: Mutex::new(index),
            finished: Mutex::default(),
            retry_of,
            started_here: AtomicU64::new(0),
            turn: Mutex::new(()),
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
            total: self.results.plan.len() as u64,
            ok: index.n_ok(),
            failed: index.n_failed(),
            running: self.running.load(Ordering::Relaxed),
            finished_here: self.finished_here.load(Ordering::Relaxed),
        }
    }

    /// The plan indices of the chunk starting at `first`.
    fn chunk_range(&self, first: u64) -> Range<usize> {
        let n = self.results.plan.len();
        (first as usize).min(n)..((first + self.chunk) as usize).min(n)
    }

    /// Whether this process has work in run `i`: never recorded, or a failed run to retry.
    fn needs_work(&self, index: &PartIndex, i: usize) -> bool {
        let id = self.results.plan[i].run_id;
        match (index.latest.get(&id), self.retry_of.get(&id)) {
            (None, _) => true,
            (Some(rec), Some(&a)) => rec.attempt == a && !rec.is_ok(),
            (Some(_), None) => false,
        }
    }

    /// The chunks (first run ids) this process still has to see through, in blocks of as many
    /// replicates as it has workers: a study stopped early then holds whole replicates (every
    /// sample at its first placements), a balanced design its summaries can use, not the first
    /// samples alone. Within a block the workers start on different replicates, so with shared
    /// placements none waits while another settles the placement it needs.
    pub fn todo(&self) -> Vec<u64> {
        let index = self.index.lock().unwrap();
        let finished = self.finished.lock().unwrap();
        let mut todo: Vec<u64> = (0..self.results.plan.len() as u64)
            .step_by(self.chunk as usize)
            .filter(|first| !finished.contains(first))
            .filter(|&first| self.chunk_range(first).any(|i| self.needs_work(&index, i)))
            .collect();
        let block = self.opts.jobs.max(1) as u64;
        todo.sort_by_key(|&first| (self.results.plan[first as usize].replicate / block, first));
        todo
    }

    /// One pass of every worker over `todo`; returns how many chunks this pass claimed.
    pub fn pass(&self, pool: &rayon::ThreadPool, todo: &[u64]) -> u64 {
        let cursor = AtomicUsize::new(0);
        let claimed = AtomicU64::new(0);
        pool.broadcast(|_| self.worker(todo, &cursor, &claimed));
        claimed.load(Ordering::Relaxed)
    }

    fn worker(&self, todo: &[u64], cursor: &AtomicUsize, claimed: &AtomicU64) {
        while !self.stopping() {
            // Chunks are claimed and their runs reserved in `todo`'s order, one worker at a time,
            // so `--max-runs` starts the first runs of that order whatever the worker count.
            let turn = self.turn.lock().unwrap();
            let Some(&first) = todo.get(cursor.fetch_add(1, Ordering::Relaxed)) else { break };
            let range = self.chunk_range(first);
            let retry = range.clone().any(|i| self.retry_of.contains_key(&self.results.plan[i].run_id));
            match self.claims.acquire(first, range.len() as u64, retry) {
                Ok(Acquire::Got(h)) => {
                    claimed.fetch_add(1, Ordering::Relaxed);
                    let Some(runs) = self.reserve(first, range, h) else { continue };
                    drop(turn);
                    self.work_on(first, runs);
                }
                Ok(Acquire::Busy(_)) => {}
                Ok(Acquire::Done(_)) => {
                    self.finished.lock().unwrap().insert(first);
                }
                Err(e) => self.fail(anyhow::Error::from(e).context(format!("claiming the runs from {first}"))),
            }
        }
    }

    /// Holds the claimed chunk and reserves its runs against `--max-runs`: the runs to start,
    /// each with whether it may start (`None` if the part files could not be re-read).
    fn reserve(&self, first: u64, range: Range<usize>, h: Held) -> Option<Vec<(usize, bool)>> {
        if h.took_over {
            // A predecessor may have recorded some of these runs after we last looked.
            if let Err(e) = self.index.lock().unwrap().refresh(&self.results.runs_dir()) {
                self.fail(e.context("re-reading part files"));
                return None;
            }
        }
        let todo: Vec<usize> = {
            let index = self.index.lock().unwrap();
            range.filter(|&i| self.needs_work(&index, i)).collect()
        };
        self.held
            .lock()
            .unwrap()
            .insert(first, HeldChunk { held: h, outstanding: todo.len(), abandoned: false, open: true });
        let runs = todo
            .into_iter()
            .map(|i| {
                let reserved = match self.opts.max_runs {
                    Some(max) if self.started_here.fetch_add(1, Ordering::SeqCst) >= max => {
                        self.limit_reached.store(true, Ordering::Relaxed);
                        false
                    }
                    _ => true,
                };
                (i, reserved)
            })
            .collect();
        Some(runs)
    }

    /// Runs a held chunk's runs. The chunk leaves `held` early if [`Pool::flush`] finds its claim
    /// taken over (this process was stopped or starved past `--stale-after`): its new owner
    /// records it, so the rest of it is skipped and nothing of it is settled here.
    fn work_on(&self, first: u64, runs: Vec<(usize, bool)>) {
        for (i, reserved) in runs {
            if !self.held.lock().unwrap().contains_key(&first) {
                return;
            }
            if !reserved || self.cancel.load(Ordering::Relaxed) || self.failed_flag.load(Ordering::Relaxed) {
                self.give_up_one(first);
                continue;
            }
            match self.execute(i) {
                Some(finished) => self.push(finished),
                None => self.give_up_one(first),
            }
        }
        let settle = {
            let mut held = self.held.lock().unwrap();
            held.get_mut(&first).is_some_and(|c| {
                c.open = false;
                c.outstanding == 0
            })
        };
        if settle {
            self.settle(first);
        }
    }

    fn give_up_one(&self, first: u64) {
        if let Some(c) = self.held.lock().unwrap().get_mut(&first) {
            c.outstanding -= 1;
            c.abandoned = true;
        }
    }

    /// Marks a fully written chunk `done` (or `released` if it gave runs up) and forgets it.
    /// The claim is rewritten under the `held` lock, so a heartbeat can never write an older
    /// version over it.
    fn settle(&self, first: u64) {
        let all_ok = {
            let index = self.index.lock().unwrap();
            self.chunk_range(first).all(|i| index.latest.get(&self.results.plan[i].run_id).is_some_and(|r| r.is_ok()))
        };
        let mut held = self.held.lock().unwrap();
        let Some(c) = held.remove(&first) else { return };
        let result = if c.abandoned {
            self.claims.release(&c.held)
        } else {
            self.finished.lock().unwrap().insert(first);
            self.claims.mark_done(&c.held, if all_ok { "ok" } else { "failed" })
        };
        drop(held);
        if let Err(e) = result {
            self.fail(anyhow::Error::from(e).context(format!("settling the claim of runs from {first}")));
        }
    }

    /// Runs the model on plan row `i`; `None` if Ctrl-C stopped it (it is then given back).
    fn execute(&self, i: usize) -> Option<Finished> {
        let run = &self.results.plan[i];
        let attempt = self.index.lock().unwrap().latest.get(&run.run_id).map_or(1, |r| r.attempt + 1);
        self.running.fetch_add(1, Ordering::Relaxed);
        let start = Instant::now();
        let cpu = crate::cpu_time::Meter::start();
        let ctx = RunContext {
            deadline: self.opts.run_timeout.map(|t| start + t),
            cancel: self.cancel,
            cache_dir: Some(&self.cache_dir),
        };
        let inputs = RunInputs { run_id: run.run_id, names: &self.results.inputs, values: &run.values, seeds: run.seeds };
        let mut output = catch_unwind(AssertUnwindSafe(|| self.model.evaluate(&inputs, &ctx))).unwrap_or_else(|p| {
            let why = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            RunOutput { status: Status::Failed, message: format!("the model panicked: {why}"), outputs: vec![] }
        });
        crate::failpoint::hit("run.evaluated");
        // CPU first: its interval then lies inside the wall one, so cpu_s <= wall_s for one thread.
        let cpu_s = cpu.elapsed_s();
        let wall = start.elapsed();
        self.running.fetch_sub(1, Ordering::Relaxed);
        if self.cancel.load(Ordering::Relaxed) && output.status == Status::Timeout {
            return None; // stopped by Ctrl-C, not by itself: redone next time
        }
        if let Some(limit) = self.opts.run_timeout
            && wall > limit && output.status == Status::Ok {
                output.status = Status::Timeout;
                output.message = format!(
                    "took {:.3} s, beyond --run-timeout {:.3} s (the model did not stop itself)",
                    wall.as_secs_f64(),
                    limit.as_secs_f64()
                );
            }
        Some(Finished { run: run.clone(), output, wall_s: wall.as_secs_f64(), cpu_s, attempt, started: start })
    }

    fn push(&self, finished: Finished) {
        let due = {
            let mut b = self.buffer.lock().unwrap();
            b.oldest = Some(b.oldest.map_or(finished.started, |t| t.min(finished.started)));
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

    fn chunk_of(&self, run_id: u64) -> u64 {
        run_id / self.chunk * self.chunk
    }

    /// Writes the buffered runs as one part file (if due, or always with `force`), then settles
    /// the chunks that are complete. Runs of a chunk whose claim was taken over meanwhile are
    /// dropped: its new owner records them.
    pub fn flush(&self, force: bool) {
        let rows = {
            let mut b = self.buffer.lock().unwrap();
            if b.rows.is_empty() || !(force || self.due(&b)) {
                return;
            }
            b.oldest = None;
            std::mem::take(&mut b.rows)
        };
        let mut chunks: Vec<u64> = rows.iter().map(|f| self.chunk_of(f.run.run_id)).collect();
        chunks.dedup();
        let lost: HashSet<u64> = {
            let held = self.held.lock().unwrap();
            chunks.iter().copied().filter(|c| held.get(c).is_none_or(|h| !self.claims.owns(&h.held))).collect()
        };
        let (mut kept, dropped): (Vec<Finished>, Vec<Finished>) =
            rows.into_iter().partition(|f| !lost.contains(&self.chunk_of(f.run.run_id)));
        for f in &dropped {
            self.progress.run_failed(f.run.run_id, "dropped", "its claim was taken over by another worker");
        }
        for c in &lost {
            self.held.lock().unwrap().remove(c);
        }
        if kept.is_empty() {
            return;
        }
        kept.sort_by_key(|f| f.run.run_id);
        let worker = self.claims.worker();
        let seq = self.part_seq.fetch_add(1, Ordering::Relaxed);
        if let Err(e) = write_part(
            &self.results.runs_dir(),
            &self.results.inputs,
            &self.outputs,
            &worker.id(),
            &worker.file_tag(),
            seq,
            &kept,
        ) {
            return self.fail(e.context("writing a part file"));
        }
        crate::failpoint::hit("part.renamed");
        self.parts_written.fetch_add(1, Ordering::Relaxed);
        let mut settle = Vec::new();
        {
            let mut index = self.index.lock().unwrap();
            let mut held = self.held.lock().unwrap();
            for f in &kept {
                // The file's wall_s: a model's own `wall_s` output replaces the runner's column.
                let wall_s = f.output.get("wall_s").unwrap_or(f.wall_s);
                index.record(f.run.run_id, Recorded { attempt: f.attempt, status: f.output.status.as_str().to_string(), wall_s, cpu_s: f.cpu_s });
                let first = self.chunk_of(f.run.run_id);
                if let Some(c) = held.get_mut(&first) {
                    c.outstanding -= 1;
                    if c.outstanding == 0 && !c.open {
                        settle.push(first);
                    }
                }
            }
        }
        self.finished_here.fetch_add(kept.len() as u64, Ordering::Relaxed);
        for f in kept.iter().filter(|f| f.output.status != Status::Ok) {
            self.progress.run_failed(f.run.run_id, f.output.status.as_str(), &f.output.message);
        }
        for first in settle {
            self.settle(first);
        }
    }

    /// Says which of the chunks `todo` other workers hold, which worker, and for how long, since
    /// `waited`: a worker that waits on others never waits in silence.
    pub fn report_wait(&self, todo: &[u64], waited: Duration) {
        let now = super::claims::unix_now();
        let mut held = Vec::new();
        for &first in todo {
            match self.claims.current(first) {
                Ok(Some(c)) if c.state == super::claims::ClaimState::Running => held.push(c),
                Ok(_) => {}
                Err(e) => held_unreadable(&self.progress, first, &e),
            }
        }
        if held.is_empty() {
            return;
        }
        let stale_after = self.opts.stale_after.as_secs_f64();
        let mut lines = vec![format!(
            "waiting {:.0} s for {} chunk(s) other workers hold (a holder's runs are taken over once its process ends or it is silent for {stale_after:.0} s):",
            waited.as_secs_f64(),
            held.len()
        )];
        for c in held.iter().take(5) {
            let runs = if c.n_runs == 1 { format!("run {}", c.run_id) } else { format!("runs {}..{}", c.run_id, c.run_id + c.n_runs) };
            let who = if super::claims::unknown_taker(c) {
                "an unknown worker (a takeover marker with no claim in it, left by an older uq)".to_string()
            } else {
                format!("{}:{}", c.host, c.pid)
            };
            let silent = now - c.heartbeat;
            let verdict = if self.claims.is_stale(c) {
                "stale: taken over on the next pass".to_string()
            } else {
                format!("taken over in {:.0} s if still silent", (stale_after - silent).max(0.0))
            };
            lines.push(format!("  {runs}: {who}, claimed {:.0} s ago, heartbeat {silent:.0} s ago; {verdict}", now - c.started));
        }
        if held.len() > 5 {
            lines.push(format!("  ... and {} more", held.len() - 5));
        }
        self.progress.note("waiting", &lines.join("\n"));
    }

    /// Refreshes the heartbeat of every claim this process holds (under the `held` lock: see
    /// [`Pool::settle`]).
    pub fn heartbeat(&self) {
        let held = self.held.lock().unwrap();
        for c in held.values() {
            // A claim taken over meanwhile (false) is dropped by `flush`.
            if let Err(e) = self.claims.heartbeat(&c.held) {
                self.fail(anyhow::Error::from(e).context("refreshing a claim's heartbeat"));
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
