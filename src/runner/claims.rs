//! Atomic claims: how any number of `uq run` processes, on any machines sharing the results
//! folder, agree on who runs what without a server.
//!
//! Runs are claimed in chunks of consecutive run ids, fixed at plan time (`claim_chunk` in the
//! manifest: 1 for slow models, hundreds for fast ones, so 10^5 fast runs make a few hundred
//! claims, not 10^5). `claims/<run_id>` (the chunk's first run) is one small JSON file, the
//! chunk's lock and, once its runs are recorded, its tombstone. Every change is a single atomic filesystem operation, so a reader never sees half a
//! claim and two workers never both win:
//! - a free chunk is claimed by writing a private temporary file and hard-linking it to
//!   `claims/<run_id>`: `link` fails if the name exists, also on NFS (O_EXCL-free);
//! - the owner refreshes its heartbeat, and finally marks the run `done`, by writing a temporary
//!   file and renaming it over the claim;
//! - a claim whose owner died (same host: its pid is gone; any host: no heartbeat for
//!   `stale_after`), a released claim (Ctrl-C) and, with `--retry-failed`, a chunk with failed
//!   runs are *taken over*: the taker first creates the marker `claims/.<run_id>.g<generation>` with
//!   `create_new`; only one worker can ever create it for that generation, and it writes the claim
//!   of the next generation. Markers are kept, so a generation is won at most once.
//!
//! Claims are not fsynced: they guard work, they are not results (part files are synced). Clocks
//! only matter across hosts (heartbeats are Unix times): keep them in sync (NTP) to well
//! under `stale_after`.

use serde::{Deserialize, Serialize};
use std::fs;
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// This process, as other workers see it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Worker {
    pub host: String,
    pub pid: u32,
    /// The pid namespace (`/proc/self/ns/pid`): pids are comparable only within one.
    pub pidns: String,
}

impl Worker {
    pub fn this() -> Worker {
        let host = fs::read_to_string("/proc/sys/kernel/hostname")
            .ok()
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .or_else(|| std::env::var("HOSTNAME").ok())
            .unwrap_or_else(|| "localhost".to_string());
        let pidns = fs::read_link("/proc/self/ns/pid").map(|p| p.to_string_lossy().into_owned()).unwrap_or_default();
        Worker { host, pid: std::process::id(), pidns }
    }

    /// `host:pid`, the `worker` column of a result row.
    pub fn id(&self) -> String {
        format!("{}:{}", self.host, self.pid)
    }

    /// A file-name-safe form of [`Worker::id`].
    pub fn file_tag(&self) -> String {
        let host: String =
            self.host.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
        format!("{host}-{}", self.pid)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClaimState {
    Running,
    /// The run's part file is in place; `status` says how it ended.
    Done,
    /// Given back unfinished (Ctrl-C): free for anyone.
    Released,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The chunk's first run.
    pub run_id: u64,
    /// The chunk's length.
    pub n_runs: u64,
    pub state: ClaimState,
    pub generation: u64,
    pub host: String,
    pub pid: u32,
    #[serde(default)]
    pub pidns: String,
    /// Unique per acquisition: tells the owner whether the claim is still its own.
    pub token: u64,
    /// Unix seconds.
    pub started: f64,
    pub heartbeat: f64,
    /// Once `done`: `ok` if every run of the chunk is recorded `ok`, else `failed`.
    #[serde(default)]
    pub status: Option<String>,
}

/// A claim this process holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Held {
    pub run_id: u64,
    pub generation: u64,
    pub token: u64,
    /// Won from a dead, released or done claim: some of its runs may be recorded already.
    pub took_over: bool,
}

pub enum Acquire {
    Got(Held),
    /// Another live worker holds it.
    Busy(Claim),
    /// Already recorded (and not to be retried).
    Done(Claim),
}

pub fn unix_now() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0)
}

