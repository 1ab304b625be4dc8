//! Fault injection over every step of the claim, run and record path: a worker killed (SIGKILL)
//! at each failpoint of `uq::failpoint::ALL` in turn, with one worker and beside a second one,
//! leaves a folder that the next `uq run` completes, every run recorded exactly once, with the
//! rows of an uninterrupted run. And a folder left wedged by the protocol before markers held
//! their claim resumes too.

mod runner_support;
use runner_support::*;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// 12 runs of 0.08 s in chunks of 2: a killed worker leaves chunks half recorded, and a worker's
/// share of them outlasts its first heartbeat.
const STUDY: &str = r#"
name = "failpoints"
model = "noop"
seed = 43
claim_chunk = 2

[design]
kind = "lhs"
n = 12

[inputs]
x1 = { dist = "uniform", low = -1.0, high = 1.0 }
x2 = { dist = "normal", mean = 10.0, sd = 2.0 }
delay_s = 0.08
"#;

const N: usize = 12;
/// Short, so the test sees temporaries swept and a fresh marker taken over; long against the
/// heartbeat, so a live worker on a loaded machine is never taken for dead.
const STALE_AFTER: &str = "3";
/// A resume of 12 runs of 0.08 s is done in about a second; anything near this bound is a wedge.
const RESUME_LIMIT: Duration = Duration::from_secs(60);

fn planned(root: &Path, out: &str) -> PathBuf {
    write(root, "failpoints.toml", STUDY);
    uq_ok(root, &["plan", "failpoints.toml", "--out", out]);
    root.join(out)
}

fn run_cmd(root: &Path, dir: &Path, failpoint: Option<&str>, extra: &[&str]) -> Command {
    let mut args = vec!["run", dir.to_str().unwrap(), "--batch-rows", "1"];
    for (flag, default) in [("--jobs", "1"), ("--stale-after", STALE_AFTER)] {
        if !extra.contains(&flag) {
            args.extend([flag, default]);
        }
    }
    args.extend_from_slice(extra);
    let mut c = uq(root, &args);
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    match failpoint {
        Some(f) => c.env("UQ_FAILPOINT", f),
        None => c.env_remove("UQ_FAILPOINT"),
    };
    c
}

/// Runs a worker to its end within `limit`, returning how it ended and what it said.
fn finish(mut c: Command, limit: Duration) -> (ExitStatus, String) {
    let mut child = c.spawn().unwrap();
    let status = wait_exit(&mut child, limit);
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    (status, err)
}

fn killed(s: &ExitStatus) -> bool {
    s.signal() == Some(libc::SIGKILL)
}

/// A worker that must die at `failpoint`.
fn kill_at(root: &Path, dir: &Path, failpoint: &str, extra: &[&str]) {
    let (status, err) = finish(run_cmd(root, dir, Some(failpoint), extra), RESUME_LIMIT);
    assert!(killed(&status), "UQ_FAILPOINT={failpoint} was never reached ({status}): {err}");
    assert!(err.contains("reached: SIGKILL"), "{err}");
}

/// The folder is complete, each run recorded exactly once, with the reference's rows.
fn assert_recovered(dir: &Path, reference: &Path, what: &str) {
    let rows = all_rows(dir);
    let mut ids: Vec<u64> = rows.iter().map(|r| r.0).collect();
    ids.sort();
    ids.dedup();
    assert_eq!((rows.len(), ids.len()), (N, N), "{what}: every run recorded exactly once");
    assert_same_results(dir, reference);
    // A worker killed after its chunk's last part file but before marking it done leaves a
    // running claim over recorded runs: nobody has work there, so it stays, and `uq status`
    // counts none of its runs as claimed.
    let all = uq::runner::claims::read_all(&dir.join("claims")).unwrap();
    assert!(all.unreadable.is_empty(), "{what}: {:?}", all.unreadable);
    for c in all.claims.iter().filter(|c| c.state != uq::runner::claims::ClaimState::Done) {
        assert!((c.run_id..c.run_id + c.n_runs).all(|id| ids.contains(&id)), "{what}: claim {c:?} over unrecorded runs");
    }
    let status = uq_ok(dir, &["status", ".", "--json"]);
    let status: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!((status["ok"].as_u64(), status["claimed"].as_u64(), status["pending"].as_u64()), (Some(N as u64), Some(0), Some(0)), "{what}: {status}");
}

