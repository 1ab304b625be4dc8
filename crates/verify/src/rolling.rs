//! Rolling resistance (EPSD, [`uq_dem::rolling_resistance`]) against rigid-body mechanics:
//! a sphere rolling on a plane decelerates at the rate theory gives and stops where it predicts;
//! on a slope below the limit it does not roll, above it it rolls at the predicted rate; the
//! rolling torque's work is booked in the energy ledger; its stability limit joins the critical
//! step.
//!
//! Materials: the default scene's particle-wall pair (e = 0.79, 27.2/16.5 deg, E = 2e8 Pa,
//! r_K = 2/7) with `mu_r = 0.1`, `eta_r = 0.3`, dt = t_c/20. The sphere starts at its equilibrium
//! overlap, so `F_n = m g` from the start.
//!
//! Theory (a solid sphere, `I = 2/5 m r^2`, on a wall: `r_eff = r`, limit `M = mu_r r F_n`;
//! lever arm to the contact `a = r - s`, `s = m g / K_n` the resting overlap, `s/r ~ 4e-7`):
//! - rolling without slip, once the spring has saturated the torque is constant, so
//!   `(I + m a^2) dw/dt = -M`, `dv/dt = a dw/dt`: the deceleration is
//!   `mu_r r m g a / (I + m a^2)`, i.e. `5/7 mu_r g` for `a = r` (`5/7 mu_r g r_eff / r` for a
//!   general rolling radius);
//! - the spring phase before it: the torque rises as `k_r theta` up to `M` over the rotation
//!   `theta_s = M / k_r = m g / (2.25 K_n mu_r r)` and stores `M theta_s / 2`. The work against
//!   the torque over the rotation `theta` to the stop is `M theta - M theta_s / 2` (damping in the
//!   spring phase takes a further `O(eta_r)` of that tiny term), equal to the kinetic energy
//!   `E0 = (m + I/a^2) v0^2 / 2`: the sphere stops after rolling `d = a (E0/M + theta_s/2)`
//!   (`7 v0^2 / (10 mu_r g)` plus `a theta_s / 2`, 1.1e-9 m here), at `t = v0 / decel` plus the
//!   spring phase's `theta_s/(2 w0)`;
//! - dissipated by the rolling torque up to the stop: `M (theta - theta_s)` = `E0 - M theta_s/2`;
//! - on a slope `theta`: held (the spring takes `M = r m g sin theta`) while
//!   `tan theta <= mu_r`; above, it rolls at `g (sin theta - mu_r cos theta) m a^2/(I + m a^2)`
//!   (`5/7 g (sin theta - mu_r cos theta)`), as long as the tangential spring sticks
//!   (`tan theta` far below `3.5 mu_s`).

//!
//! The two rolling laws ([`uq_dem::rolling_resistance::RollingLaw`]) give the same torque at full
//! mobilisation of a steady roll (`epsd`: the capped spring, its dashpot off; `sds`: spring plus
//! dashpot capped together), so the rolling run's deceleration, stop and dissipation hold for
//! both; `sds` must never exceed the limit. Below the limit the dashpot is checked against the
//! damped oscillator it makes: a sphere rocked on the floor with a rotation well below the
//! spring's saturation oscillates about the contact at `w_r = sqrt(k_r / I_r)`,
//! `I_r = I + m r^2`, with damping ratio exactly `eta_r` (by the rule `C_r = 2 eta_r
//! sqrt(I_r k_r)`), so successive peaks of its angular velocity fall by
//! `exp(-2 pi eta_r / sqrt(1 - eta_r^2))`.

use super::incline::{self, LineFit};
use super::{DENSITY, RADIUS, Record, params};
use uq_dem::material::RollingLaw;
use uq_dem::{ParticleSpec, Vec3, Wall, World, WorldConfig};
use std::time::Instant;

const G: f64 = 9.81;
/// Rolling friction and damping ratio of the cases (particle-wall).
pub const MU_R: f64 = 0.1;
pub const ETA_R: f64 = 0.3;
/// Launch speed of the rolling case [m/s].
pub const V0: f64 = 0.1;
/// Tolerance of the rolling cases: the forces are constant once the spring saturates (Verlet is
/// exact for them), so what is left is the tangential spring's residual oscillation (undamped,
/// ~1e-4 of the speed, averaged by the fits) and a fraction of a step over the stop (4e-5).
pub const TOLERANCE: f64 = 1e-3;

fn config(mu_r: f64, eta_r: f64, law: RollingLaw) -> WorldConfig {
    WorldConfig::new(params(0.809, 35.5, 29.6), params(0.79, 27.2, 16.5).with_rolling(mu_r, eta_r).with_rolling_law(law))
}

