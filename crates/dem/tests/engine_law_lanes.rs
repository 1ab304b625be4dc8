//! The contact law over lanes (`contact_law::evaluate_lanes`, what the force loops run) against
//! the law written contact by contact with its branches (the form the engine had before the
//! lanes; kept here as the second method): every output and every updated state bitwise equal,
//! for contacts that start, stick, slide, turn their spring and separate, evaluated four at a
//! time in shuffled company. Tolerance: none (`to_bits`): a lane must perform the scalar law's
//! operations in its order, and must not depend on the other lanes.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use uq_dem::Vec3;
use uq_dem::contact_history::TangentialState;
use uq_dem::contact_law::{LawCoefficients, LawLanes, LawOutput, SpringLanes, evaluate, evaluate_lanes};
use uq_dem::lanes::{Lanes, Vec3s};

/// The law as the engine evaluated it one contact at a time (commit 2ac4949).
#[inline(never)]
fn reference(n: Vec3, s: f64, vc: Vec3, approach: f64, dt: f64, c: &LawCoefficients, state: &mut TangentialState) -> LawOutput {
    let sdot = vc.dot(n);
    let elastic = c.kn * s;
    let fn_ = (elastic + c.cn * approach).max(0.0);
    // Fraction of the step the bodies touched (1 for a contact that already touched).
    // Only a contact born approaching has an onset within the step (a sphere sliding into an
    // edge may touch while not approaching: nothing to correct there).
    let born = !state.touching && dt > 0.0 && sdot > 0.0;
    let phi = if born { (s / (sdot * dt)).min(1.0) } else { 1.0 };
    // Net impulse of the step stays `phi dt F_damp + dt/2 F_elastic >= 0`: never a pull.
    let onset_impulse = if born { n * (-(phi - 0.5) * dt * (fn_ - elastic).max(0.0)) } else { Vec3::ZERO };

    // Work of the dashpot over the step, by the midpoint rule: the normal force evaluated at the
    // step's middle (overlap `s - sdot dt/2`, rate `sdot`, the half-step rate) times the overlap
    // change (over the part `phi` of the step the bodies touched). With the clamp, spring energy released without pushing counts as dissipated too.
    let s_mid = s - 0.5 * sdot * dt * phi;
    let elastic_mid = c.kn * s_mid;
    let fn_mid = (elastic_mid + c.cn * sdot).max(0.0);
    let normal_dissipation = (fn_mid - elastic_mid) * sdot * dt * phi;

    let mut fs = if state.touching {
        let mut fs = state.spring;
        let fsn = fs.dot(n);
        if fsn != 0.0 {
            let before = fs.norm2();
            fs -= n * fsn;
            // Length kept: scale by 1/sqrt(1 - x), x = fsn^2/|F_s|^2. The normal turns little in
            // a step: below x = 2^-53 the factor is 1 to the last bit (no division at all, the
            // usual case in a resting pile); below 1e-5 the series 1 + x/2 + 3x^2/8 is exact to
            // the last bit and spares a square root.
            let fsn2 = fsn * fsn;
            if fsn2 >= f64::EPSILON * 0.5 * before {
                let x = fsn2 / before;
                if x < 1e-5 {
                    fs *= 1.0 + x * (0.5 + 0.375 * x);
                } else if x < 1.0 {
                    fs *= 1.0 / (1.0 - x).sqrt();
                }
            }
        }
        fs
    } else {
        state.touching = true;
        state.sliding = false;
        Vec3::ZERO
    };
    let vt = vc - n * sdot;
    let stored = fs;
    let ds = vt * (dt * phi);
    fs -= ds * c.ks;

    let f2 = fs.norm2();
    let cap = if state.sliding { c.mu_d * fn_ } else { c.mu_s * fn_ };
    let mut friction_dissipation = 0.0;
    if dt == 0.0 {
        // A pure evaluation (after particles or walls changed) keeps the stick/slide state.
    } else if f2 > cap * cap {
        let fd = c.mu_d * fn_;
        fs *= fd / f2.sqrt();
        state.sliding = true;
        // Work done on the spring over the step (trapezoid in its force) minus what it stores
        // more: zero while sticking (exactly), the Coulomb work `mu_d F_n |ds|` while sliding.
        friction_dissipation = (stored.norm2() - fs.norm2()) / (2.0 * c.ks) - 0.5 * (stored + fs).dot(ds);
    } else {
        state.sliding = false;
    }
    state.spring = fs;
    LawOutput { force: fs - n * fn_, normal_force: fn_, normal_dissipation, friction_dissipation, onset_impulse }
}

/// One contact's inputs.
#[derive(Clone, Copy, Debug)]
struct Case {
    n: Vec3,
    s: f64,
    vc: Vec3,
    approach: f64,
    c: LawCoefficients,
    state: TangentialState,
}

fn unit(rng: &mut Pcg64) -> Vec3 {
    loop {
        let v = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        if v.norm2() > 1e-4 && v.norm2() <= 1.0 {
            return v * (1.0 / v.norm());
        }
    }
}

