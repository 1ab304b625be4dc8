//! Dense packings stiffen (docs/physics.md, Time step and stability): the largest stable `dt` of a settled pile, found by
//! bisection, against the single-contact critical step the engine derives
//! ([`uq_dem::timestep`]). A particle pressed by `k` contacts responds with about `k` times
//! one contact's stiffness (and damping), so the pile's fastest mode is faster than one
//! contact's, and its bound lower. `uq bench --stable-dt SCENE` measures it; the margin the
//! default `n_c = 20` leaves is `dt_stable / (t_c / 20)` (docs/numerics.md).
//!
//! A trial restores the settled state bit for bit with another `dt` (contact history and all)
//! and steps it; it is unstable if an engine guard trips or the translational kinetic energy
//! per particle rises above [`KE_LIMIT`] (100 times the default rest threshold: a settled pile
//! stays far below it; an unstable mode grows exponentially through it).

use uq_dem::World;

/// Kinetic energy per particle [J] that counts as blown up.
pub const KE_LIMIT: f64 = 1e-7;

/// The bisection's answer.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StableDt {
    pub particles: usize,
    /// Touching contacts per particle in the settled pile (particle-particle pairs count twice).
    pub contacts_per_particle: f64,
    pub t_c: f64,
    /// The step the pile settled with.
    pub dt_default: f64,
    /// The engine's single-contact critical step.
    pub dt_single_contact: f64,
    /// Largest step found stable and smallest found unstable.
    pub dt_stable: f64,
    pub dt_unstable: f64,
    /// Every trial: `(dt, stable, why not)`.
    pub trials: Vec<(f64, bool, String)>,
}

/// `world` with the step `dt` (everything else bit for bit the same).
pub fn with_dt(world: &World, dt: f64) -> World {
    let mut v = serde_json::to_value(world).expect("a world serialises");
    v["timing"]["dt"] = serde_json::json!(dt);
    serde_json::from_value(v).expect("a world with another dt deserialises")
}

/// Whether `settled` stays stable for `steps` steps at `dt`; `Err` says why not.
pub fn trial(settled: &World, dt: f64, steps: u64) -> Result<(), String> {
    let mut w = with_dt(settled, dt);
    let n = w.len().max(1) as f64;
    for _ in 0..steps {
        w.step().map_err(|e| e.message)?;
        if w.kinetic_energy_translational() / n > KE_LIMIT {
            return Err(format!("kinetic energy {:.3e} J per particle after {} steps", w.kinetic_energy_translational() / n, w.steps() - settled.steps()));
        }
    }
    Ok(())
}

/// Bisects `dt` between the settled step (must be stable) and above the single-contact bound,
/// until the bracket is within `rel` (e.g. 0.01).
pub fn largest_stable_dt(settled: &World, steps: u64, rel: f64) -> StableDt {
    let (pp, pw) = settled.contact_count();
    let mut out = StableDt {
        particles: settled.len(),
        contacts_per_particle: (2 * pp + pw) as f64 / settled.len().max(1) as f64,
        t_c: settled.collision_time(),
        dt_default: settled.dt(),
        dt_single_contact: settled.dt_critical(),
        dt_stable: f64::NAN,
        dt_unstable: f64::NAN,
        trials: Vec::new(),
    };
    let mut record = |dt: f64| {
        let r = trial(settled, dt, steps);
        let ok = r.is_ok();
        out.trials.push((dt, ok, r.err().unwrap_or_default()));
        ok
    };
    let (mut lo, mut hi) = (settled.dt(), 1.5 * settled.dt_critical());
    if !record(lo) {
        out.dt_unstable = lo;
        return out;
    }
    while record(hi) {
        lo = hi;
        hi *= 2.0;
        if hi > 100.0 * settled.dt_critical() {
            out.dt_stable = lo;
            return out;
        }
    }
    while hi / lo > 1.0 + rel {
        let mid = (lo * hi).sqrt();
        if record(mid) { lo = mid } else { hi = mid }
    }
    out.dt_stable = lo;
    out.dt_unstable = hi;
    out
}