/// A sphere resting on the floor `z = 0` under `g` along -z, rolling without slip at `v0` along x
/// (particle-wall rolling friction [`MU_R`]).
pub fn rolling_sphere(v0: f64) -> World {
    sphere_on_floor(v0, MU_R, ETA_R, RollingLaw::Epsd)
}

fn sphere_on_floor(v0: f64, mu_r: f64, eta_r: f64, law: RollingLaw) -> World {
    let c = config(mu_r, eta_r, law);
    let probe = World::new(c.clone(), &[ParticleSpec::new(Vec3::new(0.0, 0.0, 1.0), RADIUS, DENSITY)]).unwrap();
    let m = probe.particles().mass[0];
    let kn = probe.materials().pw_physics(RADIUS, m).kn;
    let z = RADIUS - m * G / kn;
    let spec = ParticleSpec::new(Vec3::new(0.0, 0.0, z), RADIUS, DENSITY)
        .with_velocity(Vec3::new(v0, 0.0, 0.0))
        .with_angular_velocity(Vec3::new(0.0, v0 / z, 0.0));
    let mut w = World::new(c, &[spec]).unwrap();
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    w
}

/// The rigid-body numbers of [`rolling_sphere`] (see the module's theory).
pub struct RollingTheory {
    pub deceleration: f64,
    pub stop_distance: f64,
    pub stop_time: f64,
    pub dissipated: f64,
    /// The spring phase's rotation `theta_s` [rad].
    pub theta_s: f64,
}

pub fn rolling_theory(w: &World, v0: f64) -> RollingTheory {
    let p = w.particles();
    let (m, inertia, r) = (p.mass[0], p.inertia[0], p.radius[0]);
    let arm = p.position[0].z;
    let kn = w.materials().pw_physics(r, m).kn;
    let limit = MU_R * r * m * G;
    let theta_s = limit / (2.25 * kn * (MU_R * r).powi(2));
    let e0 = 0.5 * (m + inertia / (arm * arm)) * v0 * v0;
    let deceleration = limit * arm / (inertia + m * arm * arm);
    let w0 = v0 / arm;
    RollingTheory {
        deceleration,
        stop_distance: arm * (e0 / limit + 0.5 * theta_s),
        stop_time: v0 / deceleration + 0.5 * theta_s / w0,
        dissipated: e0 - 0.5 * limit * theta_s,
        theta_s,
    }
}

/// What a rolling run measured.
pub struct RollingRun {
    /// Least-squares slope of `v(t)` over the middle half of the roll (sign: a deceleration).
    pub deceleration: f64,
    pub stop_distance: f64,
    pub stop_time: f64,
    /// Rolling dissipation in the ledger at the stop, and the other dissipation.
    pub rolling_dissipation: f64,
    pub other_dissipation: f64,
    /// The mechanical energy lost from the start to the stop, by the world's own energies
    /// (kinetic, elastic, gravity's work), less the normal and friction dissipation.
    pub energy_lost: f64,
    /// Contact-steps whose torque exceeded the limit, of all rolling contact-steps.
    pub over_limit_steps: u64,
    pub contact_steps: u64,
    pub theory: RollingTheory,
}

/// Rolls the sphere from `V0` under `law` until its speed first crosses zero (interpolated).
pub fn rolling_run(law: RollingLaw) -> RollingRun {
    let mut w = sphere_on_floor(V0, MU_R, ETA_R, law);
    let theory = rolling_theory(&w, V0);
    let mechanical = |w: &World| w.kinetic_energy_translational() + w.kinetic_energy_rotational() + w.elastic_energy();
    let start = mechanical(&w);
    let x0 = w.positions()[0].x;
    let dt = w.dt();
    let limit = (2.0 * theory.stop_time / dt) as u64;
    let (fit_from, fit_to) = (0.25 * theory.stop_time, 0.75 * theory.stop_time);
    let mut fit = LineFit::default();
    let mut prev = (w.time(), w.velocities()[0].x, x0);
    let (mut stop_time, mut stop_x) = (f64::NAN, f64::NAN);
    for _ in 0..limit {
        w.step().expect("stable");
        let now = (w.time(), w.velocities()[0].x, w.positions()[0].x);
        if now.0 >= fit_from && now.0 <= fit_to {
            fit.add(now.0, now.1);
        }
        if now.1 <= 0.0 {
            let f = prev.1 / (prev.1 - now.1);
            stop_time = prev.0 + f * (now.0 - prev.0);
            stop_x = prev.2 + f * (now.2 - prev.2);
            break;
        }
        prev = now;
    }
    let l = w.energy_ledger();
    RollingRun {
        deceleration: -fit.slope(),
        stop_distance: stop_x - x0,
        stop_time,
        rolling_dissipation: l.rolling_dissipation,
        other_dissipation: l.normal_dissipation + l.friction_dissipation,
        energy_lost: start - mechanical(&w) + l.gravity_work - l.normal_dissipation - l.friction_dissipation,
        over_limit_steps: w.counters().rolling_over_limit_steps,
        contact_steps: w.counters().rolling_contact_steps,
        theory,
    }
}

