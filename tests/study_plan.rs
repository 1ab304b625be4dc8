//! The plan: design points become input values through each distribution's quantile, the
//! `dynamic <= static` policy is applied and counted, replicates are nested, and seeds depend only
//! on the study seed and the run's index.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use uq::study::{Plan, Study};

/// A study file placed in `studies/` (so `scenes/repose-box.toml` resolves); not written.
fn study(text: &str) -> Study {
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/test-study.toml");
    Study::parse(text, &path).unwrap_or_else(|e| panic!("{e}"))
}

fn plan(text: &str) -> Plan {
    Plan::new(&study(text)).unwrap_or_else(|e| panic!("{e}"))
}

fn column(p: &Plan, name: &str) -> Vec<f64> {
    let j = p.input_names.iter().position(|n| n == name).unwrap();
    p.runs.iter().map(|r| r.values[j]).collect()
}

const TABLE1: &str = r#"
[inputs.pp]
restitution          = { dist = "truncated_normal", mean = 0.809, sd = 0.0115, k = 3.0 }
static_friction_deg  = { dist = "truncated_normal", mean = 35.5,  sd = 3.82,   k = 3.0 }
dynamic_friction_deg = { dist = "truncated_normal", mean = 29.6,  sd = 2.42,   k = 3.0 }
[inputs.pw]
restitution          = { dist = "truncated_normal", mean = 0.790, sd = 0.0280, k = 3.0 }
static_friction_deg  = { dist = "truncated_normal", mean = 27.2,  sd = 4.26,   k = 3.0 }
dynamic_friction_deg = { dist = "truncated_normal", mean = 16.5,  sd = 7.35,   k = 3.0 }
"#;

fn dem(design: &str, policy: &str) -> String {
    format!(
        "name = \"t\"\nmodel = \"repose-box\"\nscene = \"scenes/repose-box.toml\"\nseed = 5\ndynamic_exceeds_static = \"{policy}\"\n[design]\n{design}\n{TABLE1}"
    )
}

#[test]
fn same_study_same_plan_and_seeds_follow_the_run_index() {
    let text = "name = \"t\"\nmodel = \"ishigami\"\nseed = 9\n[design]\nkind = \"mc\"\nn = 16\n[inputs]\nx1 = { dist = \"uniform\", low = 0.0, high = 1.0 }\n";
    assert_eq!(plan(text), plan(text));
    let other = plan(&text.replace("seed = 9", "seed = 10"));
    assert_ne!(column(&plan(text), "x1"), column(&other, "x1"));
    // A run's seeds are a function of the study seed and its index only: a bigger study keeps them.
    let small = plan(&text.replace("n = 16", "n = 8"));
    for (a, b) in small.runs.iter().zip(&plan(text).runs) {
        assert_eq!(a.seeds.run, b.seeds.run);
    }
    let seeds: HashSet<u64> = plan(text).runs.iter().map(|r| r.seeds.run).collect();
    assert_eq!(seeds.len(), 16);
}

/// The truncated mean by Simpson's rule on the normal density, a second method beside the
/// analytic formula the plan reports.
fn truncated_mean(mean: f64, sd: f64, lo: f64, hi: f64) -> f64 {
    let pdf = |x: f64| (-0.5 * ((x - mean) / sd).powi(2)).exp();
    let n = 20_000;
    let h = (hi - lo) / n as f64;
    let (mut z, mut m) = (0.0, 0.0);
    for i in 0..=n {
        let x = lo + i as f64 * h;
        let w = if i == 0 || i == n { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 };
        z += w * pdf(x);
        m += w * x * pdf(x);
    }
    m / z
}

#[test]
fn truncated_normals_stay_in_bounds_and_report_their_own_mean() {
    let p = plan(&dem("kind = \"lhs\"\nn = 4000", "clamp"));
    // pw.dynamic_friction_deg: 16.5 +/- 3 * 7.35 is cut at 0 degrees, which raises the mean.
    let note = p.inputs.iter().find(|n| n.name == "pw.dynamic_friction_deg").unwrap();
    let exact = truncated_mean(16.5, 7.35, 0.0, 16.5 + 3.0 * 7.35);
    assert!((note.mean - exact).abs() < 1e-6, "{} vs {exact}", note.mean);
    assert!(note.mean - 16.5 > 0.15, "truncation at 0 shifts the mean up: {}", note.mean);
    let r = column(&p, "pp.restitution");
    assert!(r.iter().all(|&e| (0.809 - 3.0 * 0.0115..=0.809 + 3.0 * 0.0115).contains(&e)));
    // LHS strata make the sample mean of a smooth quantile accurate to far below sd / sqrt(n).
    let m = r.iter().sum::<f64>() / r.len() as f64;
    assert!((m - 0.809).abs() < 1e-4, "{m}");
}

