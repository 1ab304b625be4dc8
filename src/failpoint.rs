//! Failpoints: named places in the claim, run and record path where a test can have the process
//! killed, to check that every state a kill can leave on disk is one the next worker resumes from.
//!
//! `UQ_FAILPOINT=name:count` (several separated by commas) sends this process SIGKILL the
//! `count`-th time (1-based) any thread reaches `name`. Without the variable a failpoint is one
//! relaxed load. SIGKILL rather than `abort` or `exit`: nothing is flushed, unwound or removed,
//! exactly as when the kernel's OOM killer or a scheduler's preemption ends a worker.
//! docs/cluster.md lists every failpoint and what a kill there leaves.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

/// Every failpoint, in the order a run passes them; `UQ_FAILPOINT` naming another is refused.
pub const ALL: &[&str] = &[
    "claim.tmp",
    "claim.linked",
    "takeover.tmp",
    "takeover.marker",
    "takeover.published",
    "heartbeat.tmp",
    "run.evaluated",
    "part.tmp",
    "part.renamed",
    "done.tmp",
    "done.renamed",
    "release.tmp",
];

#[derive(Debug)]
struct Armed {
    name: String,
    at: u64,
    hits: AtomicU64,
}

fn armed() -> &'static [Armed] {
    static ARMED: OnceLock<Vec<Armed>> = OnceLock::new();
    ARMED.get_or_init(|| match std::env::var("UQ_FAILPOINT") {
        Ok(spec) => parse(&spec).unwrap_or_else(|e| {
            eprintln!("error: UQ_FAILPOINT={spec:?}: {e}");
            std::process::exit(2)
        }),
        Err(_) => Vec::new(),
    })
}

fn parse(spec: &str) -> Result<Vec<Armed>, String> {
    spec.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|item| {
            let (name, count) = item.trim().split_once(':').unwrap_or((item.trim(), "1"));
            if !ALL.contains(&name) {
                return Err(format!("no failpoint {name:?}; the failpoints are {}", ALL.join(", ")));
            }
            let at = count.parse::<u64>().ok().filter(|&n| n >= 1).ok_or_else(|| format!("count {count:?} of {name}: a whole number >= 1"))?;
            Ok(Armed { name: name.to_string(), at, hits: AtomicU64::new(0) })
        })
        .collect()
}

/// Checks `UQ_FAILPOINT` once, so a misspelt failpoint fails the command at its start rather than
/// silently never firing.
pub fn check_environment() {
    armed();
}

/// The failpoint `name`: kills this process if `UQ_FAILPOINT` says this is its hit.
pub fn hit(name: &'static str) {
    debug_assert!(ALL.contains(&name), "failpoint {name} is not listed in failpoint::ALL");
    for a in armed().iter().filter(|a| a.name == name) {
        if a.hits.fetch_add(1, Ordering::SeqCst) + 1 == a.at {
            eprintln!("failpoint {name}:{} reached: SIGKILL", a.at);
            // SAFETY: kill(2) on our own pid has no memory-safety preconditions.
            unsafe {
                libc::kill(libc::getpid(), libc::SIGKILL);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failpoint_spec_is_read_and_checked() {
        let a = parse("part.tmp:3, done.renamed").unwrap();
        assert_eq!((a[0].name.as_str(), a[0].at), ("part.tmp", 3));
        assert_eq!((a[1].name.as_str(), a[1].at), ("done.renamed", 1));
        assert!(parse("part.tmpp:1").unwrap_err().contains("no failpoint \"part.tmpp\""));
        assert!(parse("part.tmp:0").unwrap_err().contains(">= 1"));
    }
}
