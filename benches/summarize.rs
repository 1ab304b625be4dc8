//! Benchmark: summarizing 10^5 result rows with the Sobol bootstrap.
//!
//! `cargo bench --profile dev --bench summarize` (the dev profile's build: uq optimised, polars
//! not, as `uq summarize` runs from `cargo run`)
//!
//! Writes a Saltelli folder of Ishigami rows with one inert fourth input (N = 2^14, 6 blocks:
//! 98 304 rows in 24 part files), then times `uq summarize` on it (reading, every estimate with
//! 1000 bootstrap resamples, figures and report). The figures go to `docs/summaries.md`.

#[path = "../tests/summary_support/mod.rs"]
mod summary_support;

use std::time::Instant;
use summary_support::*;

fn main() {
    let n = 1 << 14;
    let names = ["x1", "x2", "x3", "x4"];
    let design = uq::stats::design::saltelli(n, 4, 5).unwrap();
    let rows: Vec<Row> = design
        .points
        .rows()
        .zip(&design.labels)
        .enumerate()
        .map(|(id, (u, label))| {
            let x: Vec<f64> = u.iter().map(|u| std::f64::consts::PI * (2.0 * u - 1.0)).collect();
            let block = match label.block {
                uq::stats::design::Block::A => "A".to_string(),
                uq::stats::design::Block::B => "B".to_string(),
                uq::stats::design::Block::AB(i) => format!("AB:{}", names[i]),
            };
            Row { run_id: id as u64, block, sample: label.sample as u64, replicate: 0, seed_placement: 1, result: RunResult::ok(vec![ishigami(&x)]), inputs: x }
        })
        .collect();
    let dir = fresh_dir("bench");
    let study = "name = \"bench\"\nmodel = \"ishigami\"\nseed = 1\n[design]\nkind = \"saltelli\"\nn = 16384\n";
    write(&dir, study, &names, &["y"], &rows, 4096, &(0..rows.len()).collect::<Vec<_>>());

    let opts = uq::summary::Options::default();
    let cpu = uq::cpu_time::Meter::start();
    let t = Instant::now();
    let (results, s) = uq::summary::summarize(&dir, &opts).unwrap();
    let estimate = t.elapsed().as_secs_f64();
    let t = Instant::now();
    uq::summary::output::write(&dir, &results, &s).unwrap();
    let write = t.elapsed().as_secs_f64();
    let cpu = cpu.elapsed_s();
    println!(
        "rows {} (N = {n}, d = 4): read + estimate {estimate:.2} s, figures + report + tables {write:.2} s, total {:.2} s wall, {cpu:.2} s CPU of this thread; S1 = {:?}",
        rows.len(),
        estimate + write,
        s.sobol.iter().map(|r| (r.s1.value * 1e3).round() / 1e3).collect::<Vec<_>>()
    );
    assert_eq!(s.selection.n_used, rows.len());
}