/// Rolling friction and angular speed of the dashpot case: a rotation amplitude `w0 / w_r` of
/// 0.3 of the spring's saturation rotation `theta_s`, so the limit never binds.
pub const MU_R_DASHPOT: f64 = 0.02;
const DASHPOT_AMPLITUDE: f64 = 0.3;

/// What the rocked sphere's angular velocity did over its first three periods.
pub struct DashpotRun {
    /// `ln(peak_k / peak_(k+1))` averaged over two periods, turned into a damping ratio.
    pub damping_ratio: f64,
    /// The damped angular frequency, from the first and third peak.
    pub frequency: f64,
    /// `sqrt(k_r / I_r) sqrt(1 - eta_r^2)`.
    pub expected_frequency: f64,
    pub dashpot_share: f64,
}

/// A sphere at rest on the floor given a small rolling velocity (rotation and translation
/// rolling without slip), under `law`, followed through three periods of its rocking.
pub fn dashpot_run(law: RollingLaw) -> DashpotRun {
    let probe = sphere_on_floor(0.0, MU_R_DASHPOT, ETA_R, law);
    let p = probe.particles();
    let (m, r, i) = (p.mass[0], p.radius[0], p.inertia[0]);
    let kn = probe.materials().pw_physics(RADIUS, m).kn;
    let a = r - m * G / kn;
    let c = uq_dem::rolling_resistance::pw_coefficients(MU_R_DASHPOT, ETA_R, kn, r, m, i);
    let i_r = i + m * r * r;
    let w_r = (c.kr / i_r).sqrt();
    let theta_s = c.arm * m * G / c.kr;
    let w0 = DASHPOT_AMPLITUDE * theta_s * w_r;
    let mut w = sphere_on_floor(0.0, MU_R_DASHPOT, ETA_R, law);
    let spec = ParticleSpec::new(w.positions()[0], RADIUS, DENSITY)
        .with_velocity(Vec3::new(w0 * a, 0.0, 0.0))
        .with_angular_velocity(Vec3::new(0.0, w0, 0.0));
    w = World::new(w.config().clone(), &[spec]).unwrap();
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    let period = 2.0 * std::f64::consts::PI / w_r;
    let steps = (3.2 * period / w.dt()) as usize;
    // The lobes of w_y between its sign changes, each with its peak |w_y|: two lobes a period.
    // A sign change less than a quarter period after the last (the fast tangential mode's
    // ripple about zero) does not end a lobe.
    let mut lobes: Vec<(f64, f64)> = vec![(0.0, w0)];
    let (mut sign, mut started) = (1.0f64, 0.0f64);
    for _ in 0..steps {
        w.step().expect("stable");
        let (t, wy) = (w.time(), w.angular_velocities()[0].y);
        if wy * sign < 0.0 && t - started > 0.25 * period {
            sign = -sign;
            started = t;
            lobes.push((t, 0.0));
        }
        let last = lobes.last_mut().unwrap();
        if wy.abs() > last.1 {
            *last = (t, wy.abs());
        }
    }
    // Lobe 0 starts at w0 with the velocity already falling: its largest value is no envelope
    // peak. Lobes 1 and 5 are two damped periods apart, whatever the phase of their peaks.
    let nan = (f64::NAN, f64::NAN);
    let ((t0, p0), (t4, p4)) = (lobes.get(1).copied().unwrap_or(nan), lobes.get(5).copied().unwrap_or(nan));
    let delta = (p0 / p4).ln() / 2.0;
    let l = w.energy_ledger();
    DashpotRun {
        damping_ratio: delta / (4.0 * std::f64::consts::PI * std::f64::consts::PI + delta * delta).sqrt(),
        frequency: 2.0 * 2.0 * std::f64::consts::PI / (t4 - t0),
        expected_frequency: w_r * (1.0 - ETA_R * ETA_R).sqrt(),
        dashpot_share: l.rolling_dashpot_dissipation / l.rolling_dissipation,
    }
}

