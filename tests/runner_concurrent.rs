//! Two `uq run` processes on one results folder share the work: each run is recorded exactly
//! once, both contribute, and the results are those of a single process.

mod runner_support;
use runner_support::*;
use std::time::Duration;

const STUDY: &str = r#"
name = "shared"
model = "noop"
seed = 11
claim_chunk = 3

[design]
kind = "mc"
n = 20
replicates = 2

[inputs]
x1 = { dist = "uniform", low = 0.0, high = 5.0 }
x3 = { dist = "uniform", low = -5.0, high = 0.0 }
delay_s = 0.05
"#;

#[test]
fn two_processes_do_each_run_exactly_once() {
    let root = scratch("concurrent");
    write(&root, "shared.toml", STUDY);
    uq_ok(&root, &["plan", "shared.toml", "--out", "ref"]);
    uq_ok(&root, &["run", "ref", "--jobs", "2"]);
    uq_ok(&root, &["plan", "shared.toml", "--out", "both"]);

    let mut a = spawn(&root, &["run", "both", "--jobs", "2", "--batch-rows", "4"]);
    let mut b = spawn(&root, &["run", "both", "--jobs", "2", "--batch-rows", "4"]);
    assert!(wait_exit(&mut a, Duration::from_secs(30)).success());
    assert!(wait_exit(&mut b, Duration::from_secs(30)).success());

    let both = root.join("both");
    assert_each_run_once(&both);
    assert_eq!(all_rows(&both).len(), 40);
    assert_same_results(&both, &root.join("ref"));
    let workers = workers(&both);
    assert_eq!(workers.len(), 2, "both processes should have run something: {workers:?}");
}

/// A worker stopped (`kill -STOP`: a suspended laptop, a starved VM) for longer than
/// `--stale-after` loses its claim to another worker; resumed, it must notice, drop what it
/// finished of that chunk and carry on, never record a run twice and never panic.
#[test]
fn a_worker_stopped_past_stale_after_gives_its_chunk_up_cleanly() {
    let root = scratch("stopped");
    let study = STUDY.replace("n = 20\nreplicates = 2", "n = 3\nreplicates = 2").replace("claim_chunk = 3", "claim_chunk = 2").replace("delay_s = 0.05", "delay_s = 0.6");
    write(&root, "stopped.toml", &study);
    uq_ok(&root, &["plan", "stopped.toml", "--out", "ref"]);
    uq_ok(&root, &["run", "ref", "--jobs", "1"]);
    uq_ok(&root, &["plan", "stopped.toml", "--out", "both"]);
    let both = root.join("both");
    let args = ["run", "both", "--jobs", "1", "--batch-rows", "1", "--stale-after", "0.5"];
    let mut a = spawn(&root, &args);
    // Stop A inside the first run of its first chunk (each run takes 0.6 s), for 1.5 s.
    std::thread::sleep(Duration::from_millis(300));
    let signal = |sig: &str| assert!(std::process::Command::new("kill").args([sig, &a.id().to_string()]).status().unwrap().success());
    signal("-STOP");
    std::thread::sleep(Duration::from_millis(1500));
    // B finds A's claim silent for longer than --stale-after, takes it over and does everything.
    uq_ok(&root, &args);
    assert_eq!(all_rows(&both).len(), 6, "B recorded every run");
    signal("-CONT");
    let status = wait_exit(&mut a, Duration::from_secs(30));
    let mut err = String::new();
    std::io::Read::read_to_string(a.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(status.success(), "A after its claim was taken over: {status}\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_each_run_once(&both);
    assert_same_results(&both, &root.join("ref"));
}
