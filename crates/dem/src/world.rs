//! A DEM world and the ordered stages of one time step:
//! 1. half kick (forces of the last evaluation + gravity), drift; the work of gravity is booked;
//! 2. walls advance by `v dt`;
//! 3. the neighbour list is rebuilt if a particle or wall moved more than half the skin; if
//!    sleeping is on, every so often particles fall asleep or wake ([`super::sleep`]);
//! 4. particle-particle forces, then particle-wall forces (one contact law);
//! 5. half kick with the new forces (kinetic energy comes out of it for free), in one pass with
//!    the next step's 1. when [`World::step_n`] goes on;
//! 6. guards: non-finite state, overlap ratio, and every so often the energy balance.
//!
//! The world is a pure value: `Clone`, and `Serialize`/`Deserialize` with its contact history,
//! so a settled state can be stored and restored bit for bit.

use super::counters::Counters;
use super::guards::{EnergyBaseline, EnergyLedger, GuardSettings, Unstable, check_energy};
use super::integrator;
use super::interactions::{self, ForceTally};
use super::material::{ContactParams, MaterialTable};
use super::neighbour::NeighbourList;
use super::particles::{ParticleSpec, Particles};
use super::sleep::{self, SleepSettings};
use super::timestep::{self, TimeStep, Timing};
use super::vec3::Vec3;
use super::walls::{Wall, WallId};
use uq_base::InputError;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Adds the time since `*t` to `stage` and moves `*t` to now (one clock read per stage).
fn lap(t: &mut Instant, stage: &mut std::time::Duration) {
    let now = Instant::now();
    *stage += now - *t;
    *t = now;
}

/// Everything a world is built from besides its particles and walls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldConfig {
    /// [m/s^2]
    pub gravity: Vec3,
    /// Particle-particle contact parameters.
    pub pp: ContactParams,
    /// Particle-wall contact parameters.
    pub pw: ContactParams,
    pub time_step: TimeStep,
    /// Verlet skin as a fraction of the largest particle radius, in `(0, inf)`.
    pub skin_ratio: f64,
    pub guards: GuardSettings,
    /// Accept a fixed `dt` above the critical step (only to show the run-time guards at work).
    pub allow_unstable_dt: bool,
    /// Freeze particles that stay still ([`super::sleep`]); `None` (the default) never does.
    #[serde(default)]
    pub sleep: Option<SleepSettings>,
}

impl WorldConfig {
    /// Gravity `-9.81 z`, `dt = t_c/20`, skin 0.2 radius, default guards.
    pub fn new(pp: ContactParams, pw: ContactParams) -> WorldConfig {
        WorldConfig {
            gravity: Vec3::new(0.0, 0.0, -9.81),
            pp,
            pw,
            time_step: TimeStep::default(),
            skin_ratio: 0.2,
            guards: GuardSettings::default(),
            allow_unstable_dt: false,
            sleep: None,
        }
    }

    fn validate(&self) -> Result<(), InputError> {
        if !self.gravity.is_finite() {
            return Err(InputError::new("gravity", format!("{:?} must be finite", self.gravity)));
        }
        if !(self.skin_ratio > 0.0 && self.skin_ratio.is_finite()) {
            return Err(InputError::new("skin_ratio", format!("{} is outside the allowed range (0, inf)", self.skin_ratio)));
        }
        let g = &self.guards;
        if !(g.max_overlap_ratio > 0.0) {
            return Err(InputError::new("guards.max_overlap_ratio", format!("{} is outside the allowed range (0, inf)", g.max_overlap_ratio)));
        }
        if g.energy_check_interval == 0 {
            return Err(InputError::new("guards.energy_check_interval", "0 is outside the allowed range [1, inf)"));
        }
        if !(g.energy_tolerance > 0.0) {
            return Err(InputError::new("guards.energy_tolerance", format!("{} is outside the allowed range (0, inf)", g.energy_tolerance)));
        }
        if let Some(s) = &self.sleep {
            s.validate()?;
        }
        Ok(())
    }
}

/// Heap bytes a world holds, by part.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct MemoryUse {
    /// The particle arrays.
    pub state: usize,
    /// Pair and wall lists: rows, indices, per-pair physics, reference positions.
    pub neighbour_list: usize,
    /// The tangential state beside every listed pair.
    pub contact_history: usize,
    pub walls: usize,
}

