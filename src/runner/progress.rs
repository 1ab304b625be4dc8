//! What `uq run` tells its user while it works: an indicatif bar on a terminal, JSON lines with
//! `--json` (for scripts and batch logs), nothing otherwise but the final line.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;
use std::io::Write;
use std::sync::Mutex;
use std::time::{Duration, Instant};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    Bar,
    Json,
    Quiet,
}

/// A snapshot of the study's state as this process sees it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Counts {
    pub total: u64,
    /// Recorded `ok` (by anyone).
    pub ok: u64,
    /// Recorded with another status (by anyone).
    pub failed: u64,
    /// Running in this process.
    pub running: u64,
    /// Finished by this process since it started.
    pub finished_here: u64,
}

impl Counts {
    pub fn pending(&self) -> u64 {
        self.total.saturating_sub(self.ok + self.failed + self.running)
    }
}

pub struct Progress {
    mode: ProgressMode,
    bar: Option<ProgressBar>,
    start: Instant,
    last_json: Mutex<Option<(Instant, Counts)>>,
}

impl Progress {
    pub fn new(mode: ProgressMode, total: u64) -> Progress {
        let bar = (mode == ProgressMode::Bar).then(|| {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{bar:30} {pos}/{len} runs  {msg}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            bar
        });
        Progress { mode, bar, start: Instant::now(), last_json: Mutex::new(None) }
    }

    fn rate_per_min(&self, c: &Counts) -> f64 {
        let minutes = self.start.elapsed().as_secs_f64() / 60.0;
        if minutes > 0.0 { c.finished_here as f64 / minutes } else { 0.0 }
    }

    fn eta_s(&self, c: &Counts) -> Option<f64> {
        let rate = self.rate_per_min(c);
        (rate > 0.0).then(|| (c.pending() + c.running) as f64 / rate * 60.0)
    }

    /// Shows the current state (a JSON line at most once a second, and only on change).
    pub fn update(&self, c: &Counts) {
        match self.mode {
            ProgressMode::Bar => {
                if let Some(bar) = &self.bar {
                    bar.set_position(c.ok + c.failed);
                    let eta = self.eta_s(c).map(|s| format!("  ETA {}", fmt_duration(s))).unwrap_or_default();
                    bar.set_message(format!(
                        "ok {}  failed {}  running {}  {:.1} runs/min{eta}",
                        c.ok,
                        c.failed,
                        c.running,
                        self.rate_per_min(c)
                    ));
                }
            }
            ProgressMode::Json => {
                let mut last = self.last_json.lock().unwrap();
                let due = match *last {
                    None => true,
                    Some((t, prev)) => t.elapsed() >= Duration::from_secs(1) && prev != *c,
                };
                if due {
                    *last = Some((Instant::now(), *c));
                    self.json_line("progress", c);
                }
            }
            ProgressMode::Quiet => {}
        }
    }

    /// Reports a run that ended with a non-`ok` status.
    pub fn run_failed(&self, run_id: u64, status: &str, message: &str) {
        match self.mode {
            ProgressMode::Bar => {
                if let Some(bar) = &self.bar {
                    bar.println(format!("run {run_id}: {status}: {message}"));
                }
            }
            ProgressMode::Json => {
                let line = json!({"event": "failed", "run_id": run_id, "status": status, "message": message});
                println_flush(&line.to_string());
            }
            ProgressMode::Quiet => {}
        }
    }

    /// A line the user must see whatever the mode (what a worker is waiting for): above the bar,
    /// as a JSON event, or on stderr.
    pub fn note(&self, event: &str, message: &str) {
        match self.mode {
            ProgressMode::Bar => match &self.bar {
                Some(bar) => bar.println(message),
                None => eprintln!("{message}"),
            },
            ProgressMode::Json => println_flush(&json!({"event": event, "message": message}).to_string()),
            ProgressMode::Quiet => eprintln!("{message}"),
        }
    }

    fn json_line(&self, event: &str, c: &Counts) {
        let line = json!({
            "event": event,
            "total": c.total,
            "ok": c.ok,
            "failed": c.failed,
            "running": c.running,
            "pending": c.pending(),
            "finished_here": c.finished_here,
            "runs_per_min": self.rate_per_min(c),
            "eta_s": self.eta_s(c),
            "elapsed_s": self.start.elapsed().as_secs_f64(),
        });
        println_flush(&line.to_string());
    }

    /// The last word: a JSON line with `--json`, otherwise one human line on stderr.
    pub fn finish(&self, c: &Counts, cancelled: bool) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        let elapsed = self.start.elapsed().as_secs_f64();
        match self.mode {
            ProgressMode::Json => self.json_line(if cancelled { "cancelled" } else { "finished" }, c),
            _ => eprintln!(
                "{}: {} runs here in {}; study: {} ok, {} failed, {} not done of {}",
                if cancelled { "stopped (Ctrl-C)" } else { "finished" },
                c.finished_here,
                fmt_duration(elapsed),
                c.ok,
                c.failed,
                c.total - c.ok - c.failed,
                c.total
            ),
        }
    }
}

fn println_flush(line: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

fn fmt_duration(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{}m{:02}s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!("{}h{:02}m", (s / 3600.0) as u64, ((s % 3600.0) / 60.0) as u64)
    }
}
