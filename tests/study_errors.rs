//! Bad study files: each refused by `uq plan` with its own one-line message naming the file,
//! the field (and its line) and what is allowed, exit code 2, and nothing written.

mod runner_support;
use runner_support::*;
use std::path::Path;

const GOOD: &str = r#"
name = "good"
model = "ishigami"
seed = 1

[design]
kind = "mc"
n = 8

[inputs]
x1 = { dist = "uniform", low = -3.0, high = 3.0 }
x2 = { dist = "uniform", low = -3.0, high = 3.0 }
x3 = { dist = "uniform", low = -3.0, high = 3.0 }
"#;

fn scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/repose-box.toml").display().to_string()
}

/// A repose-box study with `inputs` as its inputs table body.
fn repose(inputs: &str) -> String {
    format!(
        "name = \"dem\"\nmodel = \"repose-box\"\nscene = {:?}\nseed = 1\n\n[design]\nkind = \"mc\"\nn = 4\n\n[inputs]\n{inputs}\n",
        scene()
    )
}

/// Plans `text` in a fresh folder; asserts exit code 2, one line on stderr naming the file and
/// containing every `expected` piece, and no results folder. Returns the message.
fn refused(test: &str, text: &str, expected: &[&str]) -> String {
    let root = scratch(test);
    write(&root, "study.toml", text);
    let out = uq(&root, &["plan", "study.toml"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{test}: exit code; stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{test}: one line: {err}");
    assert!(err.starts_with("error: study.toml: "), "{test}: names the file: {err}");
    for piece in expected {
        assert!(err.contains(piece), "{test}: {piece:?} missing from: {err}");
    }
    assert!(!root.join("results").exists(), "{test}: nothing may be written");
    err
}

#[test]
fn the_good_study_plans() {
    let root = scratch("errors-good");
    write(&root, "study.toml", GOOD);
    uq_ok(&root, &["plan", "study.toml"]);
    assert!(root.join("results/good/plan.parquet").is_file());
}

#[test]
fn toml_syntax_error_names_its_line() {
    let text = GOOD.replace("high = 3.0 }\nx2", "high = 3.0\nx2");
    refused("errors-syntax", &text, &["TOML syntax error at line 12"]);
}

#[test]
fn unknown_input_suggests_the_nearest() {
    let text = GOOD.replace("x3 = {", "xx3 = {");
    refused("errors-unknown-input", &text, &["inputs.xx3", "did you mean x3?", "(line 13)"]);
}

#[test]
fn unknown_field_names_the_allowed_ones() {
    let text = GOOD.replace("n = 8", "n = 8\nsamples = 8");
    refused("errors-unknown-field", &text, &["unknown field `samples`", "kind", "replicates", "line 9"]);
}

#[test]
fn negative_sd_is_refused() {
    let text = GOOD.replace(r#"x2 = { dist = "uniform", low = -3.0, high = 3.0 }"#, r#"x2 = { dist = "normal", mean = 0.0, sd = -0.5 }"#);
    refused("errors-negative-sd", &text, &["inputs.x2.sd", "-0.5", "(0, inf)", "(line 12)"]);
}

#[test]
fn a_kind_of_uncertainty_is_one_of_two_and_only_for_a_drawn_input() {
    let text = GOOD.replace(r#"x2 = { dist = "uniform", low = -3.0, high = 3.0 }"#, r#"x2 = { dist = "uniform", low = -3.0, high = 3.0, kind = "aleatory" }"#);
    refused("errors-kind-unknown", &text, &["inputs.x2.kind", "\"aleatory\"", "\"fixed_unknown\"", "\"varies\"", "(line 12)"]);
    let text = GOOD.replace(r#"x3 = { dist = "uniform", low = -3.0, high = 3.0 }"#, r#"x3 = { dist = "fixed", value = 1.0, kind = "varies" }"#);
    refused("errors-kind-fixed", &text, &["inputs.x3.kind", "a fixed input is known"]);
}

#[test]
fn empty_truncation_is_refused() {
    let text = GOOD.replace(
        r#"x1 = { dist = "uniform", low = -3.0, high = 3.0 }"#,
        r#"x1 = { dist = "truncated_normal", mean = 0.0, sd = 1.0, k = 3.0, low = 5.0 }"#,
    );
    refused("errors-empty-truncation", &text, &["inputs.x1", "empty truncation"]);
}

#[test]
fn a_mean_outside_the_physical_range_is_refused_not_cut() {
    let text = repose("pp.static_friction_deg = { dist = \"truncated_normal\", mean = 95.0, sd = 3.82, k = 3.0 }");
    refused("errors-mean-outside", &text, &["inputs.pp.static_friction_deg.mean", "95", "[0, 90)"]);
}

#[test]
fn a_tie_to_an_unknown_input_or_out_of_range_is_refused() {
    refused(
        "errors-tie-unknown",
        &repose("pp.rolling_friction = 0.01\npw.rolling_friction = { dist = \"same_as\", input = \"pp.rolling_fiction\" }"),
        &["inputs.pw.rolling_friction.input", "\"pp.rolling_fiction\" is not an input of this study", "did you mean pp.rolling_friction?"],
    );
    // A tie to a tie: its source must be fixed or drawn.
    refused(
        "errors-tie-chain",
        &repose(
            "pp.rolling_friction = 0.01\npw.rolling_friction = { dist = \"same_as\", input = \"pp.rolling_friction\" }\n\
             pp.rolling_damping = { dist = \"same_as\", input = \"pw.rolling_friction\" }",
        ),
        &["inputs.pp.rolling_damping.input", "same_as names one of: pp.rolling_friction"],
    );
    // pw's restitution must stay in (0, 1]; a source reaching 1.5 cannot be copied into it.
    refused(
        "errors-tie-range",
        &repose(
            "box.lip_height = { dist = \"uniform\", low = 0.5, high = 1.5 }\npw.restitution = { dist = \"same_as\", input = \"box.lip_height\" }",
        ),
        &["inputs.pw.restitution.input", "outside the physical range of pw.restitution, (0, 1]"],
    );
}

#[test]
fn restitution_above_one_is_refused() {
    refused(
        "errors-restitution-fixed",
        &repose("pp.restitution = 1.2"),
        &["inputs.pp.restitution.value", "1.2 is outside the physical range of pp.restitution, (0, 1]"],
    );
    refused(
        "errors-restitution-uniform",
        &repose(r#"pw.restitution = { dist = "uniform", low = 0.7, high = 1.05 }"#),
        &["inputs.pw.restitution.high", "(0, 1]"],
    );
    refused(
        "errors-restitution-normal",
        &repose(r#"pw.restitution = { dist = "normal", mean = 0.79, sd = 0.028 }"#),
        &["inputs.pw.restitution.dist", "truncated_normal"],
    );
}

#[test]
fn a_choice_takes_one_of_its_indices() {
    refused("errors-law-fixed", &repose("pp.rolling_law = 2"), &["inputs.pp.rolling_law.value", "2 is not a choice of pp.rolling_law; allowed: 0 (epsd), 1 (sds)"]);
    refused("errors-law-values", &repose(r#"pw.rolling_law = { dist = "values", values = [0, 0.5] }"#), &["inputs.pw.rolling_law.values", "0.5 is not a choice"]);
    refused(
        "errors-law-uniform",
        &repose(r#"pp.rolling_law = { dist = "uniform", low = 0.0, high = 1.0 }"#),
        &["inputs.pp.rolling_law.dist", "a choice (0 (epsd), 1 (sds))", "dist = \"values\""],
    );
    let root = scratch("errors-law-good");
    write(&root, "study.toml", &repose(r#"pp.rolling_law = { dist = "values", values = [0, 1] }"#));
    uq_ok(&root, &["plan", "study.toml"]);
}

#[test]
fn saltelli_n_must_be_a_power_of_two() {
    let text = GOOD.replace("kind = \"mc\"\nn = 8", "kind = \"saltelli\"\nn = 1000");
    refused("errors-saltelli-n", &text, &["design.n", "power of two", "512 or 1024", "(line 8)"]);
}

#[test]
fn missing_scene_file_is_refused() {
    let text = repose("pp.restitution = 0.8").replace(&format!("{:?}", scene()), "\"scenes/nowhere.toml\"");
    refused("errors-scene", &text, &["scene", "nowhere.toml does not exist", "(line 3)"]);
}

#[test]
fn unknown_model_and_misplaced_policy_are_refused() {
    refused("errors-model", &GOOD.replace("\"ishigami\"", "\"ishigam\""), &["model", "did you mean ishigami?"]);
    let text = GOOD.replace("seed = 1", "seed = 1\ndynamic_exceeds_static = \"resample\"").replace("\"mc\"", "\"lhs\"");
    refused("errors-resample", &text, &["dynamic_exceeds_static", "plain Monte Carlo"]);
}

#[test]
fn a_changed_study_is_refused_against_its_plan() {
    let root = scratch("errors-changed");
    write(&root, "study.toml", GOOD);
    uq_ok(&root, &["plan", "study.toml"]);
    let manifest = std::fs::read(root.join("results/good/manifest.json")).unwrap();
    // Planning the same study again is a no-op.
    uq_ok(&root, &["plan", "study.toml"]);

    write(&root, "study.toml", &GOOD.replace("seed = 1", "seed = 2"));
    for args in [&["plan", "study.toml"][..], &["run", "study.toml"][..]] {
        let out = uq(&root, args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("study.toml") && err.contains("changed since it was planned"), "{args:?}: {err}");
    }
    assert_eq!(std::fs::read(root.join("results/good/manifest.json")).unwrap(), manifest, "the plan is untouched");
    assert!(super_parts_empty(&root.join("results/good")));
}

#[test]
fn comments_do_not_change_a_plan_and_summary_tables_update_it_without_touching_runs() {
    let root = scratch("errors-identity");
    write(&root, "study.toml", GOOD);
    uq_ok(&root, &["plan", "study.toml"]);
    uq_ok(&root, &["run", "results/good", "--jobs", "1"]);
    let parts_before = parts(&root.join("results/good"));
    let plan = std::fs::read(root.join("results/good/plan.parquet")).unwrap();

    // A comment and another layout: the same study.
    write(&root, "study.toml", &format!("# a note on the study\n{}", GOOD.replace("n = 8", "n   =   8  # samples")));
    let out = String::from_utf8(uq_ok(&root, &["plan", "study.toml"]).stdout).unwrap();
    assert!(out.contains("nothing to do"), "{out}");
    uq_ok(&root, &["run", "study.toml"]);

    // A [validation] table added after the runs: the frozen study takes it, the runs stay.
    let with_validation = format!("{GOOD}\n[validation]\noutput = \"y\"\nexperiment = {{ mean = 3.5, sd = 3.7 }}\nu_num = 0.1\n");
    write(&root, "study.toml", &with_validation);
    let out = String::from_utf8(uq_ok(&root, &["plan", "study.toml"]).stdout).unwrap();
    assert!(out.contains("[validation] and [levels] were updated"), "{out}");
    assert_eq!(std::fs::read_to_string(root.join("results/good/study.toml")).unwrap(), with_validation);
    assert_eq!(std::fs::read(root.join("results/good/plan.parquet")).unwrap(), plan, "the plan is untouched");
    assert_eq!(parts(&root.join("results/good")), parts_before, "no run is redone");
    uq_ok(&root, &["run", "results/good"]); // the folder still opens: its hash was updated with it
    let summary: serde_json::Value = serde_json::from_slice(&uq_ok(&root, &["summarize", "results/good", "--json"]).stdout).unwrap();
    assert_eq!((summary["validation"]["D"].as_f64(), summary["validation"]["u_num"].as_f64()), (Some(3.5), Some(0.1)), "{}", summary["validation"]);
}

fn super_parts_empty(results: &Path) -> bool {
    parts(results).is_empty()
}

#[test]
fn a_bad_validation_table_is_refused_at_plan_time() {
    // Found by `uq plan`, not first by `uq summarize` after every run has been paid for.
    let unknown_output = format!("{GOOD}\n[validation]\noutput = \"z\"\nexperiment = \"table2.experiment\"\n");
    refused("errors-validation-output", &unknown_output, &["validation.output", "\"z\" is not an output of model ishigami"]);
    let unknown_figures = format!("{GOOD}\n[validation]\noutput = \"y\"\nexperiment = \"table2.experimnt\"\n");
    refused("errors-validation-figures", &unknown_figures, &["validation.experiment", "did you mean \"table2.experiment\""]);
}

#[test]
fn a_noise_seed_other_than_placement_or_run_is_refused() {
    let allowed = ["inputs.noise_seed", "allowed: \"placement\"", "or \"run\""];
    let text = GOOD.replace("x3 = {", "noise_sd = 0.5\nnoise_seed = \"chaos\"\nx3 = {");
    refused("errors-noise-seed-word", &text, &[&allowed[..], &["\"chaos\" is not a noise seed", "(line 14)"]].concat());
    let text = GOOD.replace("x3 = {", "noise_seed = 1\nx3 = {");
    refused("errors-noise-seed-number", &text, &[&allowed[..], &["expected a string, found a integer"]].concat());
    // A model without the analytic noise has no noise seed to choose.
    refused("errors-noise-seed-dem", &repose("noise_seed = \"run\""), &["inputs.noise_seed", "model repose-box has no input noise_seed"]);
}
