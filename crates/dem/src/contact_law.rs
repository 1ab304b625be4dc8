//! The contact law (Yade's "law" functor), one for sphere-sphere and sphere-wall contacts
//! (docs/physics.md, The contact law; the study's eq. 1-5):
//! - normal: `F_n = max(0, K_n s + C_n ds/dt)`, a contact never pulls;
//! - tangential: incremental spring `F_s,e = F_s(t-dt) - K_s ds`, `ds` the tangential displacement
//!   of the contact points in the step (rotation included), `K_s = r_K K_n`; the stored spring is
//!   first turned into the current tangent plane (normal part dropped, length kept);
//! - Coulomb with static and dynamic friction: a sticking contact holds while
//!   `|F_s,e| <= mu_s F_n`, else it slides with `|F_s| = mu_d F_n` (the spring reset to that
//!   force); a sliding contact sticks again once `|F_s,e| <= mu_d F_n`.
//!
//! It also books the energy the contact dissipates (dashpot work, Coulomb work while sliding).
//!
//! Written once, over lanes ([`super::lanes`]): the force loops evaluate four contacts at a time
//! ([`evaluate_lanes`]), each branch below a select of both arms, so that each lane gives
//! bitwise what the law evaluated for that contact alone gives ([`evaluate`], one lane).
//!
//! Contact onset within a step: the dashpot force jumps from 0 to `C_n ds/dt` when bodies meet,
//! somewhere inside the step. Velocity Verlet gives that step `dt/2 F(t+dt)` of impulse whatever
//! the fraction `phi` of the step the bodies actually touched; left alone this is an O(dt) error
//! in every collision's restitution (the sign set by the phase). The law estimates
//! `phi = s / (ds/dt dt)` and returns the missing `(phi - 1/2) dt F_damp` as an impulse, and
//! starts the tangential spring with the displacement of that fraction only. With it a
//! collision's restitution error is second order in `dt` whatever its phase.

use super::contact_history::TangentialState;
use super::lanes::{Lanes, Mask, Vec3s, and, any, lane, mask, not, select, select3};
use super::vec3::Vec3;

/// The constants of one contact at one step.
#[derive(Clone, Copy, Debug)]
pub struct LawCoefficients {
    pub kn: f64,
    pub cn: f64,
    pub ks: f64,
    pub mu_s: f64,
    pub mu_d: f64,
}

/// What one evaluation returns besides the updated state.
#[derive(Clone, Copy, Debug)]
pub struct LawOutput {
    /// Total contact force on the first body.
    pub force: Vec3,
    /// Its normal part's magnitude `F_n >= 0` (the rolling resistance's limit scales with it).
    pub normal_force: f64,
    /// Energy dissipated by the normal dashpot during the step [J].
    pub normal_dissipation: f64,
    /// Energy dissipated by sliding during the step [J].
    pub friction_dissipation: f64,
    /// Impulse on the first body, along the normal, that completes the step in which the contact
    /// began (see [`evaluate`]); 0 for a contact that already touched.
    pub onset_impulse: Vec3,
}

/// Evaluates the law for a touching contact.
/// `n`: unit normal from the first body to the second; `s`: overlap; `vc`: velocity of the first
/// body's contact point relative to the second's over the step (half-step velocities: `vc dt` is
/// the step's relative displacement); `approach`: the rate of overlap the dashpot sees (predicted
/// end-of-step velocities, see [`super::integrator`]); `dt`: the spring increment's time step
/// (0 for a pure evaluation that leaves the history as it is).
/// The one-lane case of [`evaluate_lanes`], the law itself.
#[inline(always)]
pub fn evaluate(n: Vec3, s: f64, vc: Vec3, approach: f64, dt: f64, c: &LawCoefficients, state: &mut TangentialState) -> LawOutput {
    let c1 = LawLanes { kn: Lanes([c.kn]), cn: Lanes([c.cn]), ks: Lanes([c.ks]), mu_s: Lanes([c.mu_s]), mu_d: Lanes([c.mu_d]) };
    let mut st = SpringLanes { spring: Vec3s::splat(state.spring), sliding: [-(state.sliding as i64)], touching: [-(state.touching as i64)] };
    let out = evaluate_lanes(Vec3s::splat(n), Lanes([s]), Vec3s::splat(vc), Lanes([approach]), dt, &c1, &mut st);
    *state = st.get(0);
    let onset = out.onset.0[0];
    LawOutput {
        force: out.force.get(0),
        normal_force: out.normal_force.0[0],
        normal_dissipation: out.normal_dissipation.0[0],
        friction_dissipation: out.friction_dissipation.0[0],
        onset_impulse: if onset != 0.0 { n * onset } else { Vec3::ZERO },
    }
}

/// The constants of `L` contacts, one per lane.
#[derive(Clone, Copy, Debug)]
pub struct LawLanes<const L: usize> {
    pub kn: Lanes<L>,
    pub cn: Lanes<L>,
    pub ks: Lanes<L>,
    pub mu_s: Lanes<L>,
    pub mu_d: Lanes<L>,
}

/// The tangential states of `L` contacts.
#[derive(Clone, Copy, Debug)]
pub struct SpringLanes<const L: usize> {
    pub spring: Vec3s<L>,
    pub sliding: Mask<L>,
    pub touching: Mask<L>,
}

impl<const L: usize> SpringLanes<L> {
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> TangentialState) -> Self {
        let mut st = SpringLanes { spring: Vec3s::splat(Vec3::ZERO), sliding: mask(false), touching: mask(false) };
        for l in 0..L {
            let t = f(l);
            st.spring.set(l, t.spring);
            (st.sliding[l], st.touching[l]) = (-(t.sliding as i64), -(t.touching as i64));
        }
        st
    }
    #[inline(always)]
    pub fn get(&self, l: usize) -> TangentialState {
        TangentialState { spring: self.spring.get(l), sliding: lane(&self.sliding, l), touching: lane(&self.touching, l) }
    }
}

