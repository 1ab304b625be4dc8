//! The repose box's stages on the DEM engine (DESIGN.md 3):
//! 1. fill: random non-overlapping placement from the seed, zero velocity, gate closed;
//! 2. settle under gravity until the rest rule holds ([`settle`]);
//! 3. discharge: the lip appears, the gate lifts at its speed and is removed once it is above
//!    the heap, particles past the floor's edge are removed once below the floor, until the heap
//!    rests ([`discharge`]); then both angles are measured.
//!
//! Only the settled state is handed from 2 to 3, so a settled placement can be reused for every
//! discharge that shares its fill-stage inputs ([`FillKey`]).

use super::angle::{Disc, FitAngle, StudyAngle, fit_angle, study_angle};
use super::config::{Material, SceneConfig};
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

/// Exactly the inputs the fill and settle stage depends on: a settled placement is reused only
/// for a run whose key is equal. The lip, the gate's motion, the discharge's contact parameters
/// (unless `fill.use_run_materials`) and its time limit are not in it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FillKey {
    pub code_version: String,
    pub seed: u64,
    pub particles: super::config::Particles,
    pub stiffness: super::config::Stiffness,
    pub pp: KeyMaterial,
    pub pw: KeyMaterial,
    pub box_length: f64,
    pub box_width: f64,
    pub wall_height: f64,
    pub fill_top: f64,
    pub fill_time_limit: f64,
    pub rest: super::config::Rest,
    pub time: super::config::Time,
    pub max_attempts: u64,
    /// Present only when the fill sleeps, so the keys of fills that do not (all those settled
    /// before sleeping existed among them) serialise, and digest, as they always have.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleep: Option<super::config::Sleep>,
}

impl FillKey {
    pub fn new(s: &SceneConfig, seed: u64) -> FillKey {
        let s = &s.resolved();
        let (pp, pw) = fill_materials(s);
        FillKey {
            code_version: uq_base::CODE_VERSION.to_string(),
            seed,
            particles: s.particles.clone(),
            stiffness: s.stiffness.clone(),
            pp: KeyMaterial::new(&pp),
            pw: KeyMaterial::new(&pw),
            box_length: s.box_.length,
            box_width: s.box_.width,
            wall_height: s.box_.wall_height,
            fill_top: s.fill.top,
            fill_time_limit: s.fill.time_limit,
            rest: s.rest.clone(),
            time: s.time.clone(),
            max_attempts: s.placement.max_attempts,
            sleep: s.sleep.settings().map(|_| s.sleep),
        }
    }

    /// A hex digest of the key (sha256 of its JSON), for file names.
    pub fn digest(&self) -> String {
        use sha2::{Digest, Sha256};
        let json = serde_json::to_vec(self).expect("a key serialises");
        Sha256::digest(&json).iter().take(16).map(|b| format!("{b:02x}")).collect()
    }
}

/// A fill-stage material in a [`FillKey`]. Without rolling resistance it serialises exactly as
/// the three table-1 fields did before rolling resistance existed, so the digests (cache file
/// names) and the stored keys of placements settled by earlier versions still match.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeyMaterial {
    pub restitution: f64,
    pub static_friction_deg: f64,
    pub dynamic_friction_deg: f64,
    /// `(rolling_friction, rolling_damping)`, present only when the stage resists rolling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling: Option<(f64, f64)>,
}

impl KeyMaterial {
    fn new(m: &Material) -> KeyMaterial {
        let rolling = (m.rolling_friction > 0.0).then_some((m.rolling_friction, m.rolling_damping));
        KeyMaterial {
            restitution: m.restitution,
            static_friction_deg: m.static_friction_deg,
            dynamic_friction_deg: m.dynamic_friction_deg,
            rolling,
        }
    }
}

/// The materials of the fill and settle stage.
fn fill_materials(s: &SceneConfig) -> (Material, Material) {
    if s.fill.use_run_materials { (s.pp, s.pw) } else { (s.fill.pp, s.fill.pw) }
}

/// A settled fill: the world ready for the gate to open, and what it cost.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Settled {
    pub key: FillKey,
    pub world: World,
    /// The closed gate, which the discharge lifts.
    pub gate: WallId,
    pub placement_wall_s: f64,
    pub settle_wall_s: f64,
    pub settle_sim_s: f64,
}

