//! `uq sim SCENE.toml`: run one scene and measure its angle of repose.
//!
//! The scene library is pure; this file does the IO: reading the scene, the progress bar (on a
//! terminal only), snapshot and picture files (each written atomically), and the report.

use crate::dem::World;
use crate::error::InputError;
use crate::model::Status;
use crate::snapshot::picture::HeapPicture;
use crate::scene::stages::{self, Control, Observer, Outcome, Progress, Stage};
use crate::scene::SceneConfig;
use crate::snapshot::vtk;
use anyhow::Context;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scene file (the default scene is studies/scenes/repose-box.toml).
    pub scene: PathBuf,
    /// Override a scene field by its dotted name, e.g. --set pp.restitution=0.8 (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// The initial placement's seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Write ParaView snapshots (particles.pvd, walls.pvd and their .vtp files) into DIR.
    #[arg(long, value_name = "DIR")]
    pub vtk: Option<PathBuf>,
    /// Simulated seconds between snapshots.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.05)]
    pub vtk_every: f64,
    /// Draw the final heap side-on with its measured angle (.svg, or .png without text).
    #[arg(long, value_name = "FILE")]
    pub picture: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut scene = SceneConfig::from_file(&args.scene)?;
    scene.apply_assignments(args.set.iter().map(String::as_str))?;
    if let Some(p) = &args.picture {
        picture_format(p)?;
    }
    if !(args.vtk_every > 0.0 && args.vtk_every.is_finite()) {
        return Err(InputError::new("--vtk-every", format!("{} is outside the allowed range (0, inf) s", args.vtk_every)).into());
    }
    if let Some(dir) = &args.vtk {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }

    let cancel = Arc::new(AtomicBool::new(false));
    {
        let cancel = cancel.clone();
        // A second handler cannot be installed in one process; a library caller may own it.
        let _ = ctrlc::set_handler(move || cancel.store(true, std::sync::atomic::Ordering::Relaxed));
    }
    let ctl = Control { deadline: None, cancel: Some(&cancel) };
    let mut watcher = Watcher::new(&scene, args.vtk.clone(), args.vtk_every);
    let outcome = stages::run(&scene, args.seed, &ctl, &mut watcher)?;
    watcher.finish()?;

    if let Some(path) = &args.picture {
        write_picture(path, &scene, &outcome, &args)?;
    }
    if args.json {
        println!("{}", json_report(&args, &outcome));
    } else {
        print!("{}", text_report(&args, &outcome));
    }
    Ok(match outcome.status {
        Status::Ok | Status::NoHeap | Status::NotSettled => ExitCode::SUCCESS,
        _ => ExitCode::from(1),
    })
}

enum PictureFormat {
    Svg,
    Png,
}

fn picture_format(p: &Path) -> Result<PictureFormat, InputError> {
    match p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => Ok(PictureFormat::Svg),
        Some("png") => Ok(PictureFormat::Png),
        _ => Err(InputError::new("--picture", format!("{}: the file must end in .svg or .png", p.display()))),
    }
}

/// Snapshots and pictures are written whole: an interrupted run leaves readable files.
fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    crate::results::atomic::write(path, bytes, crate::results::atomic::Durability::Unsynced)
}

fn write_picture(path: &Path, scene: &SceneConfig, o: &Outcome, args: &Args) -> anyhow::Result<()> {
    let top = o.heap.iter().map(|d| d.z + d.r).fold(scene.particles.diameter, f64::max);
    let d = scene.particles.diameter;
    let caption = format!(
        "{} seed {}: {} — study {} / fit {}, {} in box",
        args.scene.display(),
        args.seed,
        o.status.as_str(),
        deg(o.study.map(|s| s.angle_deg)),
        deg(o.fit.as_ref().map(|f| f.angle_deg)),
        o.n_in_box
    );
    let pic = HeapPicture {
        heap: &o.heap,
        walls: &o.walls,
        study: o.study,
        fit: o.fit.as_ref(),
        caption,
        view: [-d, scene.floor_end() + 2.0 * d, -d, top + 3.0 * d],
    };
    let bytes = match picture_format(path)? {
        PictureFormat::Svg => pic.svg(900.0).into_bytes(),
        PictureFormat::Png => pic.png(900.0),
    };
    write_atomic(path, &bytes)
}

fn deg(a: Option<f64>) -> String {
    a.map_or("-".to_string(), |a| format!("{a:.2} deg"))
}