#[test]
fn clamp_and_resample_enforce_dynamic_le_static_and_count_what_they_touched() {
    let clamp = plan(&dem("kind = \"mc\"\nn = 400", "clamp"));
    let resample = plan(&dem("kind = \"mc\"\nn = 400", "resample"));
    for p in [&clamp, &resample] {
        for c in ["pp", "pw"] {
            let s = column(p, &format!("{c}.static_friction_deg"));
            let d = column(p, &format!("{c}.dynamic_friction_deg"));
            assert!(s.iter().zip(&d).all(|(s, d)| d <= s), "{c}");
        }
    }
    for c in ["pp", "pw"] {
        let s = column(&clamp, &format!("{c}.static_friction_deg"));
        let d = column(&clamp, &format!("{c}.dynamic_friction_deg"));
        // A clamped sample is exactly on the diagonal; a continuous draw never is.
        let on_diagonal = s.iter().zip(&d).filter(|(s, d)| s == d).count() as u64;
        let note = clamp.friction.iter().find(|f| f.contact == c).unwrap();
        assert_eq!(note.touched, on_diagonal, "{c}");
        assert_eq!(note.samples, 400);
    }
    // pw overlaps a lot (static 27.2 +/- 4.26 against dynamic 16.5 +/- 7.35): about 10 %.
    let pw = clamp.friction.iter().find(|f| f.contact == "pw").unwrap().touched;
    assert!((15..=80).contains(&pw), "{pw}");
    // Both policies start from the same design: every untouched sample is the same in both.
    let touched: HashSet<usize> = (0..400)
        .filter(|&i| clamp.runs[i].values != resample.runs[i].values)
        .collect();
    let total: u64 = clamp.friction.iter().map(|f| f.touched).sum();
    assert!(touched.len() as u64 <= total && !touched.is_empty());
}

#[test]
fn saltelli_rows_are_labelled_and_ab_rows_mix_a_and_b() {
    let text = "name = \"s\"\nmodel = \"ishigami\"\nseed = 3\n[design]\nkind = \"saltelli\"\nn = 64\nreplicates = 2\n[inputs]\nx1 = { dist = \"uniform\", low = -3.0, high = 3.0 }\nx2 = { dist = \"uniform\", low = -3.0, high = 3.0 }\nx3 = { dist = \"uniform\", low = -3.0, high = 3.0 }\na = 7.0\n";
    let p = plan(text);
    assert_eq!(p.runs.len(), 64 * 5 * 2);
    let names = ["x1", "x2", "x3"];
    let idx = |n: &str| p.input_names.iter().position(|m| m == n).unwrap();
    for j in 0..64u64 {
        let rows: Vec<_> = p.runs.iter().filter(|r| r.sample == j && r.replicate == 0).collect();
        let blocks: Vec<&str> = rows.iter().map(|r| r.block.as_str()).collect();
        assert_eq!(blocks, ["A", "B", "AB:x1", "AB:x2", "AB:x3"]);
        let (a, b) = (&rows[0].values, &rows[1].values);
        for (k, name) in names.iter().enumerate() {
            let ab = &rows[2 + k].values;
            for other in names {
                let expect = if other == *name { b[idx(other)] } else { a[idx(other)] };
                assert_eq!(ab[idx(other)], expect, "sample {j} AB:{name} column {other}");
            }
            assert_eq!(ab[idx("a")], 7.0);
        }
        // The rows of one sample and replicate share their placement; replicates do not.
        let placements: HashSet<u64> = rows.iter().map(|r| r.seeds.placement).collect();
        assert_eq!(placements.len(), 1);
        let other = p.runs.iter().find(|r| r.sample == j && r.replicate == 1).unwrap();
        assert_ne!(other.seeds.placement, rows[0].seeds.placement);
    }
}

#[test]
fn placements_nested_or_shared() {
    let base = "name = \"r\"\nmodel = \"noop\"\nseed = 4\n[design]\nkind = \"lhs\"\nn = 10\nreplicates = 5\n[inputs]\nx1 = { dist = \"uniform\", low = 0.0, high = 1.0 }\n";
    let nested = plan(base);
    assert_eq!(nested.runs.len(), 50);
    let distinct: HashSet<u64> = nested.runs.iter().map(|r| r.seeds.placement).collect();
    assert_eq!(distinct.len(), 50, "nested: every (sample, replicate) has its own placement");
    for r in &nested.runs {
        // Replicates repeat their sample's parameters exactly.
        let first = nested.runs.iter().find(|q| q.sample == r.sample).unwrap();
        assert_eq!(r.values, first.values);
    }
    let shared = plan(&base.replace("replicates = 5", "replicates = 5\nplacement = \"shared\""));
    let distinct: HashSet<u64> = shared.runs.iter().map(|r| r.seeds.placement).collect();
    assert_eq!(distinct.len(), 5, "shared: replicate r is the same placement for every sample");
    let one = plan(&base.replace("replicates = 5", "placement = \"shared\""));
    assert_eq!(one.runs.iter().map(|r| r.seeds.placement).collect::<HashSet<_>>().len(), 1);
}