/// Once killed writers' temporaries are `stale_after` old, a further pass over each folder
/// removes them and writes nothing.
fn assert_swept(root: &Path, dirs: &[(PathBuf, String)]) {
    std::thread::sleep(Duration::from_millis(3100));
    for (dir, what) in dirs {
        assert_swept_one(root, dir, what);
    }
}

fn assert_swept_one(root: &Path, dir: &Path, what: &str) {
    let n_parts = parts(dir).len();
    let (status, err) = finish(run_cmd(root, dir, None, &[]), RESUME_LIMIT);
    assert!(status.success(), "{what}: {err}");
    assert_eq!(parts(dir).len(), n_parts, "{what}: nothing left to do");
    for sub in ["claims", "runs"] {
        let left: Vec<String> = std::fs::read_dir(dir.join(sub))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect();
        assert!(left.is_empty(), "{what}: temporaries left in {sub}: {left:?}");
    }
}

/// Brings a fresh folder to the point where `failpoint` can be reached, then kills a worker
/// there (and with `beside`, runs a second, unharmed worker at the same time).
fn inject(root: &Path, dir: &Path, failpoint: &str, beside: bool) -> bool {
    let (at, extra): (String, &[&str]) = match failpoint {
        // A takeover needs a dead worker's claim first.
        f if f.starts_with("takeover.") => {
            kill_at(root, dir, "run.evaluated:3", &[]);
            (format!("{f}:1"), &[])
        }
        // Only a worker that gives runs back releases a claim.
        "release.tmp" => ("release.tmp:1".into(), &["--max-runs", "3"]),
        // Beats every 200 ms (the shortest) at `--stale-after 1.2`: the first comes well within
        // the victim's share of the runs, also beside a second worker.
        "heartbeat.tmp" => ("heartbeat.tmp:1".into(), &["--stale-after", "1.2"]),
        f => (format!("{f}:2"), &[]),
    };
    if !beside {
        kill_at(root, dir, &at, extra);
        return true;
    }
    let victim = run_cmd(root, dir, Some(&at), extra).spawn().unwrap();
    let other = finish(run_cmd(root, dir, None, &[]), RESUME_LIMIT);
    let mut victim = victim;
    let status = wait_exit(&mut victim, RESUME_LIMIT);
    assert!(other.0.success(), "{failpoint}: the unharmed worker failed: {}", other.1);
    assert!(killed(&status) || status.success(), "{failpoint}: {status}");
    killed(&status)
}

fn every_failpoint(beside: bool) {
    let root = scratch(if beside { "failpoints-two" } else { "failpoints-one" });
    let reference = planned(&root, "ref");
    uq_ok(&root, &["run", "ref", "--jobs", "1"]);
    let mut fired = Vec::new();
    let mut dirs = Vec::new();
    for &fp in uq::failpoint::ALL {
        let dir = planned(&root, &format!("at-{fp}"));
        if inject(&root, &dir, fp, beside) {
            fired.push(fp);
        }
        let t = Instant::now();
        let (status, err) = finish(run_cmd(&root, &dir, None, &[]), RESUME_LIMIT);
        assert!(status.success(), "{fp}: the resume failed: {err}");
        assert!(t.elapsed() < RESUME_LIMIT / 2, "{fp}: the resume took {:?}", t.elapsed());
        assert_recovered(&dir, &reference, fp);
        dirs.push((dir, fp.to_string()));
    }
    assert_swept(&root, &dirs);
    if beside {
        // With a second worker racing it, a victim may finish before it reaches a takeover
        // failpoint (the other worker took the dead claim first); every other one must fire.
        let missed: Vec<_> = uq::failpoint::ALL.iter().filter(|f| !fired.contains(f) && !f.starts_with("takeover.")).collect();
        assert!(missed.is_empty(), "never reached beside a second worker: {missed:?}");
    } else {
        assert_eq!(fired.len(), uq::failpoint::ALL.len());
    }
}

#[test]
fn a_kill_at_every_failpoint_then_a_resume_gives_the_uninterrupted_rows() {
    every_failpoint(false);
}

#[test]
fn a_kill_at_every_failpoint_beside_a_second_worker_gives_the_uninterrupted_rows() {
    every_failpoint(true);
}

#[test]
fn a_misspelt_failpoint_is_refused() {
    let root = scratch("failpoints-misspelt");
    let dir = planned(&root, "f");
    let (status, err) = finish(run_cmd(&root, &dir, Some("part.tmpp:1"), &[]), RESUME_LIMIT);
    assert_eq!(status.code(), Some(2), "{err}");
    assert!(err.contains("no failpoint \"part.tmpp\"") && err.contains("part.tmp"), "{err}");
    assert!(all_rows(&dir).is_empty());
}