fn text_report(args: &Args, o: &Outcome) -> String {
    let mut s = format!("scene      {} (placement seed {})\n", args.scene.display(), args.seed);
    s += &format!("status     {}{}\n", o.status.as_str(), if o.message.is_empty() { String::new() } else { format!(": {}", o.message) });
    s += &format!("angle      {} (study's method: highest centre to toe)\n", deg(o.study.map(|a| a.angle_deg)));
    s += &format!("angle fit  {} (line fitted to the free surface)\n", deg(o.fit.as_ref().map(|f| f.angle_deg)));
    s += &format!("particles  {} in the box, {} removed (settled fill {:.4} m high)\n", o.n_in_box, o.n_removed, o.settled_height_m);
    s += &format!(
        "simulated  {:.3} s settle{} + {:.3} s discharge, {} steps, dt {:.4e} s (one contact's critical step {:.4e} s, dense-pile bound {:.4e} s)\n",
        o.settle_sim_s,
        if o.settle_reused { " (reused)" } else { "" },
        o.discharge_sim_s,
        o.steps,
        o.dt_s,
        o.dt_critical_s,
        o.dt_stable_s
    );
    s += &format!(
        "wall       {:.2} s (placement {:.2} s, settle {:.2} s, discharge {:.2} s), {:.3e} particle-steps/s\n",
        o.wall_s(),
        o.placement_wall_s,
        o.settle_wall_s,
        o.discharge_wall_s,
        o.particle_steps_per_s()
    );
    s += &format!("max overlap/radius {:.4}, final kinetic energy {:.3e} J\n", o.max_overlap_ratio, o.final_ke_j);
    if let Some(e) = &o.energy {
        let l = &e.ledger;
        s += &format!(
            "energy     gravity work {:.4e} J, walls {:.3e} J, dissipated {:.4e} J (normal {:.3e}, friction {:.3e}, rolling {:.3e}), removed {:.3e} J; residual {:.3e} J = {:.2e} of the gravity work (docs/numerics.md)\n",
            l.gravity_work,
            l.wall_work,
            l.total_dissipation(),
            l.normal_dissipation,
            l.friction_dissipation,
            l.rolling_dissipation,
            e.removed,
            e.residual(),
            e.residual_ratio()
        );
    }
    s += "engine stages:\n";
    s += &o.counters.breakdown();
    s
}

fn json_report(args: &Args, o: &Outcome) -> String {
    let mut m = serde_json::Map::new();
    m.insert("scene".into(), args.scene.display().to_string().into());
    m.insert("seed".into(), args.seed.into());
    m.insert("status".into(), o.status.as_str().into());
    m.insert("message".into(), o.message.clone().into());
    for (name, v) in o.outputs() {
        // NaN (a value that does not exist for this run) becomes null.
        m.insert(name, serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, Into::into));
    }
    serde_json::Value::Object(m).to_string()
}

/// The CLI's observer: a progress bar on a terminal, and VTK snapshots when asked.
struct Watcher {
    bar: Option<indicatif::ProgressBar>,
    settle_limit: f64,
    vtk: Option<PathBuf>,
    every: f64,
    frames: Vec<(f64, String)>,
    wall_frames: Vec<(f64, String)>,
    error: Option<anyhow::Error>,
}

impl Watcher {
    fn new(scene: &SceneConfig, vtk: Option<PathBuf>, every: f64) -> Watcher {
        let bar = std::io::stderr().is_terminal().then(|| {
            // Progress in simulated milliseconds against both stages' limits (an upper bound:
            // a stage that comes to rest early jumps ahead).
            let len = 1000.0 * (scene.fill.time_limit + scene.discharge.time_limit);
            let bar = indicatif::ProgressBar::new(len as u64);
            let style = indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {msg} (ETA {eta})")
                .expect("a valid template")
                .progress_chars("=> ");
            bar.set_style(style);
            bar
        });
        Watcher { bar, settle_limit: scene.fill.time_limit, vtk, every, frames: Vec::new(), wall_frames: Vec::new(), error: None }
    }

    fn write_snapshot(&mut self, p: &Progress, world: &World) -> anyhow::Result<()> {
        let Some(dir) = &self.vtk else { return Ok(()) };
        let k = self.frames.len();
        let (pf, wf) = (format!("particles_{k:05}.vtp"), format!("walls_{k:05}.vtp"));
        write_atomic(&dir.join(&pf), vtk::particles_vtp(&stages::particle_frame(world)).as_bytes())?;
        write_atomic(&dir.join(&wf), vtk::walls_vtp(&stages::wall_shapes(world)).as_bytes())?;
        self.frames.push((p.time, pf));
        self.wall_frames.push((p.time, wf));
        // The collections are rewritten each time, so an interrupted run still opens.
        write_atomic(&dir.join("particles.pvd"), vtk::collection(&self.frames).as_bytes())?;
        write_atomic(&dir.join("walls.pvd"), vtk::collection(&self.wall_frames).as_bytes())?;
        Ok(())
    }

    fn finish(self) -> anyhow::Result<()> {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
        self.error.map_or(Ok(()), Err)
    }
}

impl Observer for Watcher {
    fn progress(&mut self, p: &Progress) {
        if let Some(bar) = &self.bar {
            let offset = if p.stage == Stage::Discharge { self.settle_limit } else { 0.0 };
            bar.set_position((1000.0 * (offset + p.stage_time)) as u64);
            bar.set_message(format!(
                "{} {:.2}/{:.1} s, {} in box, {} removed",
                p.stage.as_str(),
                p.stage_time,
                p.stage_limit,
                p.n_in_box,
                p.n_removed
            ));
        }
    }

    fn snapshot_interval(&self) -> Option<f64> {
        self.vtk.as_ref().map(|_| self.every)
    }

    fn snapshot(&mut self, p: &Progress, world: &World) {
        if self.error.is_none()
            && let Err(e) = self.write_snapshot(p, world)
        {
            self.error = Some(e);
        }
    }
}
