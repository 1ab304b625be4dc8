//! `uq slurm` against a real Slurm: a throwaway single-node cluster from Debian's packages
//! (`scripts/slurm-local.sh`), a job array of `uq run --worker` tasks over one results folder.
//! Known answer: a local `uq run` of the same study; every run must be recorded exactly once, with
//! bitwise the same values, also when one task is cancelled in the middle of its runs.
//!
//! The tests start daemons (root and apt-get where Slurm is missing), so they are ignored unless
//! asked for: `cargo test --test slurm_cluster -- --ignored`, which `.ci/run` does; asked for
//! where Slurm cannot start, they fail with the reason.

mod runner_support;
use runner_support::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// One cluster at a time: the tests share the machine's cores and the daemons' ports.
static ONE_CLUSTER: Mutex<()> = Mutex::new(());

struct Cluster {
    dir: PathBuf,
}

impl Cluster {
    /// Starts a cluster with its state under `dir`.
    fn start(dir: &Path) -> Cluster {
        let out = Command::new(script()).args(["start", dir.to_str().unwrap()]).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        if !out.status.success() {
            let why = stderr.lines().find(|l| l.starts_with("SKIPPED:")).unwrap_or(stderr.trim()).to_string();
            panic!("Slurm did not start: {why}");
        }
        Cluster { dir: dir.to_path_buf() }
    }

    fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }

    /// A Slurm client command (or `uq`) talking to this cluster.
    fn cmd(&self, program: &str, cwd: &Path) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", self.conf()).current_dir(cwd);
        c
    }

    fn uq(&self, cwd: &Path, args: &[&str]) -> String {
        let out = self.cmd(env!("CARGO_BIN_EXE_uq"), cwd).args(args).output().unwrap();
        assert!(out.status.success(), "uq {args:?}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    }

    fn text(&self, program: &str, args: &[&str]) -> String {
        let out = self.cmd(program, &self.dir).args(args).output().unwrap();
        assert!(out.status.success(), "{program} {args:?}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    }

    /// Each array task's (JobState, ExitCode), from `scontrol show job` (no accounting here).
    fn tasks(&self, job: &str) -> Vec<(String, String, String)> {
        let text = self.text("scontrol", &["show", "job", "-o", job]);
        let field = |line: &str, k: &str| {
            line.split_whitespace().find_map(|w| w.strip_prefix(k)).unwrap_or("").to_string()
        };
        let mut v: Vec<_> = text
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| (field(l, "ArrayTaskId="), field(l, "JobState="), field(l, "ExitCode=")))
            .collect();
        v.sort();
        v
    }

    /// Waits until the job has left the queue.
    fn wait_gone(&self, job: &str, limit: Duration) {
        let t = Instant::now();
        while !self.text("squeue", &["-h", "-j", job]).trim().is_empty() {
            assert!(t.elapsed() < limit, "job {job} still queued after {limit:?}: {:?}\n{}", self.tasks(job), self.logs());
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    fn logs(&self) -> String {
        ["slurmctld.log", "slurmd.log"]
            .iter()
            .map(|f| {
                let s = std::fs::read_to_string(self.dir.join(f)).unwrap_or_default();
                let tail: Vec<&str> = s.lines().rev().take(15).collect();
                format!("--- {f} (tail)\n{}", tail.into_iter().rev().collect::<Vec<_>>().join("\n"))
            })
            .collect::<Vec<_>>()
            .join("\n")
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(script()).args(["stop", self.dir.to_str().unwrap()]).status();
    }
}

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm-local.sh")
}

/// A noop study whose runs each sleep `delay` seconds, so tasks overlap and can be cut mid-run.
fn study(name: &str, n: u64, delay: f64) -> String {
    format!(
        r#"
name = "{name}"
model = "noop"
seed = 61
claim_chunk = 1

[design]
kind = "lhs"
n = {n}

[inputs]
x1 = {{ dist = "uniform", low = 0.0, high = 1.0 }}
x2 = {{ dist = "normal", mean = 2.0, sd = 0.5 }}
delay_s = {delay}
"#
    )
}

/// Plans the study twice: `results/<name>` for the cluster, `local` run here as the known answer.
fn plan_both(c: &Cluster, root: &Path, name: &str, n: u64, delay: f64) -> (PathBuf, PathBuf) {
    write(root, "s.toml", &study(name, n, delay));
    c.uq(root, &["plan", "s.toml"]);
    c.uq(root, &["plan", "s.toml", "--out", "local"]);
    c.uq(root, &["run", "local", "--jobs", "2"]);
    (root.join("results").join(name), root.join("local"))
}

fn assert_complete_once(results: &Path, local: &Path, n: usize) {
    let rows = all_rows(results);
    assert_eq!(rows.len(), n, "every run recorded exactly once (rows: {:?})", rows.iter().map(|r| r.0).collect::<Vec<_>>());
    assert_each_run_once(results);
    assert_same_results(results, local);
}

fn status(c: &Cluster, results: &Path) -> serde_json::Value {
    serde_json::from_str(&c.uq(results, &["status", ".", "--json"])).unwrap()
}

#[test]
#[ignore = "starts a local Slurm (scripts/slurm-local.sh): cargo test --test slurm_cluster -- --ignored"]
fn an_array_of_workers_does_every_run_once_with_the_local_results() {
    let _one = ONE_CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let root = scratch("slurm-array");
    let c = Cluster::start(&root.join("cluster"));
    let (results, local) = plan_both(&c, &root, "array", 24, 0.2);

    let job = c.uq(&root, &["slurm", "results/array", "--tasks", "2", "--time", "00:05:00"]).trim().to_string();
    assert!(job.parse::<u64>().is_ok(), "sbatch --parsable gives the job id, got {job:?}");
    c.wait_gone(&job, Duration::from_secs(60));

    let tasks = c.tasks(&job);
    assert_eq!(tasks.len(), 2, "{tasks:?}");
    for (task, state, exit) in &tasks {
        assert_eq!((state.as_str(), exit.as_str()), ("COMPLETED", "0:0"), "task {task}");
        let log = std::fs::read_to_string(results.join(format!("slurm/{job}_{task}.log"))).unwrap();
        assert!(log.contains(&format!("Slurm task {job}_{task}")), "the worker names its task in its log:\n{log}");
        assert!(log.contains(r#""event":"finished""#), "the worker logs its progress as JSON lines:\n{log}");
    }
    assert_complete_once(&results, &local, 24);
    assert_eq!(workers(&results).len(), 2, "both tasks ran at once and shared the runs");
    let s = status(&c, &results);
    assert_eq!((s["ok"].as_u64(), s["pending"].as_u64(), s["claimed"].as_u64()), (Some(24), Some(0), Some(0)), "{s}");
}

/// How task 1 is stopped in the middle of its runs.
enum Stop {
    /// `scancel` of the array element: Slurm sends SIGTERM, as at a time limit or preemption.
    Scancel,
    /// SIGKILL to the worker process, as good as a node failure: nothing runs after it.
    Kill,
}

/// Submits 2 tasks over 30 runs of 0.4 s, stops task 1 once both have recorded runs, waits for
/// the array and checks that the study is complete and equal to a local run.
fn cancel_one_task(name: &str, stop: Stop, check: impl FnOnce(&str, &Path)) {
    let _one = ONE_CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let root = scratch(&format!("slurm-{name}"));
    let c = Cluster::start(&root.join("cluster"));
    let (results, local) = plan_both(&c, &root, name, 30, 0.4);

    let job = c.uq(&root, &["slurm", &format!("results/{name}"), "--tasks", "2"]).trim().to_string();
    let t = Instant::now();
    loop {
        let running = c.tasks(&job).iter().filter(|(_, s, _)| s == "RUNNING").count();
        if running == 2 && workers(&results).len() == 2 {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(40), "both tasks never ran: {:?}\n{}", c.tasks(&job), c.logs());
        std::thread::sleep(Duration::from_millis(100));
    }
    // Finished runs wait in their worker's buffer up to `batch_age` (2 s) before their part file
    // is written and their claims settled, so a worker may hold several claims at once; what
    // must hold is that both live workers are named, each with its claims.
    let mid = status(&c, &results);
    let live: Vec<_> = mid["workers"].as_array().unwrap().iter().filter(|w| w["stale"] == false).collect();
    assert_eq!(live.len(), 2, "uq status names both live workers: {mid}");
    assert!(live.iter().all(|w| w["claims"].as_u64() >= Some(1)), "each live worker holds a claim: {mid}");
    let log1 = results.join(format!("slurm/{job}_1.log"));
    match stop {
        Stop::Scancel => {
            c.text("scancel", &[&format!("{job}_1")]);
        }
        Stop::Kill => {
            // The log's first line: "uq worker HOST:PID, Slurm task ...".
            let log = std::fs::read_to_string(&log1).unwrap();
            let pid = log.split_whitespace().nth(2).and_then(|w| w.trim_end_matches(',').rsplit(':').next()).unwrap();
            assert!(Command::new("kill").args(["-KILL", pid]).status().unwrap().success(), "kill -KILL {pid}");
        }
    }
    c.wait_gone(&job, Duration::from_secs(60));

    let tasks = c.tasks(&job);
    assert_eq!(tasks[0].1, "COMPLETED", "the other task finished the study: {tasks:?}");
    assert_ne!(tasks[1].1, "COMPLETED", "{tasks:?}");
    check(&std::fs::read_to_string(&log1).unwrap(), &results.join("claims"));
    assert_complete_once(&results, &local, 30);
    let s = status(&c, &results);
    assert_eq!((s["ok"].as_u64(), s["pending"].as_u64()), (Some(30), Some(0)), "{s}");
}

/// Slurm's own cancel (SIGTERM, as at a time limit or preemption): the worker gives its run back.
#[test]
#[ignore = "starts a local Slurm (scripts/slurm-local.sh): cargo test --test slurm_cluster -- --ignored"]
fn a_task_cancelled_mid_run_loses_nothing() {
    cancel_one_task("cancel", Stop::Scancel, |log, _| {
        assert!(log.contains("giving unfinished runs back"), "the cancelled worker stopped on SIGTERM:\n{log}");
    });
}

/// A task killed outright (SIGKILL, as by a node failure): its claim stays `running` under a dead
/// pid, and the other worker takes it over.
#[test]
#[ignore = "starts a local Slurm (scripts/slurm-local.sh): cargo test --test slurm_cluster -- --ignored"]
fn a_task_killed_mid_run_has_its_claim_taken_over() {
    cancel_one_task("kill", Stop::Kill, |log, claims| {
        assert!(!log.contains("giving unfinished runs back"), "SIGKILL leaves no time to give anything back:\n{log}");
        let taken_over = std::fs::read_dir(claims)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".g0"))
            .count();
        assert!(taken_over >= 1, "the killed worker's claim was taken over (a generation-0 marker)");
    });
}
