//! The energy balance of a repose-box run, reported in its result row (docs/physics.md, Energy balance).
//!
//! The engine's ledger ([`EnergyLedger`]) books the work of gravity and of moving walls and the
//! dissipation since the world was built; the scene adds what leaves with removed particles.
//! A run starts from rest without overlaps (zero mechanical energy), so at its end
//!
//! `residual = KE + elastic + E_removed - (W_gravity + W_walls - dissipated)`
//!
//! is zero for exact bookkeeping. It is reported in joules and divided by the scale
//! `W_gravity`, the potential energy the particles released (all of it ends up dissipated,
//! removed or, a little, still moving). The residual is the integrator's: velocity Verlet and
//! the midpoint rule of the dashpot's work are second order in `dt`, so each collision books its
//! dissipation with a relative error of order `(w0 dt)^2`, one sign, and the run's residual is
//! that error times the dissipated energy (docs/numerics.md has the measured figures). A
//! residual far above it means the integration went wrong, as the engine's own energy guard
//! checks during the run.

use uq_dem::{EnergyLedger, ParticleView, World};

/// The residual ratio the default scene stays below (docs/numerics.md: -0.82 to -0.86 % measured
/// at `n_c = 20` on the tiny, reduced and reduced-at-full-E scenes, about `(pi/n_c)^2 / 3`; -7.9 %
/// at `n_c = 5`, -0.05 % at 80).
pub const DEFAULT_SCENE_TOLERANCE: f64 = 0.05;

/// The energy terms of a run at its end [J].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyBalance {
    pub ledger: EnergyLedger,
    /// Kinetic energy (translational and rotational) of the particles still simulated.
    pub kinetic: f64,
    /// Energy stored in the contacts' springs.
    pub elastic: f64,
    /// Mechanical energy carried out by removed particles, at their removal.
    pub removed: f64,
}

impl EnergyBalance {
    pub fn of(world: &World, removed: f64) -> EnergyBalance {
        EnergyBalance { ledger: world.energy_ledger(), kinetic: kinetic(world), elastic: world.elastic_energy(), removed }
    }

    /// What the bookkeeping fails to account for [J]: positive means energy appeared.
    pub fn residual(&self) -> f64 {
        let l = &self.ledger;
        self.kinetic + self.elastic + self.removed - (l.gravity_work + l.wall_work - l.total_dissipation())
    }

    /// The residual over the work of gravity (NaN if gravity did no work).
    pub fn residual_ratio(&self) -> f64 {
        let scale = self.ledger.gravity_work.abs();
        if scale > 0.0 { self.residual() / scale } else { f64::NAN }
    }

    /// The result row's columns, in order.
    pub fn outputs(balance: Option<&EnergyBalance>) -> Vec<(&'static str, f64)> {
        let get = |f: &dyn Fn(&EnergyBalance) -> f64| balance.map_or(f64::NAN, f);
        vec![
            ("energy_gravity_work_j", get(&|b| b.ledger.gravity_work)),
            ("energy_wall_work_j", get(&|b| b.ledger.wall_work)),
            ("energy_normal_dissipation_j", get(&|b| b.ledger.normal_dissipation)),
            ("energy_friction_dissipation_j", get(&|b| b.ledger.friction_dissipation)),
            ("energy_rolling_dissipation_j", get(&|b| b.ledger.rolling_dissipation)),
            ("energy_dissipation_j", get(&|b| b.ledger.total_dissipation())),
            ("energy_kinetic_j", get(&|b| b.kinetic)),
            ("energy_elastic_j", get(&|b| b.elastic)),
            ("energy_removed_j", get(&|b| b.removed)),
            ("energy_residual_j", get(&|b| b.residual())),
            ("energy_residual_ratio", get(&|b| b.residual_ratio())),
        ]
    }
}

fn kinetic(world: &World) -> f64 {
    world.kinetic_energy_translational() + world.kinetic_energy_rotational()
}

fn mechanical(world: &World) -> f64 {
    kinetic(world) + world.elastic_energy()
}

/// Removes the particles for which `remove` holds and adds the mechanical energy they carried
/// (their kinetic energy and their contacts' springs: the world's before minus after) to
/// `removed`. Returns how many went. Reads only: the trajectory is the same as a plain removal.
pub fn remove_booked(world: &mut World, removed: &mut f64, mut remove: impl FnMut(ParticleView) -> bool) -> usize {
    if !(0..world.len()).any(|i| remove(world.view(i))) {
        return 0;
    }
    let before = mechanical(world);
    let n = world.remove_particles_where(remove);
    *removed += before - mechanical(world);
    n
}
