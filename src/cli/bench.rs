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
    /// Pile sizes to run instead of the defaults (800 and 20 000), e.g. `--sizes 800,5000`.
    #[arg(long, value_delimiter = ',')]
    pub sizes: Vec<usize>,
    /// Measured steps per pile (with `--sizes`; settling takes 3000 steps first).
    #[arg(long, default_value_t = 3000)]
    pub steps: u64,
    /// Instead: settle this scene and bisect the largest stable dt of the settled pile
    /// (docs/numerics.md). Takes --set, --seed and --trial-steps.
    #[arg(long, value_name = "SCENE")]
    pub stable_dt: Option<std::path::PathBuf>,
    /// Override a scene field of --stable-dt (repeatable), e.g. --set pp.restitution=0.05.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// The placement seed of --stable-dt.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Steps of each --stable-dt trial.
    #[arg(long, default_value_t = 20_000)]
    pub trial_steps: u64,
}

/// `--stable-dt`: settle the scene, then bisect.
fn stable_dt(args: &Args, scene: &std::path::Path) -> anyhow::Result<ExitCode> {
    use crate::scene::stages::{Control, Quiet, SettleEnd, settle};
    let mut s = crate::scene::SceneConfig::from_file(scene)?;
    s.apply_assignments(args.set.iter().map(String::as_str))?;
    let t = std::time::Instant::now();
    let settled = match settle(&s, args.seed, &Control::default(), &mut Quiet)? {
        SettleEnd::Settled(st) => st,
        SettleEnd::Failed(o) => anyhow::bail!("the pile did not settle: {:?} {}", o.status, o.message),
    };
    let settle_s = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let r = crate::verify::dense::largest_stable_dt(&settled.world, args.trial_steps, 0.01);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        for (dt, ok, why) in &r.trials {
            println!("  dt = {dt:.4e} s ({:.3} x single-contact): {}", dt / r.dt_single_contact, if *ok { "stable".into() } else { format!("unstable: {why}") });
        }
        println!(
            "{} particles, {:.2} contacts each: t_c = {:.4e} s, settled at dt = {:.4e} s (t_c/{:.1}); single-contact critical {:.4e} s; \
             largest stable {:.4e} s (unstable at {:.4e}) = {:.3} x single-contact, {:.1} x the settled dt (t_c/{:.2}); settle {settle_s:.0} s, bisection {:.0} s wall",
            r.particles,
            r.contacts_per_particle,
            r.t_c,
            r.dt_default,
            r.t_c / r.dt_default,
            r.dt_single_contact,
            r.dt_stable,
            r.dt_unstable,
            r.dt_stable / r.dt_single_contact,
            r.dt_stable / r.dt_default,
            r.t_c / r.dt_stable,
            t.elapsed().as_secs_f64()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Peak resident memory of this process [bytes] (Linux only; None elsewhere).
fn peak_memory() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(scene) = &args.stable_dt {
        return stable_dt(&args, scene);
    }
    if args.sizes.contains(&0) {
        return Err(crate::error::InputError::new("--sizes", "0 is outside the allowed range [1, inf)").into());
    }
    let specs = if !args.sizes.is_empty() {
        args.sizes.iter().map(|&n| BenchSpec { particles: n, settle_steps: 3000, measure_steps: args.steps }).collect()
    } else if args.quick {
        vec![BenchSpec { particles: 800, settle_steps: 500, measure_steps: 500 }, BenchSpec { particles: 2000, settle_steps: 200, measure_steps: 200 }]
    } else {
        vec![
            BenchSpec { particles: 800, settle_steps: 5000, measure_steps: 5000 },
            BenchSpec { particles: 20_000, settle_steps: 2000, measure_steps: 500 },
        ]
    };
    let isa = if crate::dem::isa::uses_avx2() { "avx2" } else { "baseline" };
    if !args.json {
        println!("engine loops: {isa} (UQ_ISA=baseline forces the baseline copy; the numbers are the same)");
    }
    let mut rows = Vec::new();
    for spec in specs {
        let report: BenchReport = run_bench(spec, &crate::cpu_time::thread_s).map_err(|e| anyhow::anyhow!("benchmark pile of {}: {e}", spec.particles))?;
        let peak = peak_memory();
        if !args.json {
            println!(
                "{:>6} spheres: {:>6.2} M particle-steps per CPU s ({:.2} M/s wall; {} steps in {:.2} s wall, {:.2} s CPU; settle {:.1} s), {} rebuilds, {:.1} pairs and {:.2} contacts per sphere, {:.0} B/sphere, peak RSS {}",
                report.particles,
                report.particle_steps_per_cpu_s.unwrap_or(f64::NAN) / 1e6,
                report.particle_steps_per_s / 1e6,
                report.steps,
                report.wall_s,
                report.cpu_s.unwrap_or(f64::NAN),
                report.settle_wall_s,
                report.neighbour_rebuilds,
                report.pairs_per_particle,
                report.contacts_per_particle,
                report.bytes_per_particle,
                peak.map_or("n/a".into(), |b| format!("{:.1} MB", b as f64 / 1e6)),
            );
            let n = report.particles as f64;
            let m = &report.memory;
            println!(
                "         bytes per sphere: state {:.0}, neighbour list {:.0}, contact history {:.0}, walls {:.1}",
                m.state as f64 / n,
                m.neighbour_list as f64 / n,
                m.contact_history as f64 / n,
                m.walls as f64 / n
            );
            let total: f64 = report.stages.iter().map(|s| s.seconds).sum::<f64>().max(1e-300);
            for s in &report.stages {
                println!("         {:<10} {:>8.3} s {:>5.1} %", s.stage, s.seconds, 100.0 * s.seconds / total);
            }
        }
        rows.push(serde_json::json!({ "report": report, "peak_rss_bytes": peak, "isa": isa }));
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    }
    Ok(ExitCode::SUCCESS)
}
