//! Failed runs are recorded with their reason and redone only with `--retry-failed`;
//! `--run-timeout` and `--max-runs` bound what one `uq run` does.

mod runner_support;
use runner_support::*;

const STUDY: &str = r#"
name = "slow"
model = "noop"
seed = 3

[design]
kind = "mc"
n = 4

[inputs]
x1 = { dist = "uniform", low = 0.0, high = 1.0 }
delay_s = 0.4
"#;

fn statuses(results: &std::path::Path) -> Vec<(u64, u64, String)> {
    all_rows(results)
        .into_iter()
        .map(|(id, attempt, row)| {
            let status = row.split(' ').find_map(|kv| kv.strip_prefix("status=")).unwrap();
            let status = status.trim_matches('"').to_string();
            (id, attempt, status)
        })
        .collect()
}

#[test]
fn timeouts_are_recorded_and_retried_only_on_request() {
    let root = scratch("retry");
    write(&root, "slow.toml", STUDY);
    uq_ok(&root, &["plan", "slow.toml", "--out", "r"]);
    let r = root.join("r");

    uq_ok(&root, &["run", "r", "--jobs", "2", "--run-timeout", "0.05"]);
    let first = statuses(&r);
    assert_eq!(first.len(), 4);
    assert!(first.iter().all(|(_, a, s)| *a == 1 && s == "timeout"), "{first:?}");
    let row = &all_rows(&r)[0].2;
    assert!(row.contains("stopped before the delay was over"), "the reason is recorded: {row}");

    // Without --retry-failed a failed run stays recorded as it is.
    uq_ok(&root, &["run", "r", "--jobs", "2"]);
    assert_eq!(statuses(&r).len(), 4);

    uq_ok(&root, &["run", "r", "--jobs", "2", "--retry-failed"]);
    let after = statuses(&r);
    assert_eq!(after.len(), 8, "a retry adds rows, it never rewrites: {after:?}");
    let latest = latest_rows(&r);
    assert_eq!(latest.len(), 4);
    assert!(latest.values().all(|row| row.contains("status=\"ok\"") && row.contains("attempt=2")));

    // All ok now: nothing to retry.
    uq_ok(&root, &["run", "r", "--retry-failed"]);
    assert_eq!(statuses(&r).len(), 8);
    assert_each_run_once(&r);
}

#[test]
fn max_runs_bounds_one_invocation() {
    let root = scratch("max-runs");
    write(&root, "slow.toml", &STUDY.replace("delay_s = 0.4", "delay_s = 0.0"));
    uq_ok(&root, &["plan", "slow.toml", "--out", "m"]);
    let m = root.join("m");
    let out = uq_ok(&root, &["run", "m", "--jobs", "2", "--max-runs", "3", "--json"]);
    assert_eq!(all_rows(&m).len(), 3);
    // --json: one object a line, the last one the end of this invocation.
    let text = String::from_utf8(out.stdout).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    assert_eq!(last["event"], "finished");
    assert_eq!((last["total"].as_u64(), last["ok"].as_u64(), last["finished_here"].as_u64()), (Some(4), Some(3), Some(3)));
    uq_ok(&root, &["run", "m", "--jobs", "2"]);
    assert_eq!(all_rows(&m).len(), 4);
    assert_each_run_once(&m);
    // Not a results folder: an input error.
    let out = uq(&root, &["run", "nowhere"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nowhere is not a results folder"));
}

/// Runs are taken replicate by replicate (in blocks of one replicate per worker), so a study
/// stopped early (here by `--max-runs`) holds whole replicates: every grid level at its first
/// placements, not the first levels alone.
#[test]
fn a_study_stopped_early_holds_whole_replicates() {
    for jobs in ["1", "2"] {
        stopped_early_holds_whole_replicates(jobs);
    }
}

fn stopped_early_holds_whole_replicates(jobs: &str) {
    let root = scratch(&format!("retry-balanced-{jobs}"));
    write(
        &root,
        "grid.toml",
        "name = \"grid\"\nmodel = \"noop\"\nseed = 5\n[design]\nkind = \"grid\"\nreplicates = 4\n[inputs]\nx1 = { dist = \"values\", values = [0.0, 0.5, 1.0] }\n",
    );
    uq_ok(&root, &["plan", "grid.toml", "--out", "g"]);
    let g = root.join("g");
    uq_ok(&root, &["run", "g", "--jobs", jobs, "--max-runs", "6"]);

    let plan = uq::results::Results::open(&g).unwrap();
    let mut held: Vec<(u64, u64)> = latest_rows(&g)
        .keys()
        .map(|id| plan.plan.iter().find(|r| r.run_id == *id).map(|r| (r.replicate, r.sample)).unwrap())
        .collect();
    held.sort();
    // The plan numbers the runs level by level; the first six taken are replicates 0 and 1 of
    // each of the three levels.
    assert_eq!(held, vec![(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)], "--jobs {jobs}");
}
