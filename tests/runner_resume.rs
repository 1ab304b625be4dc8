//! A `uq run` killed (SIGKILL) or interrupted (SIGINT, SIGTERM) in the middle of a study, then run again,
//! ends with exactly the results of an uninterrupted run: every run recorded once, bit for bit
//! the same numbers, whatever the worker count.

mod runner_support;
use runner_support::*;
use std::time::Duration;

/// 30 runs of 0.1 s each: long enough to stop a process in the middle, short enough for a test.
const STUDY: &str = r#"
name = "resume"
model = "noop"
seed = 7

[design]
kind = "lhs"
n = 30

[inputs]
x1 = { dist = "uniform", low = -1.0, high = 1.0 }
x2 = { dist = "normal", mean = 10.0, sd = 2.0 }
delay_s = 0.1
"#;

/// Plans the study into `root/out`, claiming runs in chunks of `chunk`.
fn planned(root: &std::path::Path, out: &str, chunk: u64) -> std::path::PathBuf {
    write(root, "resume.toml", &format!("claim_chunk = {chunk}\n{STUDY}"));
    uq_ok(root, &["plan", "resume.toml", "--out", out]);
    root.join(out)
}

fn claim_states(results: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(results.join("claims"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with('.'))
        .map(|p| {
            let v: serde_json::Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
            v["state"].as_str().unwrap().to_string()
        })
        .collect()
}

#[test]
fn sigkill_in_the_middle_then_resume_gives_the_uninterrupted_results() {
    let root = scratch("resume-kill");
    let reference = planned(&root, "ref", 4);
    uq_ok(&root, &["run", "ref", "--jobs", "2"]);
    assert_eq!(latest_rows(&reference).len(), 30);

    // Chunks of 4 runs: the killed worker leaves chunks partly recorded; the next takes them
    // over and does only their missing runs.
    let a = planned(&root, "a", 4);
    let mut child = spawn(&root, &["run", "a", "--jobs", "2", "--batch-rows", "3"]);
    wait_for_rows(&a, 6, Duration::from_secs(20));
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    let partial = all_rows(&a).len();
    assert!(partial < 30, "the kill came too late to test anything ({partial} rows)");
    assert!(claim_states(&a).iter().any(|s| s == "running"), "a killed worker leaves its claims behind");

    // The dead worker's claims are taken over at once (same host, its pid is gone).
    uq_ok(&root, &["run", "a", "--jobs", "1"]);
    assert_each_run_once(&a);
    assert_same_results(&a, &reference);
    assert!(claim_states(&a).iter().all(|s| s == "done"));

    // Nothing is left to do: a third run writes nothing.
    let n_parts = parts(&a).len();
    uq_ok(&root, &["run", "a"]);
    assert_eq!(parts(&a).len(), n_parts);
}

#[test]
fn ctrl_c_stops_cleanly_and_the_next_run_finishes_the_study() {
    stop_cleanly_then_finish("INT");
}

/// SIGTERM (what Slurm sends at a time limit, on preemption and `scancel`) is a Ctrl-C.
#[test]
fn sigterm_stops_cleanly_like_ctrl_c() {
    stop_cleanly_then_finish("TERM");
}

fn stop_cleanly_then_finish(sig: &str) {
    let root = scratch(&format!("resume-sig{sig}"));
    let reference = planned(&root, "ref", 1);
    uq_ok(&root, &["run", "ref", "--jobs", "3"]);

    let b = planned(&root, "b", 1);
    let mut child = spawn(&root, &["run", "b", "--jobs", "2", "--batch-rows", "3"]);
    wait_for_rows(&b, 4, Duration::from_secs(20));
    signal(&child, sig);
    let status = wait_exit(&mut child, Duration::from_secs(10));
    assert_eq!(status.code(), Some(130), "SIG{sig} stops cleanly with exit code 130");
    let partial = all_rows(&b).len();
    assert!(partial < 30, "Ctrl-C came too late to test anything ({partial} rows)");
    // Stopped runs were given back, finished ones written: no claim is left running.
    let states = claim_states(&b);
    assert!(states.iter().all(|s| s == "done" || s == "released"), "{states:?}");
    assert_eq!(states.iter().filter(|s| *s == "done").count(), partial);

    uq_ok(&root, &["run", "b", "--jobs", "2"]);
    assert_each_run_once(&b);
    assert_same_results(&b, &reference);
}
