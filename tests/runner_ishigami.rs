//! The runner on a real model: every recorded Ishigami value is the function at the row's own
//! inputs, Saltelli blocks arrive intact, and the results do not depend on the worker count.

mod runner_support;
use polars::prelude::*;
use runner_support::*;

const STUDY: &str = r#"
name = "ishigami-small"
model = "ishigami"
seed = 12
claim_chunk = 7

[design]
kind = "saltelli"
n = 64

[inputs]
x1 = { dist = "uniform", low = -3.141592653589793, high = 3.141592653589793 }
x2 = { dist = "uniform", low = -3.141592653589793, high = 3.141592653589793 }
x3 = { dist = "uniform", low = -3.141592653589793, high = 3.141592653589793 }
a = 7.0
b = 0.1
"#;

#[test]
fn ishigami_values_match_the_formula_whatever_the_jobs() {
    let root = scratch("ishigami");
    write(&root, "s.toml", STUDY);
    uq_ok(&root, &["plan", "s.toml", "--out", "one"]);
    uq_ok(&root, &["plan", "s.toml", "--out", "two"]);
    uq_ok(&root, &["run", "one", "--jobs", "1"]);
    uq_ok(&root, &["run", "two", "--jobs", "2", "--batch-rows", "50"]);
    assert_each_run_once(&root.join("two"));
    assert_same_results(&root.join("one"), &root.join("two"));

    let mut n = 0;
    let mut blocks = std::collections::BTreeMap::<String, usize>::new();
    for p in parts(&root.join("two")) {
        let df = ParquetReader::new(std::fs::File::open(&p).unwrap()).finish().unwrap();
        let col = |name: &str| -> Vec<f64> { df.column(name).unwrap().f64().unwrap().into_no_null_iter().collect() };
        let (x1, x2, x3, y) = (col("x1"), col("x2"), col("x3"), col("y"));
        for i in 0..df.height() {
            let exact = x1[i].sin() + 7.0 * x2[i].sin().powi(2) + 0.1 * x3[i].powi(4) * x1[i].sin();
            assert!((y[i] - exact).abs() <= 1e-12 * exact.abs().max(1.0), "row {i}: {} vs {exact}", y[i]);
        }
        for b in df.column("block").unwrap().str().unwrap().iter() {
            *blocks.entry(b.unwrap().to_string()).or_default() += 1;
        }
        n += df.height();
    }
    assert_eq!(n, 64 * 5);
    for b in ["A", "B", "AB:x1", "AB:x2", "AB:x3"] {
        assert_eq!(blocks.get(b), Some(&64), "{b}: {blocks:?}");
    }
}
