//! Benchmark: the cost of the per-level analysis alone (convergence with the GCI and calibration,
//! B = 1000), in process, on grids of the refinement model.
//!
//! `cargo bench --profile dev --bench levels` (the figures go to `docs/summaries.md`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn uq(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_uq")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap();
    assert!(out.status.success(), "uq {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("levels-bench-{name}"));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn grid(name: &str, h: &str, replicates: u32, placement: &str, inputs: &str, rest: &str) -> String {
    format!(
        "name = \"{name}\"\nmodel = \"refinement\"\nseed = 11\n[design]\nkind = \"grid\"\nreplicates = {replicates}\nplacement = \"{placement}\"\n[inputs]\nh = {{ dist = \"values\", values = {h} }}\n{inputs}\n{rest}"
    )
}

fn main() {
    for (levels, replicates) in [(50usize, 200u32), (100, 1000)] {
        let hs: Vec<String> = (1..=levels).map(|i| format!("{}", i as f64 / levels as f64)).collect();
        let text = grid(
            "bench",
            &format!("[{}]", hs.join(", ")),
            replicates,
            "nested",
            "sigma = 0.1",
            &format!("[levels]\ncost = \"steps\"\n[levels.convergence]\nreference = {}\ntolerance = 0.05\n[levels.calibration]\ntarget = 40.5\n", hs[0]),
        );
        let dir = tmp(&format!("bench-{levels}"));
        std::fs::write(dir.join("study.toml"), text).unwrap();
        let results = dir.join("results");
        uq(&["plan", dir.join("study.toml").to_str().unwrap(), "--out", results.to_str().unwrap()]);
        uq(&["run", results.to_str().unwrap()]);
        let r = uq::results::Results::read(&results).unwrap();
        let sel = uq::summary::selection::Selection::of(&r);
        let options = uq::summary::Options::default();
        let (t0, cpu) = (std::time::Instant::now(), uq::cpu_time::Meter::start());
        let lv = uq::summary::levels::analyse(&r, &sel, None, &options, 7, &mut Vec::new()).unwrap().unwrap();
        println!(
            "{levels} levels x {replicates} runs = {} runs: per-level analysis {:.3} s wall, {:.3} s CPU (recommended {:?})",
            levels * replicates as usize,
            t0.elapsed().as_secs_f64(),
            cpu.elapsed_s(),
            lv.convergence.as_ref().and_then(|c| c.recommended).map(|l| lv.label(l))
        );
    }
}
