//! What the stages hand on: a settled fill, and the end of a run with everything its row reports.

use super::*;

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
        // Rolling resistance: the dashpot's part of `energy_rolling_dissipation_j` (while the
        // limit does not bind), and how often a rolling contact's torque exceeded the limit.
        v.push(("energy_rolling_dashpot_j".to_string(), self.energy.as_ref().map_or(f64::NAN, |b| b.ledger.rolling_dashpot_dissipation)));
        let c = &self.counters;
        v.push(("rolling_contact_steps".to_string(), c.rolling_contact_steps as f64));
        let frac = if c.rolling_contact_steps > 0 { c.rolling_over_limit_steps as f64 / c.rolling_contact_steps as f64 } else { 0.0 };
        v.push(("rolling_over_limit_frac".to_string(), frac));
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

/// The heap's measurements and the run's counters. Unstable runs report no angle: their state
/// is not a result.
pub(super) fn measure(world: &World, s: &SceneConfig, status: Status, message: String, n_removed: usize, removed_energy: f64) -> Outcome {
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