impl MemoryUse {
    pub fn total(&self) -> usize {
        self.state + self.neighbour_list + self.contact_history + self.walls
    }
}

/// A read-only view of one particle, handed to removal predicates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleView {
    pub index: usize,
    pub id: u64,
    pub position: Vec3,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    pub radius: f64,
    pub mass: f64,
}

/// A DEM world of spheres and walls.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct World {
    config: WorldConfig,
    materials: MaterialTable,
    timing: Timing,
    particles: Particles,
    walls: Vec<Option<Wall>>,
    nl: NeighbourList,
    needs_rebuild: bool,
    time: f64,
    next_id: u64,
    ledger: EnergyLedger,
    baseline: EnergyBaseline,
    kinetic: (f64, f64),
    overlap_ratio: f64,
    peak_overlap_ratio: f64,
    counters: Counters,
    /// Particles asleep after the last sleep check (0 without sleeping).
    #[serde(default)]
    asleep: usize,
    /// Scratch of the force stage (kept to avoid an allocation per step).
    #[serde(skip)]
    tally: ForceTally,
    /// Scratch of the sleep check.
    #[serde(skip)]
    moving: Vec<bool>,
}

impl World {
    /// Validates the configuration and the particles (a clear [`InputError`] naming the field
    /// and its allowed range), fixes the time step, and builds the neighbour lists.
    pub fn new(config: WorldConfig, particles: &[ParticleSpec]) -> Result<World, InputError> {
        config.validate()?;
        let materials = MaterialTable::new(&config.pp, &config.pw)?;
        let mut p = Particles::default();
        for (k, s) in particles.iter().enumerate() {
            s.validate(k)?;
            p.push(s, k as u64);
        }
        let timing = timestep::timing(config.time_step, &materials, &p, config.allow_unstable_dt)?;
        let mut world = World {
            config,
            materials,
            timing,
            particles: p,
            walls: Vec::new(),
            nl: NeighbourList::new(0.0),
            needs_rebuild: false,
            time: 0.0,
            next_id: particles.len() as u64,
            ledger: EnergyLedger::default(),
            baseline: EnergyBaseline::default(),
            kinetic: (0.0, 0.0),
            overlap_ratio: 0.0,
            peak_overlap_ratio: 0.0,
            counters: Counters::default(),
            asleep: 0,
            tally: ForceTally::default(),
            moving: Vec::new(),
        };
        world.refresh(None);
        Ok(world)
    }

    /// Adds particles (validated first: on error nothing is added). Returns their ids.
    /// Refused if a new particle would make the time step unstable.
    pub fn add_particles(&mut self, specs: &[ParticleSpec]) -> Result<Vec<u64>, InputError> {
        let mut extra = Particles::default();
        for (k, s) in specs.iter().enumerate() {
            s.validate(k)?;
            extra.push(s, 0);
        }
        let (_, dt_crit, dt_stable) = timestep::scales(&self.materials, &extra);
        if self.timing.dt > dt_stable && !self.config.allow_unstable_dt {
            return Err(InputError::new(
                "particles",
                format!("the new particles lower the largest stable time step to {dt_stable:.6e} s, below dt = {:.6e} s", self.timing.dt),
            ));
        }
        self.timing.dt_critical = self.timing.dt_critical.min(dt_crit);
        self.timing.dt_stable = self.timing.dt_stable.min(dt_stable);
        let ids: Vec<u64> = (self.next_id..self.next_id + specs.len() as u64).collect();
        for (s, &id) in specs.iter().zip(&ids) {
            self.particles.push(s, id);
        }
        self.next_id += specs.len() as u64;
        self.wake_all();
        self.refresh(None);
        Ok(ids)
    }

    /// Removes the particles for which `remove` is true; contact history of the others is kept.
    /// Returns how many were removed.
    pub fn remove_particles_where(&mut self, mut remove: impl FnMut(ParticleView) -> bool) -> usize {
        let keep: Vec<bool> = (0..self.particles.len()).map(|i| !remove(self.view(i))).collect();
        let removed = keep.iter().filter(|k| !**k).count();
        if removed > 0 {
            self.refresh(Some(&keep));
        }
        removed
    }

