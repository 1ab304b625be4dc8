//! `uq status DIR`: done / failed / claimed / pending runs of a results folder, also while
//! workers on other machines are running.

use crate::runner::claims::{read_all, unix_now, unknown_taker, ClaimState, Claims, Worker};
use crate::results::{PartIndex, Recorded};
use crate::results::Results;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The results folder.
    pub dir: PathBuf,
    /// A claim without a heartbeat for this many seconds is marked stale.
    #[arg(long, default_value_t = 60.0)]
    pub stale_after: f64,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Instead: every finished run's row (its latest attempt), one JSON object per line, with
    /// its plan columns, inputs, status and outputs (an output the run has not is null): the
    /// rows for other tools, which need not read Parquet.
    #[arg(long, conflicts_with = "json")]
    pub rows: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.rows {
        return print_rows(&args.dir);
    }
    let results = Results::open(&args.dir)?;
    let mut index = PartIndex::default();
    index.refresh(&results.runs_dir())?;
    let claims = Claims::new(results.claims_dir(), Worker::this(), Duration::from_secs_f64(args.stale_after.max(0.0)));
    let now = unix_now();
    // A running claim covers the runs of its chunk not yet recorded.
    let mut running = Vec::new();
    let all = read_all(&results.claims_dir())?;
    let unreadable = all.unreadable;
    for c in all.claims {
        let open = (c.run_id..c.run_id + c.n_runs).filter(|id| !index.latest.contains_key(id)).count() as u64;
        if c.state == ClaimState::Running && open > 0 {
            running.push((claims.is_stale(&c), open, c));
        }
    }
    running.sort_by_key(|(_, _, c)| c.run_id);
    let total = results.plan.len() as u64;
    let ok = index.n_ok();
    let failed = index.n_failed();
    let mut by_status: BTreeMap<String, u64> = BTreeMap::new();
    for r in index.latest.values().filter(|r| !r.is_ok()) {
        *by_status.entry(r.status.clone()).or_default() += 1;
    }
    let claimed: u64 = running.iter().filter(|(stale, _, _)| !stale).map(|(_, open, _)| open).sum();
    let stale: u64 = running.iter().filter(|(stale, _, _)| *stale).map(|(_, open, _)| open).sum();
    let pending = total.saturating_sub(ok + failed + claimed);
    let m = &results.manifest;
    let cost = Cost::of(&index, total.saturating_sub(ok + failed));
    // One line per worker: a fast model's worker holds many chunks, a cluster has many workers.
    let mut workers: BTreeMap<(String, u32), WorkerLine> = BTreeMap::new();
    for (stale, open, c) in &running {
        let w = workers.entry((c.host.clone(), c.pid)).or_insert(WorkerLine {
            claims: 0,
            unrecorded: 0,
            started: f64::INFINITY,
            heartbeat: f64::NEG_INFINITY,
            stale: true,
        });
        w.claims += 1;
        w.unrecorded += open;
        w.started = w.started.min(c.started);
        w.heartbeat = w.heartbeat.max(c.heartbeat);
        w.stale &= *stale;
    }

    if args.json {
        let claims: Vec<_> = running
            .iter()
            .map(|(stale, open, c)| {
                json!({"first_run": c.run_id, "n_runs": c.n_runs, "unrecorded": open, "host": c.host, "pid": c.pid,
                       "since_s": now - c.started, "heartbeat_age_s": now - c.heartbeat, "stale": stale,
                       "unknown_taker": unknown_taker(c)})
            })
            .collect();
        let workers: Vec<_> = workers
            .iter()
            .map(|((host, pid), w)| {
                json!({"host": host, "pid": pid, "claims": w.claims, "unrecorded": w.unrecorded,
                       "since_s": now - w.started, "heartbeat_age_s": now - w.heartbeat, "stale": w.stale})
            })
            .collect();
        let out = json!({"study": m.study, "model": m.model, "n_runs": total, "ok": ok, "failed": failed,
                         "failed_by_status": by_status, "claimed": claimed, "stale": stale, "pending": pending,
                         "cpu_s": cost.cpu_s, "rows_without_cpu_s": cost.rows_without_cpu_s, "wall_s": cost.wall_s,
                         "cpu_s_per_ok_run": cost.per_ok_run, "cpu_s_to_go": cost.to_go,
                         "workers": workers, "claims": claims,
                         "wedged": unreadable.iter().map(|(id, e)| json!({"first_run": id, "error": e})).collect::<Vec<_>>()});
        println!("{out}");
        return Ok(ExitCode::SUCCESS);
    }
    println!("{} (model {}, {} design): {} runs", m.study, m.model, m.design.kind.as_str(), total);
    println!("  ok       {ok:>8}");
    let detail: Vec<String> = by_status.iter().map(|(s, n)| format!("{s} {n}")).collect();
    println!("  failed   {failed:>8}{}", if detail.is_empty() { String::new() } else { format!("  ({})", detail.join(", ")) });
    println!("  claimed  {claimed:>8}{}", if stale > 0 { format!("  (+ {stale} stale, to be taken over)") } else { String::new() });
    println!("  pending  {pending:>8}  (stale claims count as pending)");
    if let Some(line) = cost.line() {
        println!("  {line}");
    }
    for (id, e) in &unreadable {
        println!("  WEDGED   runs from {id}: its claim cannot be read ({e}); no worker can take it over, and `uq run` stops on it: remove the file to free its runs");
    }
    if !workers.is_empty() {
        println!("  workers holding claims:");
    }
    for ((host, pid), w) in &workers {
        let host = if host.is_empty() && *pid == 0 { "(unknown: a takeover marker with no claim, left by an older uq)" } else { host.as_str() };
        println!(
            "    {host}:{pid}  {} claims, {} unrecorded runs  since {}  heartbeat {:.0} s ago{}",
            w.claims,
            w.unrecorded,
            ago(now - w.started),
            now - w.heartbeat,
            if w.stale { "  STALE (dead or silent: taken over by the next worker)" } else { "" }
        );
    }
    if workers.len() < running.len() || running.len() > 20 {
        println!("  claims:");
    } else {
        return Ok(ExitCode::SUCCESS);
    }
    for (stale, open, c) in running.iter().take(20) {
        let runs = if c.n_runs == 1 { format!("run {}", c.run_id) } else { format!("runs {}..{}", c.run_id, c.run_id + c.n_runs) };
        println!(
            "    {runs:<18} {open} unrecorded  {}:{}  since {}  heartbeat {:.0} s ago{}",
            c.host,
            c.pid,
            ago(now - c.started),
            now - c.heartbeat,
            if *stale { "  STALE" } else { "" }
        );
    }
    if running.len() > 20 {
        println!("    ... and {} more claims", running.len() - 20);
    }
    Ok(ExitCode::SUCCESS)
}

