//! Run-time stability guards (docs/physics.md, Time step and stability): a step that finds non-finite state, an overlap
//! beyond a fraction of the radius, or energy appearing without a source fails with [`Unstable`],
//! so a blown-up run never reports a number that looks like a result.
//!
//! The energy check is a balance: `KE + elastic - W_gravity - W_walls + dissipated` stays at its
//! value at the last baseline (construction, or a change of the particle set), up to the
//! integrator's bounded error. Energy *created* beyond `energy_tolerance` times the energy scale
//! of the run (largest `KE + elastic` seen, plus the work and dissipation since the baseline)
//! means the integration has gone unstable.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Thresholds of the guards.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GuardSettings {
    /// Largest allowed overlap / radius of the smaller body.
    pub max_overlap_ratio: f64,
    /// Steps between energy-balance checks (the check costs about one force evaluation).
    pub energy_check_interval: u64,
    /// Allowed created energy as a fraction of the run's energy scale.
    pub energy_tolerance: f64,
}

impl Default for GuardSettings {
    fn default() -> Self {
        GuardSettings { max_overlap_ratio: 0.25, energy_check_interval: 200, energy_tolerance: 0.2 }
    }
}

/// A step found the state unstable; the message says which guard and the values.
#[derive(Clone, Debug, PartialEq)]
pub struct Unstable {
    pub message: String,
    /// Steps completed when it tripped.
    pub step: u64,
    pub time: f64,
}

impl fmt::Display for Unstable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unstable at step {} (t = {:.6e} s): {}", self.step, self.time, self.message)
    }
}

impl std::error::Error for Unstable {}

/// Energy bookkeeping of a world since its construction [J].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyLedger {
    /// Work done by gravity on the particles.
    pub gravity_work: f64,
    /// Work done by moving walls on the particles.
    pub wall_work: f64,
    /// Energy dissipated by the normal dashpots.
    pub normal_dissipation: f64,
    /// Energy dissipated by sliding friction (and tangential springs lost at separation).
    pub friction_dissipation: f64,
    /// Energy dissipated by rolling resistance: its dashpot, its plastic work at the limit, and
    /// rolling springs lost at separation (0 without rolling resistance).
    #[serde(default)]
    pub rolling_dissipation: f64,
    /// Kinetic energy of the particles put to sleep ([`super::sleep`]; 0 without sleeping).
    #[serde(default)]
    pub sleep_dissipation: f64,
    /// The rolling dashpots' part of `rolling_dissipation` (the rest is plastic work at the limit
    /// and springs lost at separation). Last: a stored world is a MessagePack array.
    #[serde(default)]
    pub rolling_dashpot_dissipation: f64,
}

impl EnergyLedger {
    /// Every dissipation channel summed: the one place a new channel is added, so the balance
    /// check and the scene's reported residual both see it.
    pub fn total_dissipation(&self) -> f64 {
        self.normal_dissipation + self.friction_dissipation + self.rolling_dissipation + self.sleep_dissipation
    }
}

/// What the balance check compares against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct EnergyBaseline {
    pub balance: f64,
    pub ledger: EnergyLedger,
    pub peak_mechanical: f64,
}

impl EnergyBaseline {
    pub fn new(mechanical: f64, ledger: EnergyLedger) -> Self {
        EnergyBaseline { balance: balance(mechanical, &ledger), ledger, peak_mechanical: mechanical }
    }
}

fn balance(mechanical: f64, l: &EnergyLedger) -> f64 {
    mechanical - l.gravity_work - l.wall_work + l.total_dissipation()
}

/// The energy check: `Err(message)` if energy was created beyond the tolerance.
pub(crate) fn check_energy(mechanical: f64, ledger: &EnergyLedger, base: &mut EnergyBaseline, tolerance: f64) -> Result<(), String> {
    if !mechanical.is_finite() {
        return Err(format!("non-finite energy {mechanical}"));
    }
    base.peak_mechanical = base.peak_mechanical.max(mechanical);
    let b = &base.ledger;
    let scale = base.peak_mechanical
        + (ledger.gravity_work - b.gravity_work).abs()
        + (ledger.wall_work - b.wall_work).abs()
        + (ledger.total_dissipation() - b.total_dissipation());
    let created = balance(mechanical, ledger) - base.balance;
    if created > tolerance * scale && created > 0.0 {
        return Err(format!(
            "energy rising without a source: {created:.3e} J created, more than {tolerance} of the run's energy scale {scale:.3e} J"
        ));
    }
    Ok(())
}