    /// Removes the particles at the given slots (out-of-range slots are ignored).
    pub fn remove_particles(&mut self, indices: &[usize]) -> usize {
        let mut keep = vec![true; self.particles.len()];
        for &i in indices {
            if let Some(k) = keep.get_mut(i) {
                *k = false;
            }
        }
        let removed = keep.iter().filter(|k| !**k).count();
        if removed > 0 {
            self.refresh(Some(&keep));
        }
        removed
    }

    /// Adds a wall (validated by its constructor) and returns its handle.
    pub fn add_wall(&mut self, wall: Wall) -> WallId {
        self.walls.push(Some(wall));
        self.wake_all();
        self.refresh(None);
        WallId(self.walls.len() as u32 - 1)
    }

    /// Removes a wall; its handle becomes invalid. Returns the wall if it existed.
    pub fn remove_wall(&mut self, id: WallId) -> Option<Wall> {
        let w = self.walls.get_mut(id.0 as usize)?.take();
        if w.is_some() {
            self.wake_all();
            self.refresh(None);
        }
        w
    }

    pub fn wall(&self, id: WallId) -> Option<&Wall> {
        self.walls.get(id.0 as usize)?.as_ref()
    }

    /// Sets a wall's velocity; from the next step its position advances by `v dt` per step.
    /// Returns false for an unknown handle.
    pub fn set_wall_velocity(&mut self, id: WallId, velocity: Vec3) -> bool {
        match self.walls.get_mut(id.0 as usize) {
            Some(Some(w)) => {
                w.velocity = velocity;
                true
            }
            _ => false,
        }
    }

    /// The live walls with their handles.
    pub fn walls(&self) -> impl Iterator<Item = (WallId, &Wall)> {
        self.walls.iter().enumerate().filter_map(|(k, w)| w.as_ref().map(|w| (WallId(k as u32), w)))
    }

    /// Gives the world new contact parameters (e.g. a parameter study's sample on a settled
    /// placement), keeping particles, walls and contact history. The material table and every
    /// pair's stiffness and damping are derived anew, and the time step too (`t_c / n_c` follows
    /// the new collision time; a fixed `dt` is checked against the new critical step). On error
    /// nothing changes.
    pub fn set_contact_params(&mut self, pp: ContactParams, pw: ContactParams) -> Result<(), InputError> {
        let materials = MaterialTable::new(&pp, &pw)?;
        let timing = timestep::timing(self.config.time_step, &materials, &self.particles, self.config.allow_unstable_dt)?;
        self.config.pp = pp;
        self.config.pw = pw;
        self.materials = materials;
        self.timing = timing;
        self.wake_all();
        self.refresh(None);
        Ok(())
    }

    pub fn set_gravity(&mut self, g: Vec3) {
        self.config.gravity = g;
        self.wake_all();
        self.rebaseline();
    }

    pub fn gravity(&self) -> Vec3 {
        self.config.gravity
    }

    /// Sets the velocity of the particle in `slot`.
    pub fn set_velocity(&mut self, slot: usize, v: Vec3) {
        self.wake_all();
        self.particles.velocity[slot] = v;
        self.particles.velocity_predicted[slot] = v;
        self.kinetic = self.measure_kinetic();
        self.rebaseline();
    }

    /// Sets the angular velocity of the particle in `slot`.
    pub fn set_angular_velocity(&mut self, slot: usize, w: Vec3) {
        self.wake_all();
        self.particles.angular_velocity[slot] = w;
        self.kinetic = self.measure_kinetic();
        self.rebaseline();
    }

    /// Wakes every sleeping particle (done by every change of particles, walls, gravity or
    /// parameters except removals: a particle that was removed was moving, or asleep untouched).
    pub fn wake_all(&mut self) {
        self.particles.sleep.wake_all();
        self.asleep = 0;
    }

    /// Particles asleep now (always 0 without sleeping).
    pub fn asleep_count(&self) -> usize {
        self.asleep
    }

    /// Advances one time step. On `Err` the run is over: its state is not a result.
    pub fn step(&mut self) -> Result<(), Unstable> {
        self.step_n(1)
    }

