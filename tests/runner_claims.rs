//! Claims between workers: exactly one of many racing workers wins a chunk or a takeover, a live
//! claim from another host is respected, and one whose heartbeat stopped is taken over.

mod runner_support;
use runner_support::*;
use std::sync::{Arc, Barrier};
use std::time::Duration;
use uq::runner::claims::{unix_now, Acquire, Claims, Worker};

/// Worker `i` as if on its own host: only heartbeats tell whether it is alive.
fn claims(dir: &std::path::Path, i: u32) -> Claims {
    let me = Worker { host: format!("host-{i}"), pid: 1000 + i, pidns: String::new() };
    Claims::new(dir.to_path_buf(), me, Duration::from_secs(60))
}

/// `n` workers race for the same chunk; returns how many won.
fn race(dir: &std::path::Path, first_worker: u32, n: u32, retry: bool) -> usize {
    let barrier = Arc::new(Barrier::new(n as usize));
    let handles: Vec<_> = (first_worker..first_worker + n)
        .map(|i| {
            let (dir, barrier) = (dir.to_path_buf(), barrier.clone());
            std::thread::spawn(move || {
                let c = claims(&dir, i);
                barrier.wait();
                matches!(c.acquire(0, 4, retry).unwrap(), Acquire::Got(_))
            })
        })
        .collect();
    handles.into_iter().map(|h| h.join().unwrap()).filter(|&won| won).count()
}

/// Edits the claim file of chunk 0 as another worker's history would have left it.
fn edit(dir: &std::path::Path, f: impl FnOnce(&mut serde_json::Value)) {
    let path = dir.join("0");
    let mut claim: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    f(&mut claim);
    std::fs::write(&path, claim.to_string()).unwrap();
}

#[test]
fn one_winner_for_a_free_chunk_and_for_each_takeover() {
    let dir = scratch("claims-race");
    assert_eq!(race(&dir, 0, 8, false), 1, "a free chunk");
    assert_eq!(race(&dir, 10, 8, false), 0, "a live worker's chunk");
    edit(&dir, |c| c["heartbeat"] = serde_json::json!(unix_now() - 61.0)); // silent > stale_after
    assert_eq!(race(&dir, 20, 8, false), 1, "a dead worker's chunk");
    edit(&dir, |c| c["state"] = serde_json::json!("released"));
    assert_eq!(race(&dir, 30, 8, false), 1, "a released chunk");
    edit(&dir, |c| {
        c["state"] = serde_json::json!("done");
        c["status"] = serde_json::json!("failed");
    });
    assert_eq!(race(&dir, 40, 8, false), 0, "a done chunk is not taken without --retry-failed");
    assert_eq!(race(&dir, 50, 8, true), 1, "a chunk with failed runs, retried");
    let claim: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("0")).unwrap()).unwrap();
    assert_eq!(claim["generation"], 3, "each takeover is one generation");
    assert_eq!(claim["state"], "running");
}

const STUDY: &str = r#"
name = "hosts"
model = "noop"
seed = 8
claim_chunk = 1

[design]
kind = "mc"
n = 6

[inputs]
x1 = { dist = "uniform", low = 0.0, high = 1.0 }
"#;

/// A running claim on run 0 by a worker on another host, last heard of `age` seconds ago.
fn foreign_claim(results: &std::path::Path, age: f64) {
    let now = unix_now();
    let claim = serde_json::json!({
        "run_id": 0, "n_runs": 1, "state": "running", "generation": 0, "host": "node-b", "pid": 1,
        "pidns": "", "token": 77, "started": now - age, "heartbeat": now - age, "status": null
    });
    std::fs::write(results.join("claims/0"), claim.to_string()).unwrap();
}

#[test]
fn a_live_claim_on_another_host_is_respected_and_a_silent_one_taken_over() {
    let root = scratch("claims-hosts");
    write(&root, "hosts.toml", STUDY);
    uq_ok(&root, &["plan", "hosts.toml"]);
    let results = root.join("results/hosts");

    foreign_claim(&results, 1.0);
    uq_ok(&root, &["run", "results/hosts", "--no-wait"]);
    assert_eq!(all_rows(&results).len(), 5, "run 0 is left to its live owner");
    let status = uq_ok(&root, &["status", "results/hosts", "--json"]);
    let status: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!(status["ok"], 5);
    assert_eq!(status["claimed"], 1);
    assert_eq!(status["claims"][0]["host"], "node-b");
    assert_eq!(status["claims"][0]["stale"], false);

    foreign_claim(&results, 120.0); // silent for longer than --stale-after (60 s)
    let status = uq_ok(&root, &["status", "results/hosts", "--json"]);
    let status: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!((status["claimed"].as_u64(), status["stale"].as_u64()), (Some(0), Some(1)));
    uq_ok(&root, &["run", "results/hosts"]);
    assert_eq!(latest_rows(&results).len(), 6);
    assert_each_run_once(&results);

    // The cost `uq status` states is the rows' own: their cpu_s summed, read a second way.
    let r = uq::results::Results::read(&results).unwrap();
    let cpu: f64 = r.finished.values().map(|f| f.cpu_s).sum();
    let status = uq_ok(&root, &["status", "results/hosts", "--json"]);
    let status: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!((status["rows_without_cpu_s"].as_u64(), status["cpu_s_to_go"].as_f64()), (Some(0), Some(0.0)));
    assert!(cpu.is_finite() && (status["cpu_s"].as_f64().unwrap() - cpu).abs() <= 1e-12 * cpu.max(1e-9), "{status}");
    assert!((status["cpu_s_per_ok_run"].as_f64().unwrap() - cpu / 6.0).abs() <= 1e-12 * cpu.max(1e-9), "{status}");
}

/// A takeover killed between linking its marker and renaming its claim leaves the marker as the
/// claim in force: a live owner's marker is respected, a silent one's is taken over through the
/// next marker, and every reader (the owner's own checks included) follows the markers.
#[test]
fn an_unpublished_takeover_is_the_claim_in_force() {
    let dir = scratch("claims-unpublished");
    let a = claims(&dir, 1);
    let Acquire::Got(_) = a.acquire(0, 4, false).unwrap() else { panic!("a free chunk") };
    edit(&dir, |c| c["heartbeat"] = serde_json::json!(unix_now() - 61.0));
    // Worker 2 wins generation 1 but "dies" before its rename: write the marker by hand.
    let mut won: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("0")).unwrap()).unwrap();
    won["generation"] = 1.into();
    won["host"] = "host-2".into();
    won["token"] = 222.into();
    won["heartbeat"] = unix_now().into();
    std::fs::write(dir.join(".0.g0"), won.to_string()).unwrap();
    let b = claims(&dir, 3);
    assert!(matches!(b.acquire(0, 4, false).unwrap(), Acquire::Busy(c) if c.host == "host-2" && c.generation == 1), "a live marker is respected");
    let c = b.current(0).unwrap().unwrap();
    assert_eq!((c.generation, c.token), (1, 222));

    won["heartbeat"] = (unix_now() - 61.0).into();
    std::fs::write(dir.join(".0.g0"), won.to_string()).unwrap();
    let Acquire::Got(h) = b.acquire(0, 4, false).unwrap() else { panic!("a silent marker is taken over") };
    assert_eq!(h.generation, 2);
    assert!(b.owns(&h) && dir.join(".0.g1").exists());
    let named: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("0")).unwrap()).unwrap();
    assert_eq!((named["generation"].as_u64(), named["host"].as_str()), (Some(2), Some("host-3")), "published under the claim's name");
    assert!(b.heartbeat(&h).unwrap());
}
