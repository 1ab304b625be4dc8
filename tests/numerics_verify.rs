//! Numerical V&V: the binary collision's error-against-cost ladder, the largest stable
//! step of a settled pile, and the shipped sweep studies.

mod scene_support;
use uq::scene::stages::{Control, Quiet, SettleEnd, settle};
use uq::verify::{convergence, dense};

#[test]
fn restitution_converges_at_second_order_and_the_gci_covers_the_true_error() {
    let records = convergence::all();
    assert_eq!(records.len(), 2 * (convergence::LADDER.len() + 1));
    for r in &records {
        assert!(r.passed, "{}: measured {} (rel error {:.3e}, tolerance {:.1e}) {}", r.name, r.measured, r.rel_error, r.tolerance, r.detail);
    }
    // The error falls by about 4 per halving of dt (second order) from t_c/20 down.
    for label in ["sphere-sphere", "sphere-wall"] {
        let errors: Vec<f64> = records.iter().filter(|r| r.name.contains(label) && r.name.contains("dt=")).map(|r| r.rel_error).collect();
        for w in errors[2..].windows(2) {
            let ratio = w[0] / w[1];
            assert!(ratio > 2.5 && ratio < 6.0, "{label}: error ratio {ratio} per halving of dt ({errors:?})");
        }
    }
}

fn tiny_settled(restitution: f64) -> uq::dem::World {
    let s = scene_support::tiny_scene(&[("fill.pp.restitution", restitution), ("fill.pw.restitution", restitution)]).unwrap();
    match settle(&s, 3, &Control::default(), &mut Quiet).unwrap() {
        SettleEnd::Settled(st) => st.world,
        SettleEnd::Failed(o) => panic!("did not settle: {:?} {}", o.status, o.message),
    }
}

#[test]
fn a_settled_pile_is_stable_below_the_single_contact_bound_only() {
    // 40 spheres, ~4 contacts each: the pile's limit lies below the single-contact bound (its
    // fastest mode is stiffer than one contact), and above the engine's automatic step. A sphere
    // pressed by k contacts sees k times one contact's stiffness and damping, so the
    // damped-oscillator limit becomes 2 (sqrt(1 + k zeta^2) - sqrt(k) zeta) / (sqrt(k) w0): for
    // the lightly damped e = 0.809 about 0.47 of the single-contact bound at k = 4 (measured 0.63:
    // the estimate is a bound), for the overdamped e = 0.05 (zeta = 1.95) 0.26 at k = 4 and 0.17 at
    // k = 6 (measured 0.24). The brackets hold those with room for the settled pile's details;
    // the bisection is 5 % wide.
    for (e, lo, hi) in [(0.809, 0.45, 0.8), (0.05, 0.15, 0.45)] {
        let w = tiny_settled(e);
        let r = dense::largest_stable_dt(&w, 3000, 0.05);
        let ratio = r.dt_stable / r.dt_single_contact;
        assert!(ratio > lo && ratio < hi, "e = {e}: largest stable dt {:.3e} = {ratio:.3} x the single-contact bound", r.dt_stable);
        assert!(r.dt_stable > r.dt_default, "e = {e}: the default step must be stable");
        assert!(r.dt_unstable / r.dt_stable <= 1.05 + 1e-12);
    }
}

#[test]
fn a_restored_state_with_the_same_dt_is_bitwise_the_same_world() {
    let w = tiny_settled(0.809);
    let (mut a, mut b) = (w.clone(), dense::with_dt(&w, w.dt()));
    a.step_n(200).unwrap();
    b.step_n(200).unwrap();
    assert_eq!(a.positions(), b.positions());
    assert_eq!(a.velocities(), b.velocities());
}

#[test]
fn the_shipped_sweeps_plan_to_grids_of_nested_replicates() {
    let root = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("uq-tests").join("numerics-studies");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let studies = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    for (name, runs, levels) in [
        ("numerics-dt", 48, 3),
        ("numerics-stiffness", 48, 3),
        ("numerics-rest", 80, 4),
        ("numerics-dt-quick", 8, 4),
        ("numerics-stiffness-quick", 6, 3),
        ("numerics-rest-quick", 6, 3),
    ] {
        let out = root.join(name);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_uq"))
            .args(["plan", studies.join(format!("{name}.toml")).to_str().unwrap(), "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let m: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
        assert_eq!(m["n_runs"], runs, "{name}");
        assert_eq!(m["design"]["kind"], "grid", "{name}");
        assert_eq!(m["design"]["placement"], "nested", "{name}");
        let varied: Vec<&serde_json::Value> = m["inputs"].as_array().unwrap().iter().filter(|i| i["dist"]["dist"] == "values").collect();
        assert_eq!(varied.len(), 1, "{name}: one swept input");
        assert_eq!(varied[0]["dist"]["values"].as_array().unwrap().len(), levels, "{name}");
    }
}