    /// Advances `n` steps, stopping at the first failure.
    /// Inside the call the closing kick of a step and the opening half of the next are one pass
    /// ([`integrator::close_and_open`]; the same numbers as stepping one at a time), except before
    /// the guards check the energy balance, which needs the positions at the end of the step.
    /// So on `Err` the state may already hold the next step's opening half: it is not a result
    /// (the error's step and time are those of the step that failed).
    pub fn step_n(&mut self, n: u64) -> Result<(), Unstable> {
        let (dt, g) = (self.timing.dt, self.config.gravity);
        let mut t = Instant::now();
        // The largest squared displacement since the last rebuild, if this step's opening half
        // was done by the last step's closing pass.
        let mut opened = None;
        for k in 0..n {
            let max_d2 = match opened.take() {
                Some(max_d2) => max_d2,
                None => {
                    let (max_d2, momentum) = integrator::kick_drift(&mut self.particles, g, dt, &self.nl.reference, self.asleep > 0);
                    lap(&mut t, &mut self.counters.integrate);
                    self.opened(momentum)?;
                    max_d2
                }
            };

            for w in self.walls.iter_mut().flatten() {
                if w.velocity != Vec3::ZERO {
                    w.centre += w.velocity * dt;
                }
            }
            lap(&mut t, &mut self.counters.walls);

            let half_skin = 0.5 * self.nl.skin();
            if self.needs_rebuild || max_d2 > half_skin * half_skin || self.nl.walls_moved(&self.walls) {
                self.rebuild(None);
            }
            if let Some(s) = self.config.sleep
                && self.counters.steps.is_multiple_of(s.check_steps)
            {
                let c = sleep::check(&mut self.particles, &self.nl, &self.walls, &s, dt, &mut self.moving);
                self.asleep = c.asleep;
                self.ledger.sleep_dissipation += c.energy;
            }
            lap(&mut t, &mut self.counters.neighbour);

            let sleeping = self.asleep > 0;
            let mut tally = std::mem::take(&mut self.tally);
            tally.reset();
            interactions::particle_pairs(&mut self.particles, &mut self.nl, &self.materials, dt, sleeping, &mut tally);
            lap(&mut t, &mut self.counters.force);
            interactions::wall_pairs(&mut self.particles, &mut self.nl, &self.walls, &self.materials, dt, sleeping, &mut tally);
            lap(&mut t, &mut self.counters.walls);

            for &(i, j) in &tally.impulses {
                let i = i as usize;
                // A sleeping particle does not move: a contact born with it acts on the other body.
                if sleeping && self.particles.sleep.asleep[i] {
                    continue;
                }
                self.particles.velocity[i] += j * self.particles.inv_mass[i];
            }
            let fuse = k + 1 < n && !(self.counters.steps + 1).is_multiple_of(self.config.guards.energy_check_interval);
            let next = if fuse {
                let (kinetic, max_d2, momentum) = integrator::close_and_open(&mut self.particles, g, dt, &self.nl.reference, sleeping);
                self.kinetic = kinetic;
                Some((max_d2, momentum))
            } else {
                self.kinetic = integrator::closing_half_kick(&mut self.particles, g, 0.5 * dt, sleeping);
                None
            };
            lap(&mut t, &mut self.counters.integrate);

            self.time += dt;
            self.counters.steps += 1;
            self.counters.particle_steps += self.particles.len() as u64;
            self.counters.asleep_particle_steps += self.asleep as u64;
            self.book(&tally);
            self.tally = tally;
            let result = self.guard();
            lap(&mut t, &mut self.counters.guards);
            result?;
            if let Some((max_d2, momentum)) = next {
                self.opened(momentum)?;
                opened = Some(max_d2);
            }
        }
        Ok(())
    }

    /// Books the work of gravity over the step just opened, whose total momentum is `momentum`.
    fn opened(&mut self, momentum: Vec3) -> Result<(), Unstable> {
        self.ledger.gravity_work += self.timing.dt * self.config.gravity.dot(momentum);
        if !momentum.is_finite() {
            return Err(self.unstable("non-finite particle velocity".into()));
        }
        Ok(())
    }

