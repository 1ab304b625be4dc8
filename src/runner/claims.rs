//! Atomic claims: how any number of `uq run` processes, on any machines sharing the results
//! folder, agree on who runs what without a server.
//!
//! Runs are claimed in chunks of consecutive run ids, fixed at plan time (`claim_chunk` in the
//! manifest: 1 for slow models, hundreds for fast ones, so 10^5 fast runs make a few hundred
//! claims, not 10^5). `claims/<run_id>` (the chunk's first run) is one small JSON file, the
//! chunk's lock and, once its runs are recorded, its tombstone.
//!
//! The invariant: a claim becomes visible only complete, and every file operation leaves a state
//! the next worker can read and take over, whatever instant a process is killed at.
//! - A free chunk is claimed by writing a private temporary file and hard-linking it to
//!   `claims/<run_id>`: `link` fails if the name exists, also on NFS (no `O_EXCL` needed).
//! - The owner refreshes its heartbeat, and finally marks the chunk `done` or `released`, by
//!   writing a temporary file and renaming it over the claim.
//! - A claim whose owner died (same host: its pid is gone; any host: no heartbeat for
//!   `stale_after`), a released claim and, with `--retry-failed`, a chunk with failed runs are
//!   *taken over*. The taker writes the claim of the next generation to a temporary file and
//!   hard-links it to the marker `claims/.<run_id>.g<generation>`: only one worker can create that
//!   name, and it holds the winner's whole claim from the instant it exists. The winner then
//!   renames its temporary file over `claims/<run_id>`. Until that rename the marker is the claim
//!   in force ([`Claims::current`]); a taker killed between the two leaves a marker that is an
//!   ordinary claim of a dead worker, taken over in turn. Markers are kept, so a generation is
//!   won at most once.
//! - A marker with no claim in it (uq before this protocol created it empty, then wrote the
//!   claim) counts as a claim of an unknown taker whose heartbeat is the marker's mtime.
//! - Temporary files of killed writers are removed by the next `uq run` once they are older than
//!   `stale_after` ([`crate::results::atomic::remove_stale_temporaries`]).
//!
//! docs/cluster.md lists what a kill leaves at each step, with the failpoint that tests it
//! ([`crate::failpoint`]). Claims are not fsynced: they guard work, they are not results (part
//! files are synced). Clocks only matter across hosts (heartbeats are Unix times): keep them in
//! sync (NTP) to well under `stale_after`.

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

    fn tmp_path(&self, run_id: u64) -> PathBuf {
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        self.dir.join(format!(".{run_id}.tmp-{}-{n}", self.me.file_tag()))
    }

    fn new_token(&self) -> u64 {
        self.token_base.wrapping_add(self.counter.fetch_add(1, Ordering::Relaxed).wrapping_mul(0x9E37_79B9_7F4A_7C15))
    }

    /// The claim in force for the chunk from `run_id` (see the module's invariant); `None` if it
    /// was never claimed.
    pub fn current(&self, run_id: u64) -> std::io::Result<Option<Claim>> {
        current_in(&self.dir, run_id)
    }

    fn write_tmp(&self, claim: &Claim) -> std::io::Result<PathBuf> {
        let tmp = self.tmp_path(claim.run_id);
        let written = fs::File::create(&tmp)
            .and_then(|mut f| f.write_all(&serde_json::to_vec(claim).map_err(std::io::Error::other)?));
        if let Err(e) = written {
            let _ = fs::remove_file(&tmp);
            return Err(e);
        }
        Ok(tmp)
    }

    /// Replaces the claim file atomically (unsynced: a claim guards work, it is not a result),
    /// passing the failpoint `at` between the temporary's write and its rename.
    fn replace(&self, claim: &Claim, at: &'static str) -> std::io::Result<()> {
        let tmp = self.write_tmp(claim)?;
        crate::failpoint::hit(at);
        fs::rename(&tmp, self.path(claim.run_id)).inspect_err(|_| {
            let _ = fs::remove_file(&tmp);
        })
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
    /// older than `stale_after` (the only test across hosts, and for a marker's unknown taker).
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
        // Each lost race means another worker's claim is now in force, which the next read
        // sees whole: a second round of a loop only follows a claim that changed meanwhile.
        for _ in 0..4 {
            let Some(current) = self.current(run_id)? else {
                let claim = self.fresh(run_id, n_runs, 0);
                let tmp = self.write_tmp(&claim)?;
                crate::failpoint::hit("claim.tmp");
                let linked = fs::hard_link(&tmp, self.path(run_id));
                crate::failpoint::hit("claim.linked");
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
            let claim = self.fresh(run_id, n_runs, current.generation + 1);
            let tmp = self.write_tmp(&claim)?;
            crate::failpoint::hit("takeover.tmp");
            match fs::hard_link(&tmp, marker_path(&self.dir, run_id, current.generation)) {
                Ok(()) => {}
                Err(e) => {
                    let _ = fs::remove_file(&tmp);
                    if e.kind() == ErrorKind::AlreadyExists {
                        continue; // another worker won this generation: its marker is now in force
                    }
                    return Err(e);
                }
            }
            crate::failpoint::hit("takeover.marker");
            let held = self.hold(&claim, true);
            fs::rename(&tmp, self.path(run_id))?;
            crate::failpoint::hit("takeover.published");
            return Ok(Acquire::Got(held));
        }
        Ok(match self.current(run_id)? {
            Some(c) if c.state == ClaimState::Done => Acquire::Done(c),
            Some(c) => Acquire::Busy(c),
            None => Acquire::Busy(self.fresh(run_id, n_runs, 0)),
        })
    }

    /// Whether `h` is still this process's claim (it is not if another worker took it over).
    pub fn owns(&self, h: &Held) -> bool {
        matches!(self.current(h.run_id), Ok(Some(c)) if c.token == h.token && c.state == ClaimState::Running)
    }

    /// Refreshes the heartbeat; false if the claim was lost.
    pub fn heartbeat(&self, h: &Held) -> std::io::Result<bool> {
        match self.current(h.run_id)? {
            Some(mut c) if c.token == h.token && c.state == ClaimState::Running => {
                c.heartbeat = unix_now();
                self.replace(&c, "heartbeat.tmp")?;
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
        match self.current(h.run_id)? {
            Some(mut c) if c.token == h.token => {
                c.state = state;
                c.status = status;
                c.heartbeat = unix_now();
                let done = state == ClaimState::Done;
                self.replace(&c, if done { "done.tmp" } else { "release.tmp" })?;
                if done {
                    crate::failpoint::hit("done.renamed");
                }
                Ok(())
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

/// The marker whose creator won generation `generation + 1` of the chunk from `run_id`.
fn marker_path(dir: &Path, run_id: u64, generation: u64) -> PathBuf {
    dir.join(format!(".{run_id}.g{generation}"))
}

/// The claim in force: the named claim, followed through the markers of takeovers that won a
/// generation but did not publish it under the claim's name (their taker was killed in between,
/// or is about to rename).
fn current_in(dir: &Path, run_id: u64) -> std::io::Result<Option<Claim>> {
    let Some(mut c) = read_claim(&dir.join(run_id.to_string()))? else { return Ok(None) };
    loop {
        let marker = marker_path(dir, run_id, c.generation);
        let bytes = match fs::read(&marker) {
            Ok(b) => b,
            Err(e) if e.kind() == ErrorKind::NotFound => return Ok(Some(c)),
            Err(e) => return Err(e),
        };
        c = match serde_json::from_slice::<Claim>(&bytes) {
            Ok(next) if next.run_id == run_id && next.generation == c.generation + 1 => next,
            // An empty marker (see the module's invariant): its taker is unknown, so it is held
            // like a claim on another host, until the marker is `stale_after` old.
            _ => {
                let t = fs::metadata(&marker)?.modified().ok().and_then(|m| m.duration_since(UNIX_EPOCH).ok()).map_or(0.0, |d| d.as_secs_f64());
                Claim {
                    run_id,
                    n_runs: c.n_runs,
                    state: ClaimState::Running,
                    generation: c.generation + 1,
                    host: String::new(),
                    pid: 0,
                    pidns: String::new(),
                    token: 0,
                    started: t,
                    heartbeat: t,
                    status: None,
                }
            }
        };
    }
}

/// The claims of a folder as `uq status` reads them.
#[derive(Debug, Default)]
pub struct AllClaims {
    /// The claim in force of every chunk.
    pub claims: Vec<Claim>,
    /// Chunks whose claim cannot be read (a file edited or truncated by hand): no worker can take
    /// these over, and `uq run` stops with the same error.
    pub unreadable: Vec<(u64, String)>,
}

/// The claim in force of every chunk in a claims folder, for `uq status`.
pub fn read_all(dir: &Path) -> anyhow::Result<AllClaims> {
    let mut out = AllClaims::default();
    // A folder copied without its claims (as results/ commits them) has no claim.
    if !dir.exists() {
        return Ok(out);
    }
    for entry in fs::read_dir(dir)? {
        let name = entry?.file_name();
        let Ok(run_id) = name.to_string_lossy().parse::<u64>() else { continue };
        match current_in(dir, run_id) {
            Ok(Some(c)) => out.claims.push(c),
            Ok(None) => {}
            Err(e) => out.unreadable.push((run_id, e.to_string())),
        }
    }
    out.unreadable.sort();
    Ok(out)
}

/// A claim taken over from a marker that holds no claim: the worker that made it is unknown.
pub fn unknown_taker(c: &Claim) -> bool {
    c.host.is_empty() && c.pid == 0 && c.token == 0
}