/// A contact in one of the law's regimes: new (approaching or not), sticking, sliding, with a
/// spring in the tangent plane, slightly or far out of it, or along the normal.
fn case(rng: &mut Pcg64) -> Case {
    let n = unit(rng);
    let kn = 10f64.powf(rng.random_range(4.0..7.0));
    let c = LawCoefficients { kn, cn: kn * rng.random_range(1e-5..1e-3), ks: kn * rng.random_range(0.2..1.0), mu_s: rng.random_range(0.2..0.8), mu_d: rng.random_range(0.1..0.6) };
    let s = if rng.random_bool(0.1) { 0.0 } else { rng.random_range(0.0..2e-5) };
    let speed = 10f64.powf(rng.random_range(-4.0..0.5));
    let vc = unit(rng) * speed;
    let approach = if rng.random_bool(0.5) { vc.dot(n) } else { rng.random_range(-0.5..0.5) };
    let tangent = {
        let t = unit(rng);
        let t = t - n * t.dot(n);
        if t.norm2() > 1e-12 { t * (1.0 / t.norm()) } else { Vec3::new(1.0, 0.0, 0.0) }
    };
    let size = kn * s * rng.random_range(0.0..1.0);
    let spring = match rng.random_range(0..5) {
        0 => tangent * size,
        1 => (tangent + n * 1e-9) * size,  // below the series' threshold
        2 => (tangent + n * 1e-3) * size,  // the series
        3 => (tangent + n * 0.7) * size,   // the square root
        _ => n * size,                     // along the normal: nothing left to scale
    };
    let state = match rng.random_range(0..4) {
        0 => TangentialState::default(),
        1 => TangentialState { spring, sliding: false, touching: true },
        2 => TangentialState { spring, sliding: true, touching: true },
        _ => TangentialState { spring: Vec3::ZERO, sliding: false, touching: true },
    };
    Case { n, s, vc, approach, c, state }
}

fn same(a: Vec3, b: Vec3) -> bool {
    a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits() && a.z.to_bits() == b.z.to_bits()
}

fn assert_same(what: &str, case: &Case, dt: f64, got: (LawOutput, TangentialState), want: (LawOutput, TangentialState)) {
    let (g, w) = (got.0, want.0);
    let ok = same(g.force, w.force)
        && g.normal_force.to_bits() == w.normal_force.to_bits()
        && g.normal_dissipation.to_bits() == w.normal_dissipation.to_bits()
        && g.friction_dissipation.to_bits() == w.friction_dissipation.to_bits()
        && g.onset_impulse == w.onset_impulse
        && same(got.1.spring, want.1.spring)
        && got.1.sliding == want.1.sliding
        && got.1.touching == want.1.touching;
    assert!(ok, "{what}, dt {dt}: {case:?}\n got {got:?}\nwant {want:?}");
}

#[test]
fn lanes_are_bitwise_the_contact_by_contact_law() {
    let mut rng = Pcg64::seed_from_u64(7);
    let cases: Vec<Case> = (0..4000).map(|_| case(&mut rng)).collect();
    let (mut slid, mut born, mut turned) = (0, 0, 0);
    for dt in [2.1e-6, 0.0] {
        for group in cases.chunks_exact(4) {
            let want: Vec<(LawOutput, TangentialState)> = group
                .iter()
                .map(|k| {
                    let mut st = k.state;
                    (reference(k.n, k.s, k.vc, k.approach, dt, &k.c, &mut st), st)
                })
                .collect();
            // The one-contact wrapper.
            for (k, w) in group.iter().zip(&want) {
                let mut st = k.state;
                let out = evaluate(k.n, k.s, k.vc, k.approach, dt, &k.c, &mut st);
                assert_same("one lane", k, dt, (out, st), *w);
            }
            // Four at once.
            let lanes = |f: &dyn Fn(&Case) -> f64| Lanes::<4>(std::array::from_fn(|l| f(&group[l])));
            let c = LawLanes { kn: lanes(&|k| k.c.kn), cn: lanes(&|k| k.c.cn), ks: lanes(&|k| k.c.ks), mu_s: lanes(&|k| k.c.mu_s), mu_d: lanes(&|k| k.c.mu_d) };
            let mut st = SpringLanes::<4>::from_fn(|l| group[l].state);
            let out = evaluate_lanes(Vec3s::from_fn(|l| group[l].n), lanes(&|k| k.s), Vec3s::from_fn(|l| group[l].vc), lanes(&|k| k.approach), dt, &c, &mut st);
            for l in 0..4 {
                let onset = out.onset.0[l];
                let got = LawOutput {
                    force: out.force.get(l),
                    normal_force: out.normal_force.0[l],
                    normal_dissipation: out.normal_dissipation.0[l],
                    friction_dissipation: out.friction_dissipation.0[l],
                    onset_impulse: if onset != 0.0 { group[l].n * onset } else { Vec3::ZERO },
                };
                assert_same("lane of four", &group[l], dt, (got, st.get(l)), want[l]);
                slid += (want[l].0.friction_dissipation != 0.0) as usize;
                born += (want[l].0.onset_impulse != Vec3::ZERO) as usize;
                turned += (group[l].state.touching && group[l].state.spring.dot(group[l].n) != 0.0) as usize;
            }
        }
    }
    // Every regime was met often (the counts are of the cases above, fixed by the seed).
    assert!(slid > 500 && born > 300 && turned > 1500, "slid {slid}, born {born}, turned {turned}");
}