/// Whether `pid` names a live (non-zombie) process in our pid namespace; `None` without `/proc`.
fn pid_alive(pid: u32) -> Option<bool> {
    if !Path::new("/proc/self").exists() {
        return None;
    }
    match fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state is the field after the parenthesised command name.
        Ok(stat) => Some(!matches!(stat.rsplit(')').next().and_then(|r| r.split_whitespace().next()), Some("Z" | "X"))),
        Err(_) => Some(false),
    }
}

pub struct Claims {
    dir: PathBuf,
    me: Worker,
    stale_after: Duration,
    counter: AtomicU64,
    token_base: u64,
    /// Tokens of the claims this process holds: a claim with our pid and another token is a
    /// dead predecessor's that had the same pid.
    live: std::sync::Mutex<std::collections::HashSet<u64>>,
}

impl Claims {
    pub fn new(dir: PathBuf, me: Worker, stale_after: Duration) -> Claims {
        let token_base = (unix_now().to_bits() ^ ((me.pid as u64) << 32)).rotate_left(17);
        Claims { dir, me, stale_after, counter: AtomicU64::new(0), token_base, live: Default::default() }
    }

    pub fn worker(&self) -> &Worker {
        &self.me
    }

    fn path(&self, run_id: u64) -> PathBuf {
        self.dir.join(run_id.to_string())
    }

    fn tmp_path(&self) -> PathBuf {
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        self.dir.join(format!(".tmp-{}-{n}", self.me.file_tag()))
    }

    fn new_token(&self) -> u64 {
        self.token_base.wrapping_add(self.counter.fetch_add(1, Ordering::Relaxed).wrapping_mul(0x9E37_79B9_7F4A_7C15))
    }

    /// Reads a claim; `None` if there is none.
    pub fn read(&self, run_id: u64) -> std::io::Result<Option<Claim>> {
        read_claim(&self.path(run_id))
    }

    fn write_tmp(&self, claim: &Claim) -> std::io::Result<PathBuf> {
        let tmp = self.tmp_path();
        let mut f = fs::File::create(&tmp)?;
        f.write_all(&serde_json::to_vec(claim).map_err(std::io::Error::other)?)?;
        Ok(tmp)
    }

    /// Replaces the claim file atomically (unsynced: a claim guards work, it is not a result).
    fn replace(&self, claim: &Claim) -> std::io::Result<()> {
        let bytes = serde_json::to_vec(claim).map_err(std::io::Error::other)?;
        crate::results::atomic::write(&self.path(claim.run_id), &bytes, crate::results::atomic::Durability::Unsynced).map_err(std::io::Error::other)
    }

    fn fresh(&self, run_id: u64, n_runs: u64, generation: u64) -> Claim {
        let now = unix_now();
        Claim {
            run_id,
            n_runs,
            state: ClaimState::Running,
            generation,
            host: self.me.host.clone(),
            pid: self.me.pid,
            pidns: self.me.pidns.clone(),
            token: self.new_token(),
            started: now,
            heartbeat: now,
            status: None,
        }
    }

    /// Whether the worker holding `c` is gone: its pid is dead on this host, or its heartbeat is
    /// older than `stale_after` (the only test across hosts).
    pub fn is_stale(&self, c: &Claim) -> bool {
        if c.state != ClaimState::Running {
            return false;
        }
        if c.host == self.me.host && c.pidns == self.me.pidns {
            if c.pid == self.me.pid {
                return !self.live.lock().unwrap().contains(&c.token);
            }
            if pid_alive(c.pid) == Some(false) {
                return true;
            }
        }
        unix_now() - c.heartbeat > self.stale_after.as_secs_f64()
    }

