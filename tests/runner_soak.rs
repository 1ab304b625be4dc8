//! The kill soak: two workers on a slowed study, SIGKILLed at random moments and restarted, then
//! one resume that must finish within a stated bound with the rows of an uninterrupted run.
//!
//! The reduced form (20 kills) runs with `cargo test`. The full one, 200 kills:
//!   UQ_SOAK_KILLS=200 cargo test --release --test runner_soak -- --nocapture
//! docs/cluster.md gives its last result.

mod runner_support;
use runner_support::*;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// A resume of what is left (at most the whole study: 16 runs a kill of 0.02 s each, on 2
/// threads) takes seconds; a wedged claim would hold it forever.
const RESUME_LIMIT: Duration = Duration::from_secs(120);

fn study(n: usize) -> String {
    format!(
        r#"
name = "soak"
model = "noop"
seed = 2026
claim_chunk = 3

[design]
kind = "mc"
n = {n}

[inputs]
x1 = {{ dist = "uniform", low = 0.0, high = 1.0 }}
delay_s = 0.02
"#
    )
}

/// A small generator so the kill times are seeded (a failing soak can be replayed).
struct SplitMix(u64);
impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

fn worker(root: &Path, dir: &str) -> Child {
    uq(root, &["run", dir, "--jobs", "2", "--batch-rows", "2", "--stale-after", "10"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn two_workers_killed_at_random_then_resumed_finish_with_the_uninterrupted_rows() {
    let kills: usize = std::env::var("UQ_SOAK_KILLS").ok().and_then(|s| s.parse().ok()).unwrap_or(20);
    let n = 16 * kills;
    let root = scratch("soak");
    write(&root, "soak.toml", &study(n));
    uq_ok(&root, &["plan", "soak.toml", "--out", "ref"]);
    uq_ok(&root, &["run", "ref", "--jobs", "2"]);
    uq_ok(&root, &["plan", "soak.toml", "--out", "soak"]);
    let dir = root.join("soak");

    let mut rng = SplitMix(43);
    let mut workers = [worker(&root, "soak"), worker(&root, "soak")];
    let mut done = 0;
    let t = Instant::now();
    while done < kills {
        // Up to 300 ms apart: from a worker's start (before it claims) to the middle of its runs.
        std::thread::sleep(Duration::from_millis(rng.next() % 300));
        let w = (rng.next() % 2) as usize;
        if workers[w].try_wait().unwrap().is_some() {
            break; // the study finished under the kills
        }
        workers[w].kill().unwrap();
        workers[w].wait().unwrap();
        done += 1;
        workers[w] = worker(&root, "soak");
    }
    for w in &mut workers {
        let _ = w.kill();
        let _ = w.wait();
    }
    let recorded = latest_rows(&dir).len();
    eprintln!("soak: {done} SIGKILLs in {:.1} s, {recorded} of {n} runs recorded before the resume", t.elapsed().as_secs_f64());
    assert!(done >= kills * 9 / 10, "the study finished after {done} of {kills} kills: too small to soak");

    let t = Instant::now();
    let mut resume = uq(&root, &["run", "soak", "--jobs", "2", "--stale-after", "10"]).stdout(Stdio::null()).spawn().unwrap();
    let status = wait_exit(&mut resume, RESUME_LIMIT);
    assert!(status.success(), "the resume failed: {status}");
    eprintln!("soak: the resume finished in {:.1} s", t.elapsed().as_secs_f64());
    assert_each_run_once(&dir);
    assert_same_results(&dir, &root.join("ref"));
}
