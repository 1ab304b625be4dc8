//! `uq slurm` without a cluster: bad flags are one-line input errors (exit 2) that leave nothing
//! behind, and `--dry-run` prints the batch script of the folder's study and writes nothing.

mod runner_support;
use runner_support::*;

const STUDY: &str = r#"
name = "sl"
model = "noop"
seed = 5
claim_chunk = 2

[design]
kind = "mc"
n = 10
"#;

#[test]
fn bad_flags_exit_2_and_write_nothing() {
    let root = scratch("slurm-cli-bad");
    write(&root, "sl.toml", STUDY);
    uq_ok(&root, &["plan", "sl.toml"]);
    let cases: &[(&[&str], &str)] = &[
        (&["--tasks", "0"], "--tasks: 0 is outside the allowed range [1, 5]"),
        (&["--tasks", "6"], "--tasks: 6 is outside the allowed range [1, 5]"),
        (&["--tasks", "2", "--time", "1:99:00"], "--time: \"1:99:00\" is not a time limit"),
        (&["--tasks", "2", "--mem", "4GB"], "--mem: \"4GB\" is not a memory size"),
        (&["--tasks", "2", "--partition", "a b"], "--partition: \"a b\" is not a partition name"),
        (&["--tasks", "2", "--cpus-per-task", "0"], "--cpus-per-task: 0 is outside the allowed range"),
        (&["--tasks", "2", "--extra-sbatch", "--array=0-9"], "--extra-sbatch: --array=0-9: uq slurm writes this option itself; use --tasks"),
    ];
    for (flags, message) in cases {
        let mut args = vec!["slurm", "results/sl"];
        args.extend_from_slice(flags);
        let out = uq(&root, &args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(stderr.starts_with(&format!("error: {message}")) && stderr.lines().count() == 1, "{flags:?}: {stderr}");
    }
    let out = uq(&root, &["slurm", "nowhere", "--tasks", "1"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "a folder without a plan");
    assert!(!root.join("results/sl/slurm").exists(), "nothing is written for bad input");
}

#[test]
fn dry_run_prints_the_script_and_writes_nothing() {
    let root = scratch("slurm-cli-dry");
    write(&root, "sl.toml", STUDY);
    uq_ok(&root, &["plan", "sl.toml"]);
    let out = uq_ok(&root, &["slurm", "results/sl", "--tasks", "3", "--cpus-per-task", "2", "--time", "1-00:00:00", "--dry-run"]);
    let script = String::from_utf8(out.stdout).unwrap();
    let dir = root.join("results/sl").canonicalize().unwrap();
    for line in [
        "#SBATCH --array=0-2".to_string(),
        "#SBATCH --cpus-per-task=2".to_string(),
        "#SBATCH --time=1-00:00:00".to_string(),
        format!("#SBATCH --output={}/slurm/%A_%a.log", dir.display()),
        format!("exec '{}' run '{}' --worker", std::path::Path::new(env!("CARGO_BIN_EXE_uq")).canonicalize().unwrap().display(), dir.display()),
    ] {
        assert!(script.lines().any(|l| l == line), "missing {line:?} in\n{script}");
    }
    assert!(!root.join("results/sl/slurm").exists(), "--dry-run writes nothing");
}
