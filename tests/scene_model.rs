//! The repose box as a model, on a tiny scene (60 spheres): the stages end as docs/physics.md (Rest rule) says,
//! runs are bitwise reproducible, and a settled placement is reused exactly when (and only
//! when) the fill-stage inputs agree.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use uq::model::repose::ReposeModel;
use uq::model::{Model, RunContext, RunInputs, RunOutput, Seeds, Status};
use uq::scene::SceneConfig;
use uq::scene::stages::{self, Control, Quiet};

fn tiny() -> SceneConfig {
    SceneConfig::from_file(Path::new("tests/data/scene-tiny.toml")).unwrap()
}

fn run(model: &ReposeModel, inputs: &[(&str, f64)], seed: u64, cache: Option<&Path>) -> RunOutput {
    let names: Vec<String> = inputs.iter().map(|(n, _)| n.to_string()).collect();
    let values: Vec<f64> = inputs.iter().map(|(_, v)| *v).collect();
    let cancel = AtomicBool::new(false);
    let ri = RunInputs { run_id: 0, names: &names, values: &values, seeds: Seeds { run: 99, placement: seed } };
    model.evaluate(&ri, &RunContext { deadline: None, cancel: &cancel, cache_dir: cache })
}

/// The outputs that must not depend on how the run was computed (wall times and the reuse flag
/// may).
fn physics(o: &RunOutput) -> Vec<(String, u64)> {
    o.outputs
        .iter()
        .filter(|(n, _)| !n.starts_with("wall_") && n != "particle_steps_per_s" && n != "settle_reused")
        .map(|(n, v)| (n.clone(), v.to_bits()))
        .collect()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("uq-scene-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_run_ends_at_rest_with_a_heap_and_is_bitwise_reproducible() {
    let a = run(&ReposeModel::new(tiny()), &[], 3, None);
    assert_eq!(a.status, Status::Ok, "{}", a.message);
    let get = |n| a.get(n).unwrap();
    // Every particle is either in the box or was removed below the floor.
    assert_eq!(get("n_in_box") + get("n_removed"), 60.0);
    assert!(get("n_removed") > 0.0, "the gate opened and particles left");
    assert!(get("n_in_box") > 5.0, "a heap remains behind the lip");
    // At rest by the rule: mean translational energy per particle below the threshold.
    assert!(get("final_ke_j") / get("n_in_box") <= tiny().rest.ke_per_particle);
    assert!(get("sim_discharge_s") >= tiny().rest.hold && get("sim_discharge_s") < tiny().discharge.time_limit);
    // A heap of frictional spheres stands: the study's angle is well above a flat layer's
    // (a one-particle layer measures atan(r / 4 cm) ~ 7 deg) and below vertical.
    let angle = get("angle_deg");
    assert!(angle > 20.0 && angle < 70.0, "{angle}");
    assert!(get("max_overlap_ratio") < 0.05, "stiff contacts overlap little");
    assert!(get("dt_s") < get("dt_critical_s"));

    let b = run(&ReposeModel::new(tiny()), &[], 3, None);
    assert_eq!(physics(&a), physics(&b), "same seed and inputs give bitwise the same result");
}

#[test]
fn a_settled_placement_is_reused_exactly_when_the_fill_inputs_agree() {
    let dir = temp_dir("cache");
    let first = ReposeModel::new(tiny());
    let a = run(&first, &[("pp.restitution", 0.7)], 5, Some(&dir));
    assert_eq!(a.get("settle_reused"), Some(0.0));
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(files.len(), 1, "one settled placement on disk");

    // A new model (a new process, say) finds it on disk; the discharge is bitwise the same.
    let second = ReposeModel::new(tiny());
    let b = run(&second, &[("pp.restitution", 0.7)], 5, Some(&dir));
    assert_eq!(b.get("settle_reused"), Some(1.0));
    assert_eq!(physics(&a), physics(&b));
    assert!(b.get("wall_s").unwrap() < a.get("wall_s").unwrap(), "the reused run skips the settle");

    // Other discharge parameters at the same placement: reused from memory, a different heap.
    let c = run(&second, &[("pp.restitution", 0.9), ("pw.static_friction_deg", 20.0)], 5, None);
    assert_eq!(c.get("settle_reused"), Some(1.0));
    assert_ne!(physics(&a), physics(&c));
    assert_ne!(a.get("dt_s"), c.get("dt_s"), "each run's restitution sets its discharge's dt");
    assert_eq!(a.get("sim_settle_s"), c.get("sim_settle_s"), "the same settle");

    // A different fill-stage input, or seed, settles anew.
    for (inputs, seed) in [(vec![("fill.pp.restitution", 0.7)], 5), (vec![("pp.restitution", 0.7)], 6)] {
        let d = run(&second, &inputs, seed, Some(&dir));
        assert_eq!(d.get("settle_reused"), Some(0.0), "{inputs:?} seed {seed}");
    }
    // Settling with the run's own materials makes pp part of the fill key.
    let e = run(&second, &[("fill.use_run_materials", 1.0), ("pp.restitution", 0.75)], 5, None);
    assert_eq!(e.get("settle_reused"), Some(0.0));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_corrupt_or_foreign_cache_file_is_not_used() {
    let dir = temp_dir("foreign");
    let model = ReposeModel::new(tiny());
    let a = run(&model, &[], 8, Some(&dir));
    let file = std::fs::read_dir(&dir).unwrap().next().unwrap().unwrap().path();
    std::fs::write(&file, b"not a placement").unwrap();
    let b = run(&ReposeModel::new(tiny()), &[], 8, Some(&dir));
    assert_eq!(b.get("settle_reused"), Some(0.0), "a damaged file is settled anew");
    assert_eq!(physics(&a), physics(&b));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Frictionless spheres cannot hold a slope: almost everything flows out and what stays, behind
/// the lip, is a layer or two, never a crash or a blow-up. (On such a remnant the study's
/// highest-particle method measures where one particle lies, not a slope; the fit needs a slope
/// and reports none.)
#[test]
fn frictionless_particles_leave_almost_no_heap() {
    let zero = ["pp.dynamic_friction_deg", "pp.static_friction_deg", "pw.dynamic_friction_deg", "pw.static_friction_deg"]
        .map(|n| (n, 0.0));
    let o = run(&ReposeModel::new(tiny()), &zero, 3, None);
    assert!(matches!(o.status, Status::Ok | Status::NoHeap | Status::NotSettled), "{:?}: {}", o.status, o.message);
    let d = tiny().particles.diameter;
    assert!(o.get("n_in_box").unwrap() <= 20.0, "{:?} of 60 stay", o.get("n_in_box"));
    if o.status != Status::NoHeap {
        let top = o.get("top_z_m").unwrap();
        assert!(top < 2.0 * d, "at most two layers remain: highest centre at {top} m");
        let fit = o.get("angle_fit_deg").unwrap();
        assert!(fit.is_nan() || fit < 15.0, "{fit}");
    }
}

#[test]
fn bad_inputs_fail_with_the_field_named() {
    let o = run(&ReposeModel::new(tiny()), &[("pp.restitution", 1.5)], 1, None);
    assert_eq!(o.status, Status::Failed);
    assert!(o.message.contains("pp.restitution") && o.message.contains("(0, 1]"), "{}", o.message);
    assert!(o.get("angle_deg").unwrap().is_nan());

    // A dt above the critical step is refused with the limit stated.
    let mut s = tiny();
    s.set("time.dt", 1e-4).unwrap();
    let Err(e) = stages::run(&s, 1, &Control::default(), &mut Quiet) else { panic!("dt above the limit ran") };
    assert_eq!(e.field, "time.dt");
    assert!(e.message.contains("critical"), "{e}");

    let o = run(&ReposeModel::new(tiny()), &[("sleep.speed", -1.0)], 1, None);
    assert_eq!(o.status, Status::Failed);
    assert!(o.message.contains("sleep.speed") && o.message.contains("[0, 1000]"), "{}", o.message);
}

#[test]
fn a_cancelled_run_stops_with_timeout() {
    let cancel = AtomicBool::new(true);
    let o = stages::run(&tiny(), 1, &Control { deadline: None, cancel: Some(&cancel) }, &mut Quiet).unwrap();
    assert_eq!(o.status, Status::Timeout);
    assert_eq!(o.steps, 0, "stopped before any work");
}

/// Sleeping in the scene: a run with it rests with a heap, counts its sleeping particle-steps,
/// and gives bitwise the same discharge whether its fill was settled just now or read back
/// from the cache (the discharge starts with everyone awake either way). The fill's key has
/// sleeping in it only when it is on, so the fills of runs without it keep their cache files.
#[test]
fn a_run_that_sleeps_rests_and_is_the_same_from_a_cached_fill() {
    let dir = temp_dir("sleep");
    let on = [("sleep.speed", 0.01), ("sleep.distance", 5e-6)];
    let a = run(&ReposeModel::new(tiny()), &on, 7, Some(&dir));
    assert_eq!(a.status, Status::Ok, "{}", a.message);
    assert_eq!(a.get("settle_reused"), Some(0.0));
    let asleep = a.get("asleep_particle_steps").unwrap();
    assert!(asleep > 0.0 && asleep < a.get("particle_steps").unwrap(), "{asleep}");
    let b = run(&ReposeModel::new(tiny()), &on, 7, Some(&dir));
    assert_eq!(b.get("settle_reused"), Some(1.0));
    assert_eq!(physics(&a), physics(&b));

    // Off (the default): nothing sleeps, and its fill is another cache file than the sleeping one's.
    let c = run(&ReposeModel::new(tiny()), &[], 7, Some(&dir));
    assert_eq!(c.get("settle_reused"), Some(0.0));
    assert_eq!(c.get("asleep_particle_steps"), Some(0.0));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
    let key = |s: &SceneConfig| serde_json::to_value(stages::FillKey::new(s, 7)).unwrap();
    assert!(key(&tiny()).get("sleep").is_none(), "a fill without sleeping has the key it always had");
    let mut sleepy = tiny();
    sleepy.set("sleep.speed", 0.01).unwrap();
    assert!(key(&sleepy).get("sleep").is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}