#[test]
fn a_grid_takes_listed_values_as_its_levels() {
    let text = "name = \"g\"\nmodel = \"noop\"\nseed = 4\n[design]\nkind = \"grid\"\nlevels = 4\n[inputs]\nx1 = { dist = \"values\", values = [0.5, 1.0, 2.0] }\nx2 = { dist = \"uniform\", low = 0.0, high = 1.0 }\nx3 = 7.0\n";
    let p = plan(text);
    assert_eq!(p.runs.len(), 12);
    let x1: HashSet<u64> = column(&p, "x1").iter().map(|x| x.to_bits()).collect();
    assert_eq!(x1, [0.5f64, 1.0, 2.0].iter().map(|x| x.to_bits()).collect());
    // A uniform on a 4-level grid sits at the cell midpoints.
    let mut x2: Vec<f64> = column(&p, "x2");
    x2.sort_by(f64::total_cmp);
    x2.dedup();
    assert_eq!(x2, [0.125, 0.375, 0.625, 0.875]);
    assert!(column(&p, "x3").iter().all(|&x| x == 7.0));
}

/// Every study shipped at the top of `studies/` parses and plans: a broken shipped study is found
/// here, not by the user who runs it. The rolling calibration's levels share their placements
/// (each placement settles once for all levels, and the levels are compared pairwise).
#[test]
fn every_shipped_study_plans_and_every_calibration_file_parses() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let mut planned = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        // A calibration file (`uq calibrate`) is not a study: it must parse as what it is.
        if text.parse::<toml::Table>().unwrap().contains_key("calibrate") {
            uq::calibrate::spec::CalibrationSpec::parse(&text, &path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            continue;
        }
        let s = Study::parse(&text, &path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let p = Plan::new(&s).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!p.runs.is_empty(), "{}: no runs", path.display());
        planned.push((path.file_stem().unwrap().to_string_lossy().into_owned(), p));
    }
    assert!(planned.len() >= 15, "only {} studies found in {}", planned.len(), dir.display());
    let (_, cal) = planned.iter().find(|(n, _)| n == "rolling-calibration").expect("the rolling calibration ships");
    let level = |r: &uq::study::PlannedRun| r.values[cal.input_names.iter().position(|n| n == "pp.rolling_friction").unwrap()];
    let placements_at = |mu: f64| cal.runs.iter().filter(|r| level(r) == mu).map(|r| r.seeds.placement).collect::<HashSet<_>>();
    let first = placements_at(0.0);
    assert_eq!(first.len(), 8);
    for mu in [0.025, 0.05, 0.075, 0.1] {
        assert_eq!(placements_at(mu), first, "level {mu} has its own placements");
    }
}

/// `same_as` ties an input to another one of the same run: the pair is one dimension of the
/// design (a 3-level grid over the source gives 3 samples, not 9), the tied column equals the
/// source's in every run, and the tied input takes the source's distribution in the plan's notes.
#[test]
fn a_tied_input_takes_its_sources_value_in_every_run() {
    let text = "name = \"t\"\nmodel = \"repose-box\"\nscene = \"scenes/repose-box.toml\"\nseed = 3\n[design]\nkind = \"grid\"\nreplicates = 2\n\
[inputs.pp]\nrolling_friction = { dist = \"values\", values = [0.0, 0.01, 0.05] }\n\
[inputs.pw]\nrolling_friction = { dist = \"same_as\", input = \"pp.rolling_friction\" }\n";
    let p = plan(text);
    assert_eq!(p.n_samples, 3);
    assert_eq!(p.runs.len(), 6);
    let (pp, pw) = (column(&p, "pp.rolling_friction"), column(&p, "pw.rolling_friction"));
    assert_eq!(pp, pw);
    let mut levels = pp.clone();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    assert_eq!(levels, [0.0, 0.01, 0.05]);
    let note = p.inputs.iter().find(|n| n.name == "pw.rolling_friction").unwrap();
    let source = p.inputs.iter().find(|n| n.name == "pp.rolling_friction").unwrap();
    assert_eq!((note.mean, note.sd, note.planned_min, note.planned_max), (source.mean, source.sd, 0.0, 0.05));
    assert_eq!(study(text).varied().map(|i| i.name.as_str()).collect::<Vec<_>>(), ["pp.rolling_friction"]);

    // Tied to a drawn input, it follows every draw, after the friction rule: pw's dynamic angle
    // tied to pp's static one is refused where pw's static angle is lower (dynamic <= static).
    let lhs = "name = \"t\"\nmodel = \"repose-box\"\nscene = \"scenes/repose-box.toml\"\nseed = 3\n[design]\nkind = \"lhs\"\nn = 32\n\
[inputs.pp]\nrestitution = { dist = \"uniform\", low = 0.5, high = 0.9 }\n\
[inputs.pw]\nrestitution = { dist = \"same_as\", input = \"pp.restitution\" }\n";
    let p = plan(lhs);
    assert_eq!(column(&p, "pp.restitution"), column(&p, "pw.restitution"));
    assert_eq!(column(&p, "pp.restitution").iter().map(|x| x.to_bits()).collect::<HashSet<_>>().len(), 32);
    let broken = "name = \"t\"\nmodel = \"repose-box\"\nscene = \"scenes/repose-box.toml\"\nseed = 3\n[design]\nkind = \"lhs\"\nn = 8\n\
[inputs.pp]\nstatic_friction_deg = { dist = \"uniform\", low = 30.0, high = 40.0 }\n\
[inputs.pw]\nstatic_friction_deg = 20.0\ndynamic_friction_deg = { dist = \"same_as\", input = \"pp.static_friction_deg\" }\n";
    let e = Plan::new(&study(broken)).unwrap_err();
    assert_eq!(e.field, "inputs.pw.dynamic_friction_deg");
    assert!(e.message.contains("through same_as") && e.message.contains("dynamic <= static"), "{}", e.message);
}