    /// Tries to claim the chunk of `n_runs` runs from `run_id`. With `retry`, a chunk recorded
    /// with failed runs may be taken again.
    pub fn acquire(&self, run_id: u64, n_runs: u64, retry: bool) -> std::io::Result<Acquire> {
        for _ in 0..4 {
            let Some(current) = self.read(run_id)? else {
                let claim = self.fresh(run_id, n_runs, 0);
                let tmp = self.write_tmp(&claim)?;
                let linked = fs::hard_link(&tmp, self.path(run_id));
                let _ = fs::remove_file(&tmp);
                match linked {
                    Ok(()) => return Ok(Acquire::Got(self.hold(&claim, false))),
                    Err(e) if e.kind() == ErrorKind::AlreadyExists => continue,
                    Err(e) => return Err(e),
                }
            };
            let takeable = match current.state {
                ClaimState::Done => retry && current.status.as_deref().is_some_and(|s| s != "ok"),
                ClaimState::Released => true,
                ClaimState::Running => self.is_stale(&current),
            };
            if !takeable {
                return Ok(if current.state == ClaimState::Done { Acquire::Done(current) } else { Acquire::Busy(current) });
            }
            let marker = self.dir.join(format!(".{run_id}.g{}", current.generation));
            match fs::OpenOptions::new().write(true).create_new(true).open(&marker) {
                Ok(_) => {}
                Err(e) if e.kind() == ErrorKind::AlreadyExists => {
                    // Someone else won this generation: see what they wrote.
                    std::thread::sleep(Duration::from_millis(5));
                    continue;
                }
                Err(e) => return Err(e),
            }
            let claim = self.fresh(run_id, n_runs, current.generation + 1);
            self.replace(&claim)?;
            return Ok(Acquire::Got(self.hold(&claim, true)));
        }
        Ok(match self.read(run_id)? {
            Some(c) if c.state == ClaimState::Done => Acquire::Done(c),
            Some(c) => Acquire::Busy(c),
            None => Acquire::Busy(self.fresh(run_id, n_runs, 0)),
        })
    }

    /// Whether `h` is still this process's claim (it is not if another worker took it over).
    pub fn owns(&self, h: &Held) -> bool {
        matches!(self.read(h.run_id), Ok(Some(c)) if c.token == h.token && c.state == ClaimState::Running)
    }

    /// Refreshes the heartbeat; false if the claim was lost.
    pub fn heartbeat(&self, h: &Held) -> std::io::Result<bool> {
        match self.read(h.run_id)? {
            Some(mut c) if c.token == h.token && c.state == ClaimState::Running => {
                c.heartbeat = unix_now();
                self.replace(&c)?;
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// Marks the chunk recorded, `ok` or `failed` (after its part files are in place).
    pub fn mark_done(&self, h: &Held, status: &str) -> std::io::Result<()> {
        self.finish(h, ClaimState::Done, Some(status.to_string()))
    }

    /// Gives the chunk back unfinished.
    pub fn release(&self, h: &Held) -> std::io::Result<()> {
        self.finish(h, ClaimState::Released, None)
    }

    fn hold(&self, c: &Claim, took_over: bool) -> Held {
        self.live.lock().unwrap().insert(c.token);
        Held { run_id: c.run_id, generation: c.generation, token: c.token, took_over }
    }

    fn finish(&self, h: &Held, state: ClaimState, status: Option<String>) -> std::io::Result<()> {
        self.live.lock().unwrap().remove(&h.token);
        match self.read(h.run_id)? {
            Some(mut c) if c.token == h.token => {
                c.state = state;
                c.status = status;
                c.heartbeat = unix_now();
                self.replace(&c)
            }
            _ => Ok(()),
        }
    }
}

fn read_claim(path: &Path) -> std::io::Result<Option<Claim>> {
    match fs::read(path) {
        Ok(bytes) => serde_json::from_slice(&bytes)
            .map(Some)
            .map_err(|e| std::io::Error::other(format!("{}: {e}", path.display()))),
        Err(e) if e.kind() == ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e),
    }
}

/// Every claim in a claims folder (skipping markers and temporary files), for `uq status`.
pub fn read_all(dir: &Path) -> anyhow::Result<Vec<Claim>> {
    let mut out = Vec::new();
    // A folder copied without its claims (as results/ commits them) has no claim.
    if !dir.exists() {
        return Ok(out);
    }
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') || name.parse::<u64>().is_err() {
            continue;
        }
        if let Some(c) = read_claim(&entry.path())? {
            out.push(c);
        }
    }
    Ok(out)
}
