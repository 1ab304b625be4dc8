//! Per-stage timers and counts (as LAMMPS prints Pair / Neigh / Modify at the end of a run).

use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Work counts and wall time per stage since a world was built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    pub steps: u64,
    /// Sum over steps of the particle count.
    pub particle_steps: u64,
    pub neighbour_rebuilds: u64,
    /// Neighbour-list checks, rebuilds and re-sorting, and the sleep checks.
    pub neighbour: Duration,
    /// Particle-particle contact forces.
    pub force: Duration,
    /// Wall motion and particle-wall contact forces.
    pub walls: Duration,
    /// Kicks and drift.
    pub integrate: Duration,
    /// Stability guards (overlap, energy balance).
    pub guards: Duration,
    /// Sum over steps of the count of sleeping particles ([`super::sleep`]), which cost only
    /// the passes over them. Last: a stored world is a MessagePack array, whose earlier fields
    /// keep their places.
    #[serde(default)]
    pub asleep_particle_steps: u64,
    /// Sum over steps of the touching contacts that resist rolling ...
    #[serde(default)]
    pub rolling_contact_steps: u64,
    /// ... and of those whose rolling torque exceeded `mu_r r_eff F_n` (the `epsd` law's dashpot
    /// on a spring near its limit).
    #[serde(default)]
    pub rolling_over_limit_steps: u64,
}

impl Counters {
    pub fn total(&self) -> Duration {
        self.neighbour + self.force + self.walls + self.integrate + self.guards
    }

    /// The stages as `(name, seconds)`, in step order.
    pub fn stages(&self) -> [(&'static str, f64); 5] {
        [
            ("integrate", self.integrate.as_secs_f64()),
            ("neighbour", self.neighbour.as_secs_f64()),
            ("force", self.force.as_secs_f64()),
            ("walls", self.walls.as_secs_f64()),
            ("guards", self.guards.as_secs_f64()),
        ]
    }

    /// A LAMMPS-style breakdown table: stage, seconds, share.
    pub fn breakdown(&self) -> String {
        let total = self.total().as_secs_f64().max(1e-300);
        let mut s = format!("{:<10} {:>10} {:>7}\n", "stage", "time [s]", "%");
        for (name, t) in self.stages() {
            s += &format!("{:<10} {:>10.4} {:>6.1}%\n", name, t, 100.0 * t / total);
        }
        s += &format!("{:<10} {:>10.4}\n", "total", total);
        s
    }
}