/// The end of a run, with everything a result row reports.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub status: Status,
    pub message: String,
    pub study: Option<StudyAngle>,
    pub fit: Option<FitAngle>,
    pub n_in_box: usize,
    pub n_removed: usize,
    pub settle_sim_s: f64,
    pub discharge_sim_s: f64,
    /// Steps and particle-steps of the whole run (settle and discharge), and of the settle.
    pub steps: u64,
    pub particle_steps: u64,
    pub settle_particle_steps: u64,
    pub dt_s: f64,
    pub dt_critical_s: f64,
    /// The largest step stable in any packing (the automatic step's cap) [s].
    pub dt_stable_s: f64,
    pub placement_wall_s: f64,
    pub settle_wall_s: f64,
    pub discharge_wall_s: f64,
    /// True when the settled placement came from a cache (its wall times are then the
    /// original's, and not spent by this run).
    pub settle_reused: bool,
    pub max_overlap_ratio: f64,
    /// Height of the settled fill (top of its highest particle) [m]: the slope of a heap whose
    /// crest stays below it is at most atan(height / box length).
    pub settled_height_m: f64,
    /// Translational kinetic energy of the particles in the box at the end [J].
    pub final_ke_j: f64,
    /// The run's energy balance at its end (`None` if no world was built).
    pub energy: Option<EnergyBalance>,
    /// The particles in the box at the end, side-on, and the walls then.
    pub heap: Vec<Disc>,
    pub walls: Vec<WallShape>,
    pub counters: Counters,
}

impl Outcome {
    /// Wall seconds this run spent (a reused settle costs nothing).
    pub fn wall_s(&self) -> f64 {
        self.discharge_wall_s + if self.settle_reused { 0.0 } else { self.placement_wall_s + self.settle_wall_s }
    }

    /// Particle-steps this run computed per wall second of stepping.
    pub fn particle_steps_per_s(&self) -> f64 {
        let (wall, work) = if self.settle_reused {
            (self.discharge_wall_s, self.particle_steps - self.settle_particle_steps)
        } else {
            (self.settle_wall_s + self.discharge_wall_s, self.particle_steps)
        };
        work as f64 / wall.max(1e-12)
    }

    /// The named outputs of a result row, in [`Outcome::output_names`] order.
    pub fn outputs(&self) -> Vec<(String, f64)> {
        let angle = |a: Option<f64>| a.unwrap_or(f64::NAN);
        let mut v = vec![
            ("angle_deg", angle(self.study.map(|s| s.angle_deg))),
            ("angle_fit_deg", angle(self.fit.as_ref().map(|f| f.angle_deg))),
            ("n_in_box", self.n_in_box as f64),
            ("n_removed", self.n_removed as f64),
            ("sim_time_s", self.settle_sim_s + self.discharge_sim_s),
            ("sim_settle_s", self.settle_sim_s),
            ("sim_discharge_s", self.discharge_sim_s),
            ("steps", self.steps as f64),
            ("dt_s", self.dt_s),
            ("dt_critical_s", self.dt_critical_s),
            ("wall_s", self.wall_s()),
            ("wall_placement_s", self.placement_wall_s),
            ("wall_settle_s", self.settle_wall_s),
            ("wall_discharge_s", self.discharge_wall_s),
            ("settle_reused", if self.settle_reused { 1.0 } else { 0.0 }),
            ("particle_steps", self.particle_steps as f64),
            ("particle_steps_per_s", self.particle_steps_per_s()),
            ("max_overlap_ratio", self.max_overlap_ratio),
            ("settled_height_m", self.settled_height_m),
            ("final_ke_j", self.final_ke_j),
            ("top_x_m", angle(self.study.map(|s| s.top[0]))),
            ("top_z_m", angle(self.study.map(|s| s.top[1]))),
            ("toe_x_m", angle(self.study.map(|s| s.toe[0]))),
        ]
        .into_iter()
        .map(|(n, x)| (n.to_string(), x))
        .collect::<Vec<_>>();
        for (stage, secs) in self.counters.stages() {
            v.push((format!("wall_engine_{stage}_s"), secs));
        }
        // Last, so the columns of earlier versions stay a prefix of the row.
        v.extend(EnergyBalance::outputs(self.energy.as_ref()).into_iter().map(|(n, x)| (n.to_string(), x)));
        // Of `particle_steps`, those of sleeping particles (0 without sleeping).
        v.push(("asleep_particle_steps".to_string(), self.counters.asleep_particle_steps as f64));
        v.push(("dt_stable_s".to_string(), self.dt_stable_s));
        v
    }

