//! `uq sim` end to end on the tiny scene: the report, the JSON fields, the snapshot series, the
//! picture; and bad input refused with exit code 2 before anything is written.

use std::path::PathBuf;
use std::process::Command;

fn uq() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uq"))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("uq-scene-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn sim_reports_json_snapshots_and_picture() {
    let dir = temp_dir("run");
    let (vtk, svg) = (dir.join("vtk"), dir.join("heap.svg"));
    let out = uq()
        .args(["sim", "tests/data/scene-tiny.toml", "--seed", "2", "--json", "--set", "pw.restitution=0.7"])
        .args(["--vtk-every", "0.25", "--vtk"])
        .arg(&vtk)
        .arg("--picture")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for field in [
        "status", "angle_deg", "angle_fit_deg", "n_in_box", "n_removed", "sim_time_s", "steps", "dt_s", "dt_critical_s", "wall_s",
        "particle_steps_per_s",
    ] {
        assert!(json.get(field).is_some(), "{field} missing from {json}");
    }
    assert_eq!(json["status"], "ok");
    assert_eq!(json["seed"], 2);
    assert_eq!(json["n_in_box"].as_f64().unwrap() + json["n_removed"].as_f64().unwrap(), 60.0);

    // One snapshot per 0.25 s of simulated time, in each stage; every file the series lists exists.
    let pvd = std::fs::read_to_string(vtk.join("particles.pvd")).unwrap();
    let files: Vec<&str> = pvd.split("file=\"").skip(1).map(|s| s.split('"').next().unwrap()).collect();
    let sim = json["sim_time_s"].as_f64().unwrap();
    assert!(files.len() as f64 >= sim / 0.25, "{} snapshots for {sim} s", files.len());
    for f in &files {
        let text = std::fs::read_to_string(vtk.join(f)).unwrap();
        assert!(text.contains("Name=\"radius\"") && text.contains("Name=\"velocity\"") && text.contains("Name=\"id\""));
    }
    assert!(vtk.join("walls.pvd").exists());

    let picture = std::fs::read_to_string(&svg).unwrap();
    let angle = json["angle_deg"].as_f64().unwrap();
    assert!(picture.contains(&format!("{angle:.1}°")), "the picture carries the measured angle");
    assert_eq!(picture.matches("<circle").count() as f64, json["n_in_box"].as_f64().unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_naming_the_field_and_writes_nothing() {
    let dir = temp_dir("bad");
    let svg = dir.join("never.svg");
    let cases: [(&[&str], &str); 4] = [
        (&["--set", "pp.restitution=1.5"], "pp.restitution: 1.5 is outside the allowed range (0, 1]"),
        (&["--set", "box.lip_heigth=0.001"], "did you mean `box.lip_height`"),
        (&["--set", "particles.count=many"], "particles.count: `many` is not a non-negative integer"),
        (&["--set", "time.dt=1e-4"], "time.dt"),
    ];
    for (extra, expected) in cases {
        let out = uq().args(["sim", "tests/data/scene-tiny.toml", "--picture"]).arg(&svg).args(extra).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(expected), "{extra:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    }
    // A wrong picture extension is refused before the run.
    let out = uq().args(["sim", "tests/data/scene-tiny.toml", "--picture", "heap.gif"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--picture"));
    // An unknown field in the file: the file, the line and the field.
    let text = std::fs::read_to_string("tests/data/scene-tiny.toml").unwrap().replace("hold = 0.1", "hodl = 0.1");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, text).unwrap();
    let out = uq().arg("sim").arg(&bad).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.toml") && err.contains("line ") && err.contains("hodl"), "{err}");
    assert!(!svg.exists(), "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}

