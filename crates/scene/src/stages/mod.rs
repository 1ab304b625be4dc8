//! The repose box's stages on the DEM engine (docs/physics.md, The repose box):
//! 1. fill: random non-overlapping placement from the seed, zero velocity, gate closed;
//! 2. settle under gravity until the rest rule holds ([`settle`]);
//! 3. discharge: the lip appears, the gate lifts at its speed and is removed once it is above
//!    the heap, particles past the floor's edge are removed once below the floor, until the heap
//!    rests ([`discharge`]); then both angles are measured.
//!
//! Only the settled state is handed from 2 to 3, so a settled placement can be reused for every
//! discharge that shares its fill-stage inputs ([`FillKey`]).

mod fill_key;
mod outcome;
mod rest_rule;
mod world_setup;

pub use fill_key::{FillKey, KeyMaterial};
use fill_key::fill_materials;
pub use outcome::{Outcome, SettleEnd, Settled};
use outcome::measure;
use rest_rule::RestRule;
pub use world_setup::{particle_frame, wall_shapes};
use world_setup::*;

use super::angle::{Disc, FitAngle, StudyAngle, fit_angle, study_angle};
use crate::config::{Material, SceneConfig};
use super::energy::{self, EnergyBalance};
use super::geometry::{self, WallShape};
use super::placement;
use super::frame::ParticleFrame;
use uq_dem::{ContactParams, Counters, ParticleSpec, Stiffness, TimeStep, Vec3, Wall, WallId, World, WorldConfig};
use uq_base::InputError;
use uq_base::Status;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// The stage a run is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Settle,
    Discharge,
}

impl Stage {
    pub fn as_str(self) -> &'static str {
        match self {
            Stage::Settle => "settle",
            Stage::Discharge => "discharge",
        }
    }
}

/// What an observer is told at every check of the rest rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    pub stage: Stage,
    /// Simulated time since the stage began, and the stage's limit [s].
    pub stage_time: f64,
    pub stage_limit: f64,
    /// The world's simulated time [s].
    pub time: f64,
    pub n_in_box: usize,
    pub n_removed: usize,
    /// Mean translational kinetic energy per particle in the box [J].
    pub ke_per_particle: f64,
}

/// Watches a run (a progress bar, snapshot files). Called from the run's own thread.
pub trait Observer {
    fn progress(&mut self, _p: &Progress) {}
    /// Simulated seconds between snapshots; `None` for none.
    fn snapshot_interval(&self) -> Option<f64> {
        None
    }
    fn snapshot(&mut self, _p: &Progress, _world: &World) {}
}

/// An observer that watches nothing.
pub struct Quiet;
impl Observer for Quiet {}

/// When to give up early; checked at every check of the rest rule.
#[derive(Debug, Clone, Copy, Default)]
pub struct Control<'a> {
    pub deadline: Option<Instant>,
    pub cancel: Option<&'a AtomicBool>,
}

impl Control<'_> {
    fn stop_reason(&self) -> Option<&'static str> {
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            Some("cancelled")
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            Some("deadline passed")
        } else {
            None
        }
    }
}