    pub fn output_names() -> Vec<String> {
        Outcome::failed().outputs().into_iter().map(|(n, _)| n).collect()
    }

    /// A run that ended before it measured anything (status `failed`, values NaN).
    pub fn failed() -> Outcome {
        Outcome {
            status: Status::Failed,
            message: String::new(),
            study: None,
            fit: None,
            n_in_box: 0,
            n_removed: 0,
            settle_sim_s: 0.0,
            discharge_sim_s: 0.0,
            steps: 0,
            particle_steps: 0,
            settle_particle_steps: 0,
            dt_s: f64::NAN,
            dt_critical_s: f64::NAN,
            dt_stable_s: f64::NAN,
            placement_wall_s: 0.0,
            settle_wall_s: 0.0,
            discharge_wall_s: 0.0,
            settle_reused: false,
            max_overlap_ratio: f64::NAN,
            settled_height_m: f64::NAN,
            final_ke_j: f64::NAN,
            energy: None,
            heap: Vec::new(),
            walls: Vec::new(),
            counters: Counters::default(),
        }
    }
}

/// How a settle ended.
pub enum SettleEnd {
    Settled(Box<Settled>),
    /// Not settled in time, unstable, or stopped: the run's outcome.
    Failed(Box<Outcome>),
}

fn contact_params(s: &SceneConfig, m: &Material, kn: f64) -> ContactParams {
    let stiffness = if kn > 0.0 { Stiffness::Direct(kn) } else { Stiffness::YoungsModulus(s.stiffness.youngs_modulus) };
    let mut p = ContactParams::new(m.restitution, m.static_friction_deg, m.dynamic_friction_deg, stiffness)
        .with_rolling(m.rolling_friction, m.rolling_damping);
    p.stiffness_ratio = s.stiffness.tangential_ratio;
    p
}

fn time_step(s: &SceneConfig) -> TimeStep {
    if s.time.dt > 0.0 { TimeStep::Fixed(s.time.dt) } else { TimeStep::CollisionFraction(s.time.steps_per_collision as f64) }
}

/// The engine names a few fields by its own names; the scene's are the user's.
fn scene_field(e: InputError) -> InputError {
    let field = match e.field.as_str() {
        "dt" => "time.dt".to_string(),
        "dt_fraction" => "time.steps_per_collision".to_string(),
        f => f.to_string(),
    };
    InputError { field, ..e }
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn add_wall(world: &mut World, w: &WallShape) -> Result<WallId, InputError> {
    let [e0, e1, e2] = w.edges;
    let wall = if w.is_rectangle() {
        Wall::rectangle(v3(w.corner), v3(e0), v3(e1))
    } else {
        Wall::cuboid(v3(w.corner), v3(e0), v3(e1), v3(e2))
    }
    .map_err(|e| InputError::new(format!("wall {}", w.name), e.message))?;
    Ok(world.add_wall(wall.with_velocity(v3(w.velocity))))
}

/// The engine's walls as shapes (for pictures and snapshots).
pub fn wall_shapes(world: &World) -> Vec<WallShape> {
    world
        .walls()
        .map(|(_, w)| {
            let (c, axes, half) = (w.centre(), w.axes(), w.half_extents());
            let edge = |k: usize| [0, 1, 2].map(|i| 2.0 * half[k] * axes[k].get(i));
            let corner = [0, 1, 2].map(|i| c.get(i) - (0..3).map(|k| half[k] * axes[k].get(i)).sum::<f64>());
            let v = w.velocity();
            WallShape { name: "wall", corner, edges: [edge(0), edge(1), edge(2)], velocity: [v.x, v.y, v.z] }
        })
        .collect()
}

/// The particles of a world, for snapshots.
pub fn particle_frame(world: &World) -> ParticleFrame {
    let a = |v: &Vec3| [v.x, v.y, v.z];
    ParticleFrame {
        id: world.ids().to_vec(),
        position: world.positions().iter().map(a).collect(),
        velocity: world.velocities().iter().map(a).collect(),
        radius: world.radii().to_vec(),
    }
}

/// Particles whose centre is over the floor (or the lip): the heap, and what still flows on it.
fn in_box(world: &World, floor_end: f64) -> impl Iterator<Item = usize> + '_ {
    world.positions().iter().enumerate().filter(move |(_, p)| p.x < floor_end).map(|(i, _)| i)
}