/// The state a takeover killed between its marker and its claim left before markers held their
/// claim: `claims/0` a dead worker's running claim, `.0.g0` an empty marker, and the taker's
/// temporary file. Every later worker used to find the marker and give up: the run was never
/// taken, and the study never finished.
fn wedge(dir: &Path, marker_age: &str) {
    let dead = {
        let mut c = Command::new("true").spawn().unwrap();
        c.wait().unwrap();
        c.id()
    };
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap().trim().to_string();
    let pidns = std::fs::read_link("/proc/self/ns/pid").unwrap().to_string_lossy().into_owned();
    let now = uq::runner::claims::unix_now();
    let claim = serde_json::json!({
        "run_id": 0, "n_runs": 2, "state": "running", "generation": 0, "host": host, "pid": dead,
        "pidns": pidns, "token": 5, "started": now - 1800.0, "heartbeat": now - 1798.0, "status": null
    });
    let claims = dir.join("claims");
    std::fs::create_dir_all(&claims).unwrap();
    std::fs::write(claims.join("0"), claim.to_string()).unwrap();
    std::fs::write(claims.join(".0.g0"), "").unwrap();
    std::fs::write(claims.join(".0.tmp-old-taker-0"), claim.to_string()).unwrap();
    for f in [".0.g0", ".0.tmp-old-taker-0"] {
        let ok = Command::new("touch").args(["-d", marker_age, claims.join(f).to_str().unwrap()]).status().unwrap();
        assert!(ok.success());
    }
}

#[test]
fn a_folder_wedged_by_an_empty_marker_resumes_to_completion() {
    let root = scratch("failpoints-wedged");
    let reference = planned(&root, "ref");
    uq_ok(&root, &["run", "ref", "--jobs", "1"]);

    // As found: the marker 30 minutes old. Taken over at once, the temporary swept.
    let dir = planned(&root, "old-marker");
    wedge(&dir, "30 minutes ago");
    let status = uq_ok(&root, &["status", dir.to_str().unwrap(), "--json"]);
    let status: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!(status["claims"][0]["unknown_taker"], true, "{status}");
    assert_eq!(status["claims"][0]["stale"], true, "{status}");
    let (s, err) = finish(run_cmd(&root, &dir, None, &["--jobs", "2"]), RESUME_LIMIT);
    assert!(s.success(), "{err}");
    assert_recovered(&dir, &reference, "wedged, old marker");
    let old = dir;

    // A fresh empty marker may be a live older uq between its two steps: held for
    // `stale_after` from the marker's mtime, and the wait is reported, then taken over.
    let dir = planned(&root, "fresh-marker");
    wedge(&dir, "now");
    let t = Instant::now();
    let (s, err) = finish(run_cmd(&root, &dir, None, &["--jobs", "2"]), RESUME_LIMIT);
    assert!(s.success(), "{err}");
    assert!(t.elapsed() >= Duration::from_secs(3), "taken over before the marker was stale: {:?}", t.elapsed());
    assert!(err.contains("waiting") && err.contains("runs 0..2") && err.contains("unknown worker"), "the wait was silent: {err}");
    assert_recovered(&dir, &reference, "wedged, fresh marker");
    assert_swept(&root, &[(old, "wedged, old marker".into()), (dir, "wedged, fresh marker".into())]);
}

/// A claim no worker can read (truncated by hand) is the one state no takeover can repair:
/// `uq status` calls it wedged, and `uq run` stops on it naming the file, rather than waiting.
#[test]
fn an_unreadable_claim_is_reported_wedged_and_stops_the_run() {
    let root = scratch("failpoints-unreadable");
    let dir = planned(&root, "f");
    std::fs::create_dir_all(dir.join("claims")).unwrap();
    std::fs::write(dir.join("claims/4"), "{\"run_id\": 4, \"n_ru").unwrap();
    let status = uq_ok(&root, &["status", dir.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&status.stdout);
    assert!(text.contains("WEDGED") && text.contains("runs from 4"), "{text}");
    let (s, err) = finish(run_cmd(&root, &dir, None, &[]), RESUME_LIMIT);
    assert!(!s.success(), "{err}");
    assert!(err.contains("claims/4"), "{err}");
}