fn print_rows(dir: &std::path::Path) -> anyhow::Result<ExitCode> {
    let r = crate::results::Results::read(dir)?;
    let number = |x: f64| if x.is_finite() { json!(x) } else { serde_json::Value::Null };
    for p in &r.plan {
        let Some(f) = r.finished.get(&p.run_id) else { continue };
        let mut row = serde_json::Map::new();
        row.insert("run_id".into(), json!(p.run_id));
        row.insert("block".into(), json!(p.block));
        row.insert("sample".into(), json!(p.sample));
        row.insert("replicate".into(), json!(p.replicate));
        // As a string: a u64 seed does not survive a JSON reader that parses numbers as doubles.
        row.insert("seed_placement".into(), json!(p.seeds.placement.to_string()));
        for (name, &v) in r.inputs.iter().zip(&p.values) {
            row.insert(name.clone(), number(v));
        }
        row.insert("status".into(), json!(f.status));
        row.insert("message".into(), json!(f.message));
        row.insert("wall_s".into(), number(f.wall_s));
        row.insert("cpu_s".into(), number(f.cpu_s));
        row.insert("attempt".into(), json!(f.attempt));
        for (name, &v) in r.outputs.iter().zip(&f.outputs) {
            row.insert(name.clone(), number(v));
        }
        println!("{}", serde_json::Value::Object(row));
    }
    Ok(ExitCode::SUCCESS)
}