/// The dashpot against the damped oscillator (see the module's theory). Tolerance 1e-2: the
/// tangential spring, about 300 times stiffer than the rolling one at `mu_r` = 0.02, lets the
/// contact point give, which lowers the frequency by the order of half that ratio (0.5 %
/// measured), and the peaks are read at the step (1/1700 of a period).
pub fn dashpot() -> Vec<Record> {
    let mut out = Vec::new();
    for law in [RollingLaw::Epsd, RollingLaw::Sds] {
        let t = Instant::now();
        let d = dashpot_run(law);
        let name = law.as_str();
        let detail = format!("mu_r = {MU_R_DASHPOT}, eta_r = {ETA_R}, amplitude {DASHPOT_AMPLITUDE} of the saturation rotation; dashpot's share of the rolling dissipation {:.4}", d.dashpot_share);
        out.push(Record::compare(format!("rolling dashpot damping ratio (log decrement), {name}"), ETA_R, d.damping_ratio, 1e-2, t, detail.clone()));
        out.push(Record::compare(format!("rolling dashpot frequency (sqrt(k_r/I_r) sqrt(1-eta_r^2)), {name}"), d.expected_frequency, d.frequency, 1e-2, t, detail));
    }
    out
}

/// Outcome of one slope run.
pub struct SlopeRun {
    pub theta: f64,
    /// Least-squares slope of the down-slope velocity over 20 ms after the tilt.
    pub acceleration: f64,
    /// Distance rolled over those 20 ms.
    pub distance: f64,
}

/// A sphere on the plane tilted so that `tan theta = ratio * mu_r` ([`incline::tilt`]), then
/// 20 ms measured.
pub fn slope_run(ratio: f64) -> SlopeRun {
    let mut w = rolling_sphere(0.0);
    let theta = (ratio * MU_R).atan();
    incline::tilt(&mut w, G, theta);
    let x0 = w.positions()[0].x;
    let acceleration = incline::fitted_acceleration(&mut w, 0.02);
    SlopeRun { theta, acceleration, distance: w.positions()[0].x - x0 }
}

/// Slope ratios `tan theta / mu_r` of the hold and roll cases.
pub const HOLD_RATIO: f64 = 0.9;
pub const ROLL_RATIO: f64 = 1.5;

/// Below the limit (`tan theta = 0.9 mu_r`, 5.1 deg) the sphere stays: the distance it moves in
/// 20 ms, over what a sphere rolling freely down that slope would cover (`5/7 g sin theta t^2/2`),
/// must be below 1e-3 (the spring's elastic give, `r M/k_r`, is ~1e-9 m against 1e-3 m).
/// Above it (`tan theta = 1.5 mu_r`) it rolls at `5/7 g (sin theta - mu_r cos theta)`
/// (tolerance [`TOLERANCE`]).
pub fn slope() -> Vec<Record> {
    let t = Instant::now();
    let h = slope_run(HOLD_RATIO);
    let free = 0.5 * 5.0 / 7.0 * G * h.theta.sin() * 0.02 * 0.02;
    let hold = Record::compare(
        "rolling slope hold (distance / free roll)",
        0.0,
        h.distance.abs() / free,
        TOLERANCE,
        t,
        format!(
            "tan(theta) = {HOLD_RATIO} mu_r (theta = {:.3} deg): moved {:.2e} m in 20 ms, a free sphere {:.2e} m",
            h.theta.to_degrees(),
            h.distance,
            free
        ),
    );
    let t = Instant::now();
    let r = slope_run(ROLL_RATIO);
    let roll = Record::compare(
        "rolling slope roll (5/7 g (sin - mu_r cos))",
        5.0 / 7.0 * G * (r.theta.sin() - MU_R * r.theta.cos()),
        r.acceleration,
        TOLERANCE,
        t,
        format!("tan(theta) = {ROLL_RATIO} mu_r (theta = {:.3} deg), mu_r = {MU_R}", r.theta.to_degrees()),
    );
    vec![hold, roll]
}

/// Particle-wall rolling friction of the stability case: the largest allowed, where the rolling
/// bound is the binding one (at `mu_r = 0.1` the normal bound still binds).
pub const MU_R_STABILITY: f64 = 1.0;

