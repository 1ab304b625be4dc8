//! The real LAMMPS deck (studies/lammps/in.repose) for a few hundred steps, where `lmp` is
//! installed: uq renders it from the repose-box scene and the table-1 means, LAMMPS fills the box
//! and starts to settle, the angle script measures what is there, uq reads it back.
//! Ignored unless asked for (`cargo test --test external_lammps -- --ignored`, which `.ci/run`
//! does where it could install LAMMPS); asked for without `lmp` on PATH, it fails.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use uq::model::command::CommandModel;
use uq::model::{Model, RunContext, RunInputs, Seeds, Status};
use uq::scene::angle::{fit_angle, study_angle, Disc};
use uq::stats::seed::{derive_seed, stream};

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(program).is_file()))
}

#[test]
#[ignore = "needs LAMMPS (lmp on PATH): cargo test --test external_lammps -- --ignored"]
fn lammps_deck_runs_a_few_hundred_steps() {
    assert!(on_path("lmp"), "lmp is not on PATH (apt-get install -y lammps)");
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/lammps/table2-parameters-lammps.toml");
    let doc: toml::Table = std::fs::read_to_string(&study).unwrap().parse().unwrap();
    let mut table = doc["command"].clone();
    // ~500 steps: the deck checks its rest rule every 0.0005 s (234 steps at dt = t_c/20) and
    // stops with not_settled at the first check past 300 steps.
    table["values"]["max_steps"] = toml::Value::Float(300.0);
    table["values"].as_table_mut().unwrap().insert("rest.check_interval".into(), toml::Value::Float(0.0005));
    table.as_table_mut().unwrap().insert("keep".into(), toml::Value::String("always".into()));
    let names: Vec<String> = ["pp.dynamic_friction_deg", "pp.restitution", "pp.static_friction_deg",
        "pw.dynamic_friction_deg", "pw.restitution", "pw.static_friction_deg"].map(String::from).to_vec();
    let values = [29.6, 0.809, 35.5, 16.5, 0.790, 27.2];
    let model = CommandModel::from_study(&table, &study, &names).expect("the shipped study builds");

    let results = tempdir();
    let cache = results.join("cache");
    let cancel = AtomicBool::new(false);
    let seeds = Seeds { run: derive_seed(2002, stream::RUN, 0), placement: derive_seed(2002, stream::PLACEMENT, 0) };
    let inputs = RunInputs { run_id: 0, names: &names, values: &values, seeds };
    let ctx = RunContext { deadline: None, cancel: &cancel, cache_dir: Some(&cache) };
    let out = model.evaluate(&inputs, &ctx);
    println!("{out:?}");
    assert_eq!(out.status, Status::NotSettled, "{}", out.message);
    let run_dir = results.join("command-runs/run-000000");
    let deck = std::fs::read_to_string(run_dir.join("in.repose")).unwrap();
    // The deck got uq's stiffness: pp K_n = pi r^2 E / (2 r) with r = 5 mm, E = 2e8 Pa.
    let line = deck.lines().find(|l| l.starts_with("pair_style")).unwrap();
    let kn: f64 = line.split_whitespace().nth(2).unwrap().parse().unwrap();
    assert!((kn / (std::f64::consts::PI * 0.005 * 2.0e8 / 2.0) - 1.0).abs() < 1e-15, "{line}");
    // Every particle was placed, none has left the closed box yet.
    assert_eq!(out.get("n_in_box"), Some(800.0));
    let steps = out.get("steps").unwrap();
    let chunk = (0.0005 / out.get("dt_s").unwrap()).ceil();
    assert_eq!(steps, 2.0 * chunk, "stopped at the first check past 300 steps");
    // The angle of a box still being filled exists (a heap is there) and is an angle.
    let angle = out.get("angle_deg").unwrap();
    assert!(angle > 0.0 && angle < 90.0, "{angle}");
    // The script measures as uq does: uq's own angle functions on the same final dump agree.
    let heap = read_dump(&run_dir.join("final.dump"));
    let uq_angle = study_angle(&heap).unwrap().angle_deg;
    assert!((angle - uq_angle).abs() < 1e-12, "script {angle} vs uq {uq_angle}");
    let uq_fit = fit_angle(&heap).map_or(f64::NAN, |f| f.angle_deg);
    let fit = out.get("angle_fit_deg").unwrap();
    assert!(fit.is_nan() && uq_fit.is_nan() || (fit - uq_fit).abs() < 1e-9, "script {fit} vs uq {uq_fit}");

    // The discharge part of the deck (lip, lifting gate, deletion below the floor) runs too: a
    // rest threshold nothing can miss ends the settling at the first check.
    let mut table = table.clone();
    let values = table["values"].as_table_mut().unwrap();
    values.insert("rest.ke_per_particle".into(), toml::Value::Float(1.0e9));
    values.insert("rest.hold".into(), toml::Value::Float(0.0005));
    values.insert("max_steps".into(), toml::Value::Float(600.0));
    let model = CommandModel::from_study(&table, &study, &names).unwrap();
    let out = model.evaluate(&inputs, &ctx);
    assert_eq!(out.status, Status::NotSettled, "{}", out.message);
    let log = std::fs::read_to_string(run_dir.join("log.lammps")).unwrap();
    // LAMMPS's own timing of each chunk, for the record (docs/external.md quotes it).
    for l in log.lines().filter(|l| l.starts_with("Loop time") || l.starts_with("Performance")) {
        println!("{l}");
    }
    assert!(log.contains("fix wlip all wall/gran/region") && log.contains("fix             evaporate"), "discharge reached");
    let _ = std::fs::remove_dir_all(&results);
}

/// Side-on discs of a LAMMPS custom dump (`id x y z radius`), heap only (x < floor end 0.202).
fn read_dump(path: &Path) -> Vec<Disc> {
    let text = std::fs::read_to_string(path).unwrap();
    let body = text.split("ITEM: ATOMS id x y z radius\n").nth(1).unwrap();
    body.lines()
        .map(|l| l.split_whitespace().map(|v| v.parse::<f64>().unwrap()).collect::<Vec<_>>())
        .map(|v| Disc { x: v[1], z: v[3], r: v[4] })
        .filter(|d| d.x < 0.202)
        .collect()
}

fn tempdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("uq-external-lammps-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