/// What [`evaluate_lanes`] returns per lane (the fields of [`LawOutput`]); the onset impulse
/// is `n * onset` (`onset` is 0 for a contact that already touched).
#[derive(Clone, Copy, Debug)]
pub struct OutputLanes<const L: usize> {
    pub force: Vec3s<L>,
    pub normal_force: Lanes<L>,
    pub normal_dissipation: Lanes<L>,
    pub friction_dissipation: Lanes<L>,
    pub onset: Lanes<L>,
}

/// The law for `L` touching contacts at once, lane by lane (arguments as in [`evaluate`]).
/// Every branch of the law is a [`select`] of both arms (an arm no lane takes is skipped), so
/// each lane's result is bitwise the one-contact law's.
#[inline(always)]
pub fn evaluate_lanes<const L: usize>(
    n: Vec3s<L>,
    s: Lanes<L>,
    vc: Vec3s<L>,
    approach: Lanes<L>,
    dt: f64,
    c: &LawLanes<L>,
    state: &mut SpringLanes<L>,
) -> OutputLanes<L> {
    let (zero, half, one, dtl) = (Lanes::splat(0.0), Lanes::splat(0.5), Lanes::splat(1.0), Lanes::splat(dt));
    let sdot = vc.dot(n);
    let elastic = c.kn * s;
    let fn_ = (elastic + c.cn * approach).max(zero);
    // Fraction of the step the bodies touched (1 for a contact that already touched).
    // Only a contact born approaching has an onset within the step (a sphere sliding into an
    // edge may touch while not approaching: nothing to correct there).
    let born = if dt > 0.0 { and(not(state.touching), sdot.gt(zero)) } else { mask(false) };
    let phi = if any(born) { select(born, (s / (sdot * dtl)).min(one), one) } else { one };
    // Net impulse of the step stays `phi dt F_damp + dt/2 F_elastic >= 0`: never a pull.
    let onset = select(born, -(phi - half) * dtl * (fn_ - elastic).max(zero), zero);

    // Work of the dashpot over the step, by the midpoint rule: the normal force evaluated at the
    // step's middle (overlap `s - sdot dt/2`, rate `sdot`, the half-step rate) times the overlap
    // change (over the part `phi` of the step the bodies touched). With the clamp, spring energy released without pushing counts as dissipated too.
    let s_mid = s - half * sdot * dtl * phi;
    let elastic_mid = c.kn * s_mid;
    let fn_mid = (elastic_mid + c.cn * sdot).max(zero);
    let normal_dissipation = (fn_mid - elastic_mid) * sdot * dtl * phi;

    // The stored spring turned into the current tangent plane (a new contact starts at zero).
    let touching = state.touching;
    let mut fs = select3(touching, state.spring, Vec3s::splat(Vec3::ZERO));
    let fsn = fs.dot(n);
    let turns = and(touching, fsn.ne(zero));
    if any(turns) {
        let before = fs.norm2();
        let turned = fs - n.scale(fsn);
        // Length kept: scale by 1/sqrt(1 - x), x = fsn^2/|F_s|^2. The normal turns little in
        // a step: below x = 2^-53 the factor is 1 to the last bit (no scaling at all, the
        // usual case in a resting pile); below 1e-5 the series 1 + x/2 + 3x^2/8 is exact to
        // the last bit and spares a square root; at x >= 1 nothing is left to scale.
        let fsn2 = fsn * fsn;
        let large = and(turns, fsn2.ge(Lanes::splat(f64::EPSILON * 0.5) * before));
        fs = select3(turns, turned, fs);
        if any(large) {
            let x = fsn2 / before;
            let factor = select(x.lt(Lanes::splat(1e-5)), one + x * (half + Lanes::splat(0.375) * x), one / (one - x).sqrt());
            fs = select3(and(large, x.lt(one)), turned.scale(factor), fs);
        }
    }
    // A new contact sticks.
    let was_sliding = and(state.sliding, touching);
    let vt = vc - n.scale(sdot);
    let stored = fs;
    let ds = vt.scale(dtl * phi);
    fs = fs - ds.scale(c.ks);

    let f2 = fs.norm2();
    let cap = select(was_sliding, c.mu_d * fn_, c.mu_s * fn_);
    // A pure evaluation (dt = 0, after particles or walls changed) keeps the stick/slide state.
    let slides = if dt == 0.0 { mask(false) } else { f2.gt(cap * cap) };
    let mut friction_dissipation = zero;
    if any(slides) {
        let fd = c.mu_d * fn_;
        let slid = fs.scale(fd / f2.sqrt());
        // Work done on the spring over the step (trapezoid in its force) minus what it stores
        // more: zero while sticking (exactly), the Coulomb work `mu_d F_n |ds|` while sliding.
        let work = (stored.norm2() - slid.norm2()) / (Lanes::splat(2.0) * c.ks) - half * (stored + slid).dot(ds);
        friction_dissipation = select(slides, work, zero);
        fs = select3(slides, slid, fs);
    }
    state.sliding = if dt == 0.0 { was_sliding } else { slides };
    state.touching = mask(true);
    state.spring = fs;
    OutputLanes { force: fs - n.scale(fn_), normal_force: fn_, normal_dissipation, friction_dissipation, onset }
}

/// Ends a contact whose bodies separated: the spring is forgotten; returns its energy [J].
#[inline(always)]
pub fn separate(ks: f64, state: &mut TangentialState) -> f64 {
    let lost = state.spring.norm2() / (2.0 * ks);
    *state = TangentialState::default();
    lost
}