/// `(count, translational kinetic energy)` of the particles in the box.
fn box_energy(world: &World, floor_end: f64) -> (usize, f64) {
    let p = world.particles();
    in_box(world, floor_end).fold((0, 0.0), |(n, e), i| (n + 1, e + 0.5 * p.mass[i] * p.velocity[i].norm2()))
}

/// The rest rule: energy below the threshold and the count unchanged, both held for `hold`.
struct RestRule {
    threshold: f64,
    hold: f64,
    since: Option<f64>,
    last_n: usize,
}

impl RestRule {
    fn new(s: &SceneConfig) -> Self {
        RestRule { threshold: s.rest.ke_per_particle, hold: s.rest.hold, since: None, last_n: usize::MAX }
    }

    fn at_rest(&mut self, t: f64, ke_per_particle: f64, n: usize) -> bool {
        if ke_per_particle <= self.threshold && n == self.last_n {
            let since = *self.since.get_or_insert(t);
            t - since >= self.hold - 1e-12
        } else {
            // The hold starts at this check: the state now is the first that satisfies the rule.
            self.since = (ke_per_particle <= self.threshold).then_some(t);
            self.last_n = n;
            false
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

fn top_of(world: &World) -> f64 {
    world.positions().iter().zip(world.radii()).map(|(p, r)| p.z + r).fold(0.0, f64::max)
}

/// The heap's measurements and the run's counters. Unstable runs report no angle: their state
/// is not a result.
fn measure(world: &World, s: &SceneConfig, status: Status, message: String, n_removed: usize, removed_energy: f64) -> Outcome {
    let floor_end = s.floor_end();
    let heap: Vec<Disc> = in_box(world, floor_end)
        .map(|i| Disc { x: world.positions()[i].x, z: world.positions()[i].z, r: world.radii()[i] })
        .collect();
    let (_, ke) = box_energy(world, floor_end);
    let trusted = status != Status::Unstable;
    Outcome {
        status,
        message,
        study: if trusted { study_angle(&heap) } else { None },
        fit: if trusted { fit_angle(&heap) } else { None },
        n_in_box: heap.len(),
        n_removed,
        steps: world.steps(),
        particle_steps: world.particle_steps(),
        dt_s: world.dt(),
        dt_critical_s: world.dt_critical(),
        dt_stable_s: world.dt_stable(),
        max_overlap_ratio: world.peak_overlap_ratio(),
        final_ke_j: if trusted { ke } else { f64::NAN },
        // Reported for unstable runs too: there the residual shows what went wrong.
        energy: Some(EnergyBalance::of(world, removed_energy)),
        heap,
        walls: wall_shapes(world),
        counters: *world.counters(),
        ..Outcome::failed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_needs_low_energy_and_a_steady_count_for_the_whole_hold() {
        let mut r = RestRule { threshold: 1.0, hold: 0.5, since: None, last_n: usize::MAX };
        // Quiet from t = 0.1 with 10 particles: at rest at 0.6, not before.
        assert!(!r.at_rest(0.1, 0.5, 10));
        assert!(!r.at_rest(0.4, 0.5, 10));
        assert!(r.at_rest(0.6, 0.5, 10));
        // A particle leaving restarts the hold, energy or not; so does a burst of energy.
        let mut r = RestRule { threshold: 1.0, hold: 0.5, since: None, last_n: usize::MAX };
        assert!(!r.at_rest(0.1, 0.5, 10));
        assert!(!r.at_rest(0.3, 0.5, 9));
        assert!(!r.at_rest(0.7, 0.5, 9));
        assert!(r.at_rest(0.8, 0.5, 9));
        assert!(!r.at_rest(0.9, 2.0, 9));
        assert!(!r.at_rest(1.0, 0.5, 9));
        assert!(!r.at_rest(1.4, 0.5, 9));
        assert!(r.at_rest(1.5, 0.5, 9));
    }
}
