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