enum Ended {
    Rest,
    TimeLimit,
    Stopped(&'static str),
    Unstable(String),
}

/// Steps `world` in blocks of one check interval, running `between` after each block, until the
/// rest rule holds, the stage's limit passes, the run is stopped or the engine finds it unstable.
fn run_stage(
    world: &mut World,
    s: &SceneConfig,
    stage: Stage,
    limit: f64,
    ctl: &Control,
    obs: &mut dyn Observer,
    mut between: impl FnMut(&mut World) -> usize,
) -> (Ended, f64) {
    let start = world.time();
    let block = (s.rest.check_interval / world.dt()).ceil().max(1.0) as u64;
    let floor_end = s.floor_end();
    let mut rule = RestRule::new(s);
    let mut removed = 0;
    let snapshot_every = obs.snapshot_interval();
    let mut next_snapshot = start;
    loop {
        let (n, ke) = box_energy(world, floor_end);
        let ke_pp = if n > 0 { ke / n as f64 } else { 0.0 };
        let stage_time = world.time() - start;
        let p = Progress {
            stage,
            stage_time,
            stage_limit: limit,
            time: world.time(),
            n_in_box: n,
            n_removed: removed,
            ke_per_particle: ke_pp,
        };
        obs.progress(&p);
        if let Some(every) = snapshot_every
            && world.time() >= next_snapshot - 1e-12
        {
            obs.snapshot(&p, world);
            next_snapshot += every;
        }
        // The stage's first state (particles at rest in the air, or the heap at the gate's
        // opening) is not a state of rest: the rule starts after the first block.
        if stage_time > 0.0 && rule.at_rest(stage_time, ke_pp, n) {
            return (Ended::Rest, stage_time);
        }
        if stage_time >= limit {
            return (Ended::TimeLimit, stage_time);
        }
        if let Some(why) = ctl.stop_reason() {
            return (Ended::Stopped(why), stage_time);
        }
        if let Err(e) = world.step_n(block) {
            // Name the limits with every guard's message: which step was in use against which bound.
            let why = format!(
                "{e}; dt = {:.3e} s = t_c/{:.3}, single-contact critical step {:.3e} s, dense-pile bound {:.3e} s (docs/physics.md)",
                world.dt(),
                world.collision_time() / world.dt(),
                world.dt_critical(),
                world.dt_stable()
            );
            return (Ended::Unstable(why), world.time() - start);
        }
        removed += between(world);
    }
}

/// Builds the fill world (placement, walls of the closed box) and lets it settle.
pub fn settle(s: &SceneConfig, seed: u64, ctl: &Control, obs: &mut dyn Observer) -> Result<SettleEnd, InputError> {
    let s = &s.resolved();
    let t0 = Instant::now();
    let r = 0.5 * s.particles.diameter;
    let hi = [s.box_.length, s.box_.width, s.fill.top];
    let n = s.particles.count as usize;
    let centres = placement::random_sequential(n, r, hi, seed, s.placement.max_attempts).map_err(|e| {
        InputError::new(
            "fill.top",
            format!(
                "only {} of {n} particles fit below fill.top = {} m after {} random trials; raise fill.top or placement.max_attempts",
                e.placed, s.fill.top, e.attempts
            ),
        )
    })?;
    let specs: Vec<ParticleSpec> = centres.iter().map(|c| ParticleSpec::new(v3(*c), r, s.particles.density)).collect();
    let (pp, pw) = fill_materials(s);
    let mut config = WorldConfig::new(contact_params(s, &pp, s.stiffness.kn_pp), contact_params(s, &pw, s.stiffness.kn_pw));
    config.gravity = Vec3::new(0.0, 0.0, -s.time.gravity);
    config.time_step = time_step(s);
    config.sleep = s.sleep.settings();
    let mut world = World::new(config, &specs).map_err(scene_field)?;
    for w in &geometry::box_walls(s) {
        add_wall(&mut world, w)?;
    }
    let gate = add_wall(&mut world, &geometry::gate(s, 0.0, 0.0))?;
    let placement_wall_s = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    let (ended, sim) = run_stage(&mut world, s, Stage::Settle, s.fill.time_limit, ctl, obs, |_| 0);
    let settle_wall_s = t1.elapsed().as_secs_f64();
    let (status, message) = match ended {
        Ended::Rest => {
            let key = FillKey::new(s, seed);
            let settled = Settled { key, world, gate, placement_wall_s, settle_wall_s, settle_sim_s: sim };
            return Ok(SettleEnd::Settled(Box::new(settled)));
        }
        Ended::TimeLimit => {
            (Status::NotSettled, format!("the fill did not come to rest within fill.time_limit = {} s", s.fill.time_limit))
        }
        Ended::Stopped(why) => (Status::Timeout, format!("settle stopped: {why}")),
        Ended::Unstable(m) => (Status::Unstable, format!("settle: {m}")),
    };
    let mut o = measure(&world, s, status, message, 0, 0.0);
    o.placement_wall_s = placement_wall_s;
    o.settle_wall_s = settle_wall_s;
    o.settle_sim_s = sim;
    o.settle_particle_steps = o.particle_steps;
    Ok(SettleEnd::Failed(Box::new(o)))
}

/// Opens the gate on a settled fill and runs until the heap rests; measures both angles.
/// `settled` must have been made for this scene's fill-stage inputs (its key is checked).
pub fn discharge(s: &SceneConfig, settled: &Settled, reused: bool, ctl: &Control, obs: &mut dyn Observer) -> Result<Outcome, InputError> {
    let s = &s.resolved();
    let seed = settled.key.seed;
    if settled.key != FillKey::new(s, seed) {
        return Err(InputError::new("", "internal: a settled placement was offered for different fill-stage inputs"));
    }
    let t0 = Instant::now();
    let mut world = settled.world.clone();
    let run_pp = contact_params(s, &s.pp, s.stiffness.kn_pp);
    let run_pw = contact_params(s, &s.pw, s.stiffness.kn_pw);
    if (run_pp, run_pw) != (world.config().pp, world.config().pw) {
        world.set_contact_params(run_pp, run_pw).map_err(scene_field)?;
    }
    if let Some(lip) = geometry::lip(s) {
        add_wall(&mut world, &lip)?;
    }
    let gate = settled.gate;
    world.set_wall_velocity(gate, Vec3::new(0.0, 0.0, s.gate.speed));
    // The discharge starts awake, whether its fill was settled just now or read back.
    world.wake_all();

    let floor_end = s.floor_end();
    let mut gate_open = Some(gate);
    let mut removed_energy = 0.0;
    let (ended, sim) = run_stage(&mut world, s, Stage::Discharge, s.discharge.time_limit, ctl, obs, |w| {
        // Particles entirely below the floor's level can never touch the heap again.
        let removed = energy::remove_booked(w, &mut removed_energy, |p| p.position.z + p.radius < 0.0);
        if let Some(id) = gate_open {
            // The gate's edges are (width along y, height along z): its second half extent is z.
            let gate_bottom = w.wall(id).map_or(f64::INFINITY, |g| g.centre().z - g.half_extents()[1]);
            let heap_top = in_box(w, floor_end).map(|i| w.positions()[i].z + w.radii()[i]).fold(0.0, f64::max);
            if gate_bottom > heap_top + s.gate.clearance {
                w.remove_wall(id);
                gate_open = None;
            }
        }
        removed
    });
    let n_removed = s.particles.count as usize - world.len();
    let (status, message) = match ended {
        Ended::Rest => (Status::Ok, String::new()),
        Ended::TimeLimit => (
            Status::NotSettled,
            format!("the heap did not come to rest within discharge.time_limit = {} s", s.discharge.time_limit),
        ),
        Ended::Stopped(why) => (Status::Timeout, format!("discharge stopped: {why}")),
        Ended::Unstable(m) => (Status::Unstable, format!("discharge: {m}")),
    };
    let mut o = measure(&world, s, status, message, n_removed, removed_energy);
    if o.status == Status::Ok && o.n_in_box == 0 {
        o.status = Status::NoHeap;
        o.message = "no particle remained in the box".into();
    }
    o.placement_wall_s = settled.placement_wall_s;
    o.settle_wall_s = settled.settle_wall_s;
    o.settle_sim_s = settled.settle_sim_s;
    o.settle_particle_steps = settled.world.particle_steps();
    o.settled_height_m = top_of(&settled.world);
    o.discharge_sim_s = sim;
    o.discharge_wall_s = t0.elapsed().as_secs_f64();
    o.settle_reused = reused;
    Ok(o)
}

/// Settle, then discharge: one run of the scene.
pub fn run(s: &SceneConfig, seed: u64, ctl: &Control, obs: &mut dyn Observer) -> Result<Outcome, InputError> {
    match settle(s, seed, ctl, obs)? {
        SettleEnd::Settled(settled) => discharge(s, &settled, false, ctl, obs),
        SettleEnd::Failed(o) => Ok(*o),
    }
}