struct WorkerLine {
    claims: u64,
    unrecorded: u64,
    /// Unix seconds: its oldest claim's start and its latest heartbeat.
    started: f64,
    heartbeat: f64,
    /// Every claim of it is stale.
    stale: bool,
}

/// What the recorded runs cost, and an estimate of what the rest will.
struct Cost {
    /// CPU seconds of the recorded rows that have `cpu_s` (rows before uq recorded it have not).
    cpu_s: f64,
    rows: u64,
    rows_without_cpu_s: u64,
    /// Wall seconds of every recorded row.
    wall_s: f64,
    /// Mean CPU seconds per ok run (NaN without one that has `cpu_s`), and that times the runs
    /// not done: a planning figure, not a promise (a study's runs need not cost the same).
    per_ok_run: f64,
    to_go: f64,
    /// The same from wall time, for folders whose rows predate `cpu_s`.
    wall_per_ok_run: f64,
    not_done: u64,
}

impl Cost {
    fn of(index: &PartIndex, not_done: u64) -> Cost {
        let rows = &index.latest;
        let mean = |v: Vec<f64>| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
        let finite = |f: fn(&Recorded) -> f64, ok_only: bool| -> Vec<f64> {
            rows.values().filter(|r| !ok_only || r.is_ok()).map(f).filter(|x| x.is_finite()).collect()
        };
        let with = finite(|r| r.cpu_s, false);
        let per_ok_run = mean(finite(|r| r.cpu_s, true));
        Cost {
            cpu_s: if with.is_empty() { f64::NAN } else { with.iter().sum() },
            rows: rows.len() as u64,
            rows_without_cpu_s: (rows.len() - with.len()) as u64,
            wall_s: finite(|r| r.wall_s, false).iter().fold(0.0, |a, b| a + b),
            per_ok_run,
            to_go: per_ok_run * not_done as f64,
            wall_per_ok_run: mean(finite(|r| r.wall_s, true)),
            not_done,
        }
    }

    fn line(&self) -> Option<String> {
        if self.rows == 0 {
            return None;
        }
        let (what, per) = if self.per_ok_run.is_finite() { ("CPU", self.per_ok_run) } else { ("wall", self.wall_per_ok_run) };
        let rest = match (per.is_finite(), self.not_done) {
            (false, _) => String::new(),
            (true, 0) => format!("; {} {what} per ok run", duration(per, 1)),
            (true, n) => format!("; {} {what} per ok run, so about {} {what} for the {n} runs not done", duration(per, 1), duration(per * n as f64, 1)),
        };
        let cpu = match self.rows_without_cpu_s {
            0 => format!("{} CPU, ", duration(self.cpu_s, 1)),
            n if n == self.rows => format!("CPU time not recorded (all {n} rows predate it), "),
            n => format!("{} CPU (+ {n} rows that predate it), ", duration(self.cpu_s, 1)),
        };
        Some(format!("cost     {cpu}{} wall{rest}", duration(self.wall_s, 1)))
    }
}

/// `42 s`, `12 min`, `3.5 h` with `digits` decimals below an hour (one above).
fn duration(s: f64, digits: usize) -> String {
    if s < 120.0 {
        format!("{s:.digits$} s")
    } else if s < 7200.0 {
        format!("{:.digits$} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// How long ago, to the second or minute.
fn ago(s: f64) -> String {
    duration(s, 0)
}