#[test]
fn given_points_take_their_samples_values_and_the_design_varies_the_rest() {
    let p = plan(
        "name = \"g\"\nmodel = \"noop\"\nseed = 4\n[design]\nkind = \"lhs\"\nn = 4\nreplicates = 2\n[inputs]\nx1 = { dist = \"points\", values = [0.5, -1.0, 2.0, 0.25] }\nx2 = { dist = \"uniform\", low = 0.0, high = 1.0 }\n",
    );
    // Sample i keeps x1 = values[i] in both of its replicates.
    assert_eq!(column(&p, "x1"), vec![0.5, 0.5, -1.0, -1.0, 2.0, 2.0, 0.25, 0.25]);
    // x2 alone is the Latin hypercube: one sample in each quarter of [0, 1).
    let mut quarters: Vec<usize> = column(&p, "x2").iter().step_by(2).map(|x| (x * 4.0) as usize).collect();
    quarters.sort();
    assert_eq!(quarters, vec![0, 1, 2, 3]);
    // One value per sample, no more and no fewer; and not in a grid.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/test-study.toml");
    let e = Study::parse("name = \"g\"\nmodel = \"noop\"\nseed = 4\n[design]\nkind = \"lhs\"\nn = 3\n[inputs]\nx1 = { dist = \"points\", values = [0.5, 1.0] }\n", &path).unwrap_err();
    assert_eq!(e.field, "inputs.x1.values");
    let e = Study::parse("name = \"g\"\nmodel = \"noop\"\nseed = 4\n[design]\nkind = \"grid\"\nlevels = 2\n[inputs]\nx1 = { dist = \"points\", values = [0.5, 1.0] }\n", &path).unwrap_err();
    assert_eq!(e.field, "inputs.x1");
}

#[test]
fn an_input_carries_its_kind_of_uncertainty_into_the_plan() {
    let text = "name = \"t\"\nmodel = \"ishigami\"\nseed = 9\n[design]\nkind = \"lhs\"\nn = 4\nreplicates = 2\n[inputs]\nx1 = { dist = \"uniform\", low = 0.0, high = 1.0, kind = \"varies\" }\nx2 = { dist = \"uniform\", low = 0.0, high = 1.0 }\nx3 = { dist = \"same_as\", input = \"x1\" }\n";
    let p = plan(text);
    let kind = |name: &str| p.inputs.iter().find(|i| i.name == name).unwrap().kind;
    use uq::study::inputs::Kind;
    // the default is fixed_unknown; a tied input takes its source's kind
    assert_eq!((kind("x1"), kind("x2"), kind("x3")), (Kind::Varies, Kind::FixedUnknown, Kind::Varies));
    // the kind says what the uncertainty is, not how it is drawn: the values are the same
    let unnamed = plan(&text.replace(", kind = \"varies\"", ""));
    assert_eq!(column(&p, "x1"), column(&unnamed, "x1"));
    // written into the manifest only where it is not the default, so plans of studies that
    // name no kind keep their manifests byte for byte
    let notes = serde_json::to_value(&p.inputs).unwrap();
    assert_eq!(notes[0]["kind"], "varies");
    assert!(notes[1].get("kind").is_none(), "{}", notes[1]);
    assert!(serde_json::to_value(&unnamed.inputs).unwrap().as_array().unwrap().iter().all(|n| n.get("kind").is_none()));
}