/// The critical step with rolling resistance, by hand: the rolling spring of the lightest
/// sphere's wall pair (`w_r^2 = k_r / I`, `k_r = 2.25 K_n mu_r^2 r^2`) added to its tangential
/// `w_t^2`, and the damped rolling bound `2 (sqrt(1+z^2) - z) / w_r`, `z = C_r / (2 sqrt(k_r I))`
/// with `C_r = 2 eta_r sqrt(k_r (I + m r^2))`. Tolerance 1e-12 (round-off).
pub fn stability() -> Record {
    let t = Instant::now();
    let w = sphere_on_floor(0.0, MU_R_STABILITY, ETA_R, RollingLaw::Epsd);
    let p = w.particles();
    let (m, r, i) = (p.mass[0], p.radius[0], p.inertia[0]);
    let mat = w.materials();
    let mut expected = f64::INFINITY;
    for (law, kn, m_star, i_pure, i_contact, r_eff, rot) in [
        (mat.pp, std::f64::consts::PI * r * super::YOUNGS_MODULUS / 2.0, 0.5 * m, 0.5 * i, 0.5 * (i + m * r * r), 0.5 * r, 2.0 * r * r / i),
        (mat.pw, std::f64::consts::PI * r * super::YOUNGS_MODULUS, m, i, i + m * r * r, r, r * r / i),
    ] {
        let w0 = (kn / m_star).sqrt();
        let kr = 2.25 * kn * (law.mu_r * r_eff).powi(2);
        let wr2 = kr / i_pure;
        let wt = (law.r_k * kn * (1.0 / m_star + rot) + wr2).sqrt();
        expected = expected.min(2.0 * ((1.0 + law.eta * law.eta).sqrt() - law.eta) / w0).min(2.0 / wt);
        if law.mu_r > 0.0 {
            let cr = 2.0 * law.eta_r * (kr * i_contact).sqrt();
            let z = cr / (2.0 * (kr * i_pure).sqrt());
            expected = expected.min(2.0 * ((1.0 + z * z).sqrt() - z) / wr2.sqrt());
        }
    }
    Record::compare(
        "rolling stability bound (critical dt by hand)",
        expected,
        w.dt_critical(),
        1e-12,
        t,
        format!("pw mu_r = {MU_R_STABILITY}, eta_r = {ETA_R}; without rolling {:.6e} s", super::stability::critical_dt_by_hand()),
    )
}

/// The rolling run's records under `law` (the run is shared by them); the `epsd` names are the
/// ones uq has always printed.
fn rolling_records(law: RollingLaw) -> Vec<Record> {
    let t = Instant::now();
    let r = rolling_run(law);
    let wall_s = t.elapsed().as_secs_f64();
    let th = &r.theory;
    let detail = format!(
        "v0 = {V0} m/s, mu_r = {MU_R}, eta_r = {ETA_R}, spring phase theta_s = {:.2e} rad; torque over the limit in {} of {} contact-steps",
        th.theta_s, r.over_limit_steps, r.contact_steps
    );
    let tag = if law == RollingLaw::Epsd { String::new() } else { format!(", {}", law.as_str()) };
    let mut out = vec![
        Record::compare(format!("rolling deceleration (5/7 mu_r g){tag}"), th.deceleration, r.deceleration, TOLERANCE, t, detail.clone()),
        Record::compare(format!("rolling stop distance (7 v0^2 / 10 mu_r g){tag}"), th.stop_distance, r.stop_distance, TOLERANCE, t, detail.clone()),
        Record::compare(format!("rolling stop time (7 v0 / 5 mu_r g){tag}"), th.stop_time, r.stop_time, TOLERANCE, t, detail.clone()),
    ];
    // Under `sds` a dashpot torque above the limit winds the spring against the roll (the spring
    // is set to the capped total minus the dashpot), so at the stop it holds other than
    // `M theta_s / 2`: the ledger is checked against the energy the world lost instead.
    out.push(match law {
        RollingLaw::Epsd => Record::compare(
            "rolling dissipation in the ledger",
            th.dissipated,
            r.rolling_dissipation,
            TOLERANCE,
            t,
            format!("E0 - M theta_s / 2; normal + friction dissipation {:.2e} J", r.other_dissipation),
        ),
        RollingLaw::Sds => Record::compare(
            "rolling dissipation in the ledger (energy lost), sds",
            r.energy_lost,
            r.rolling_dissipation,
            TOLERANCE,
            t,
            format!("kinetic + elastic lost + gravity work - normal and friction dissipation; E0 - M theta_s / 2 would be {:.6e} J", th.dissipated),
        ),
    });
    if law == RollingLaw::Sds {
        out.push(Record::compare("rolling torque over the limit (contact-steps), sds", 0.0, r.over_limit_steps as f64, 0.0, t, detail));
    }
    for rec in &mut out {
        rec.wall_s = wall_s;
    }
    out
}

/// All rolling cases.
pub fn all() -> Vec<Record> {
    let mut out = rolling_records(RollingLaw::Epsd);
    out.extend(slope());
    out.push(stability());
    out.extend(rolling_records(RollingLaw::Sds));
    out.extend(dashpot());
    out
}