    /// Steps until `stop(self)` is true (checked after every step) or `max_steps` were taken.
    /// Returns the number of steps taken.
    pub fn run_until(&mut self, max_steps: u64, mut stop: impl FnMut(&World) -> bool) -> Result<u64, Unstable> {
        for k in 0..max_steps {
            self.step()?;
            if stop(self) {
                return Ok(k + 1);
            }
        }
        Ok(max_steps)
    }

    // ---- queries ----

    pub fn len(&self) -> usize {
        self.particles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    /// All particle arrays (slots change order at neighbour rebuilds; `ids` are stable).
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    pub fn positions(&self) -> &[Vec3] {
        &self.particles.position
    }

    pub fn velocities(&self) -> &[Vec3] {
        &self.particles.velocity
    }

    pub fn angular_velocities(&self) -> &[Vec3] {
        &self.particles.angular_velocity
    }

    pub fn radii(&self) -> &[f64] {
        &self.particles.radius
    }

    pub fn ids(&self) -> &[u64] {
        &self.particles.id
    }

    /// The current slot of the particle with `id`.
    pub fn slot_of(&self, id: u64) -> Option<usize> {
        self.particles.id.iter().position(|&i| i == id)
    }

    pub fn view(&self, slot: usize) -> ParticleView {
        let p = &self.particles;
        ParticleView {
            index: slot,
            id: p.id[slot],
            position: p.position[slot],
            velocity: p.velocity[slot],
            angular_velocity: p.angular_velocity[slot],
            radius: p.radius[slot],
            mass: p.mass[slot],
        }
    }

    /// Translational kinetic energy [J] after the last step.
    pub fn kinetic_energy_translational(&self) -> f64 {
        self.kinetic.0
    }

    /// Rotational kinetic energy [J] after the last step.
    pub fn kinetic_energy_rotational(&self) -> f64 {
        self.kinetic.1
    }

    /// Elastic energy stored in the contacts (normal and tangential springs) [J].
    pub fn elastic_energy(&self) -> f64 {
        interactions::elastic_energy(&self.particles, &self.nl, &self.walls, &self.materials)
    }

    /// Gravitational potential energy `-sum m g.x` [J] (zero at the origin).
    pub fn gravitational_energy(&self) -> f64 {
        let g = self.config.gravity;
        -(0..self.len()).map(|i| self.particles.mass[i] * g.dot(self.particles.position[i])).sum::<f64>()
    }

    /// Total linear momentum [kg m/s].
    pub fn momentum(&self) -> Vec3 {
        let p = &self.particles;
        (0..p.len()).fold(Vec3::ZERO, |s, i| s + p.velocity[i] * p.mass[i])
    }

    /// Work of gravity and walls, and dissipation, since the world was built.
    pub fn energy_ledger(&self) -> EnergyLedger {
        self.ledger
    }

    /// Largest overlap / radius (of the smaller body) at the last step.
    pub fn overlap_ratio(&self) -> f64 {
        self.overlap_ratio
    }

    /// Largest overlap / radius over all steps so far.
    pub fn peak_overlap_ratio(&self) -> f64 {
        self.peak_overlap_ratio
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn steps(&self) -> u64 {
        self.counters.steps
    }

    pub fn particle_steps(&self) -> u64 {
        self.counters.particle_steps
    }

    pub fn neighbour_rebuilds(&self) -> u64 {
        self.counters.neighbour_rebuilds
    }

    /// Per-stage wall times and counts.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The time step in use [s].
    pub fn dt(&self) -> f64 {
        self.timing.dt
    }

    /// The critical (stability) time step [s].
    /// The largest step stable in any packing of these spheres ([`Timing::dt_stable`]).
    pub fn dt_stable(&self) -> f64 {
        self.timing.dt_stable
    }

    pub fn dt_critical(&self) -> f64 {
        self.timing.dt_critical
    }

    /// The shortest collision time of the contact types [s].
    pub fn collision_time(&self) -> f64 {
        self.timing.t_c
    }

    pub fn timing(&self) -> Timing {
        self.timing
    }

    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }

    pub fn neighbour_list(&self) -> &NeighbourList {
        &self.nl
    }

    /// Touching contacts at the last evaluation: `(particle-particle, particle-wall)`.
    pub fn contact_count(&self) -> (usize, usize) {
        (self.nl.hist.iter().filter(|h| h.touching).count(), self.nl.wall_hist.iter().filter(|h| h.touching).count())
    }

    /// Heap bytes held by particles, neighbour lists, contact history and walls.
    pub fn heap_bytes(&self) -> usize {
        self.memory().total()
    }

    /// Heap bytes held, by part (capacities, as allocated).
    pub fn memory(&self) -> MemoryUse {
        MemoryUse {
            state: self.particles.heap_bytes(),
            neighbour_list: self.nl.heap_bytes(),
            contact_history: self.nl.history_bytes(),
            walls: self.walls.capacity() * std::mem::size_of::<Option<Wall>>(),
        }
    }

    // ---- internals ----

    fn rebuild(&mut self, keep: Option<&[bool]>) {
        let r_max = self.particles.radius.iter().fold(0.0f64, |a, &r| a.max(r));
        if r_max > 0.0 {
            self.nl.skin = self.config.skin_ratio * r_max;
        }
        self.nl.rebuild(&mut self.particles, &self.walls, &self.materials, keep);
        self.counters.neighbour_rebuilds += 1;
        self.needs_rebuild = false;
    }

    /// After a change of particles or walls: rebuild, evaluate forces without advancing the
    /// history, and restart the energy balance.
    fn refresh(&mut self, keep: Option<&[bool]>) {
        self.rebuild(keep);
        self.asleep = self.particles.sleep.count();
        let sleeping = self.asleep > 0;
        let mut tally = ForceTally::default();
        interactions::particle_pairs(&mut self.particles, &mut self.nl, &self.materials, 0.0, sleeping, &mut tally);
        interactions::wall_pairs(&mut self.particles, &mut self.nl, &self.walls, &self.materials, 0.0, sleeping, &mut tally);
        self.overlap_ratio = tally.max_overlap_ratio;
        self.kinetic = self.measure_kinetic();
        self.rebaseline();
    }

    fn measure_kinetic(&self) -> (f64, f64) {
        let p = &self.particles;
        let t = (0..p.len()).map(|i| p.mass[i] * p.velocity[i].norm2()).sum::<f64>();
        let r = (0..p.len()).map(|i| p.inertia[i] * p.angular_velocity[i].norm2()).sum::<f64>();
        (0.5 * t, 0.5 * r)
    }

    fn mechanical_energy(&self) -> f64 {
        self.kinetic.0 + self.kinetic.1 + self.elastic_energy()
    }

    fn rebaseline(&mut self) {
        self.baseline = EnergyBaseline::new(self.mechanical_energy(), self.ledger);
    }

    fn book(&mut self, t: &ForceTally) {
        self.ledger.normal_dissipation += t.normal_dissipation;
        self.ledger.friction_dissipation += t.friction_dissipation;
        self.ledger.rolling_dissipation += t.rolling_dissipation;
        self.ledger.rolling_dashpot_dissipation += t.rolling_dashpot_dissipation;
        self.counters.rolling_contact_steps += t.rolling_contacts;
        self.counters.rolling_over_limit_steps += t.rolling_over_limit;
        self.ledger.wall_work += t.wall_work;
        self.overlap_ratio = t.max_overlap_ratio;
        self.peak_overlap_ratio = self.peak_overlap_ratio.max(t.max_overlap_ratio);
    }

    fn unstable(&self, message: String) -> Unstable {
        Unstable { message, step: self.counters.steps, time: self.time }
    }

    fn guard(&mut self) -> Result<(), Unstable> {
        let g = self.config.guards;
        let (kt, kr) = self.kinetic;
        if !(kt.is_finite() && kr.is_finite()) {
            return Err(self.unstable(format!("non-finite kinetic energy ({kt}, {kr})")));
        }
        if self.overlap_ratio > g.max_overlap_ratio {
            return Err(self.unstable(format!(
                "overlap {:.3} of a radius exceeds the limit {} (dt = {:.3e} s, critical {:.3e} s)",
                self.overlap_ratio, g.max_overlap_ratio, self.timing.dt, self.timing.dt_critical
            )));
        }
        if self.counters.steps.is_multiple_of(g.energy_check_interval) {
            let e = self.mechanical_energy();
            check_energy(e, &self.ledger, &mut self.baseline, g.energy_tolerance).map_err(|m| self.unstable(m))?;
        }
        Ok(())
    }
}
