//! `uq bench`: engine throughput and memory on dense settled piles (800 and 20 000 spheres,
//! one thread). Peak memory is the process's VmHWM from `/proc/self/status`.

use crate::dem::bench::{BenchReport, BenchSpec, run as run_bench};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print the reports as JSON.
    #[arg(long)]
    pub json: bool,
    /// A reduced run for CI smoke tests (800 and 2 000 spheres, few steps).
    #[arg(long)]
    pub quick: bool,
}

/// Peak resident memory of this process [bytes] (Linux only; None elsewhere).
fn peak_memory() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let specs = if args.quick {
        vec![BenchSpec { particles: 800, settle_steps: 500, measure_steps: 500 }, BenchSpec { particles: 2000, settle_steps: 200, measure_steps: 200 }]
    } else {
        vec![
            BenchSpec { particles: 800, settle_steps: 5000, measure_steps: 5000 },
            BenchSpec { particles: 20_000, settle_steps: 2000, measure_steps: 500 },
        ]
    };
    let mut rows = Vec::new();
    for spec in specs {
        let report: BenchReport = run_bench(spec).map_err(|e| anyhow::anyhow!("benchmark pile of {}: {e}", spec.particles))?;
        let peak = peak_memory();
        if !args.json {
            println!(
                "{:>6} spheres: {:>6.2} M particle-steps/s ({} steps in {:.2} s, settle {:.1} s), {} rebuilds, {:.1} pairs and {:.2} contacts per sphere, {:.0} B/sphere, peak RSS {}",
                report.particles,
                report.particle_steps_per_s / 1e6,
                report.steps,
                report.wall_s,
                report.settle_wall_s,
                report.neighbour_rebuilds,
                report.pairs_per_particle,
                report.contacts_per_particle,
                report.bytes_per_particle,
                peak.map_or("n/a".into(), |b| format!("{:.1} MB", b as f64 / 1e6)),
            );
            let total: f64 = report.stages.iter().map(|s| s.1).sum::<f64>().max(1e-300);
            for (name, t) in &report.stages {
                println!("         {:<10} {:>8.3} s {:>5.1} %", name, t, 100.0 * t / total);
            }
        }
        rows.push(serde_json::json!({ "report": report, "peak_rss_bytes": peak }));
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    }
    Ok(ExitCode::SUCCESS)
}
