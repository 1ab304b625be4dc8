//! `uq status DIR --rows`: the recorded rows for tools that do not read Parquet, one JSON object
//! per finished run, the same numbers as the part files; and `uq status` on a folder copied
//! without its claims (as `results/` commits them).

mod runner_support;
use runner_support::*;

const STUDY: &str = r#"
name = "rows"
model = "noop"
seed = 11

[design]
kind = "lhs"
n = 7

[inputs]
x1 = { dist = "uniform", low = -1.0, high = 1.0 }
x2 = { dist = "normal", mean = 10.0, sd = 2.0 }
"#;

fn rows(root: &std::path::Path, dir: &str) -> Vec<serde_json::Value> {
    let out = uq_ok(root, &["status", dir, "--rows"]);
    String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).expect("one JSON object per line")).collect()
}

#[test]
fn rows_are_the_part_files_rows_and_need_no_claims() {
    let root = scratch("status-rows");
    write(&root, "rows.toml", STUDY);
    uq_ok(&root, &["plan", "rows.toml"]);
    let results = root.join("results/rows");
    assert!(rows(&root, "results/rows").is_empty(), "nothing has run yet");
    uq_ok(&root, &["run", "results/rows", "--jobs", "2"]);

    // The same numbers, read a second way (the summaries' reader of the part files), to the bit:
    // JSON carries the shortest representation that reads back as the same double.
    let r = uq::results::Results::read(&results).unwrap();
    let got = rows(&root, "results/rows");
    assert_eq!(got.len(), 7);
    for (row, plan) in got.iter().zip(&r.plan) {
        let f = &r.finished[&plan.run_id];
        assert_eq!(row["run_id"].as_u64(), Some(plan.run_id));
        assert_eq!(row["seed_placement"].as_str(), Some(plan.seeds.placement.to_string().as_str()), "the seed as a string, every digit");
        assert_eq!(row["status"], "ok");
        for (name, &v) in r.inputs.iter().zip(&plan.values) {
            assert_eq!(row[name].as_f64().map(f64::to_bits), Some(v.to_bits()), "input {name}");
        }
        for (name, &v) in r.outputs.iter().zip(&f.outputs) {
            assert_eq!(row[name].as_f64().map(f64::to_bits), Some(v.to_bits()), "output {name}");
        }
        // The noop model's known answer: y = x1 + x2.
        let (x1, x2, y) = (row["x1"].as_f64().unwrap(), row["x2"].as_f64().unwrap(), row["y"].as_f64().unwrap());
        assert_eq!(y, x1 + x2);
    }

    // Without the claims folder (a committed results folder) status still counts the runs.
    std::fs::remove_dir_all(results.join("claims")).unwrap();
    let status = uq_ok(&root, &["status", "results/rows", "--json"]);
    let status: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!((status["ok"].as_u64(), status["pending"].as_u64()), (Some(7), Some(0)), "{status}");
    assert_eq!(rows(&root, "results/rows").len(), 7);
}
