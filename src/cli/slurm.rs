//! `uq slurm DIR --tasks N`: run a study on a Slurm cluster as a job array whose tasks are
//! `uq run DIR --worker` processes sharing the results folder. Slurm only starts the workers;
//! which runs each one does is settled by the folder's claims (`crate::runner::claims`), so tasks
//! may start late, be killed, requeued or added later without a scheduler of our own.
//!
//! The batch script is written to `DIR/slurm/array.sbatch` (atomically) and submitted with
//! `sbatch`; each task logs to `DIR/slurm/<job>_<task>.log`. Every flag is checked before
//! anything is written.

use crate::error::InputError;
use crate::results::PartIndex;
use crate::results::Results;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The results folder (planned with `uq plan`), on a filesystem every node sees.
    pub dir: PathBuf,
    /// Array tasks: workers Slurm may run at the same time.
    #[arg(long)]
    pub tasks: u64,
    /// Slurm partition (`sbatch --partition`).
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task, [D-]HH:MM:SS (`sbatch --time`); at the limit a task gives its
    /// unfinished runs back.
    #[arg(long)]
    pub time: Option<String>,
    /// Cores per task; the worker runs that many runs at once.
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: u32,
    /// Memory per node, e.g. 4G or 500M (`sbatch --mem`).
    #[arg(long)]
    pub mem: Option<String>,
    /// Further sbatch options, e.g. '--account=proj --qos=short' (repeatable).
    #[arg(long, allow_hyphen_values = true)]
    pub extra_sbatch: Vec<String>,
    /// Print the batch script instead of writing and submitting it.
    #[arg(long)]
    pub dry_run: bool,
}

/// What goes into the batch script, every field already checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    pub uq: PathBuf,
    pub dir: PathBuf,
    pub study: String,
    pub n_runs: u64,
    pub tasks: u64,
    pub cpus_per_task: u32,
    pub partition: Option<String>,
    pub time: Option<String>,
    pub mem: Option<String>,
    /// One sbatch option per entry (`--account=proj`, `--qos short`).
    pub extra: Vec<String>,
}

/// The options `uq slurm` writes itself: given through `--extra-sbatch` they would break the
/// contract (one log per task, one worker per task) or duplicate a flag of ours.
const OURS: &[(&str, Option<char>, &str)] = &[
    ("array", Some('a'), "--tasks"),
    ("output", Some('o'), "nothing: logs go to DIR/slurm/"),
    ("error", Some('e'), "nothing: logs go to DIR/slurm/"),
    ("open-mode", None, "nothing: a requeued task appends to its log"),
    ("cpus-per-task", Some('c'), "--cpus-per-task"),
    ("partition", Some('p'), "--partition"),
    ("time", Some('t'), "--time"),
    ("mem", None, "--mem"),
    ("wrap", None, "nothing: uq writes the script"),
];

impl Job {
    /// The batch script: one `uq run DIR --worker` per array task.
    pub fn script(&self) -> String {
        let dir = self.dir.display();
        let mut s = String::from("#!/bin/sh\n");
        s += &format!(
            "# Written by `uq slurm` for the study {} ({} runs) in {dir}.\n\
             # Each array task is one worker claiming runs from that folder until none are left;\n\
             # `uq status {dir}` shows who runs what. Submit again to add workers.\n",
            self.study, self.n_runs
        );
        let mut opt = |o: String| s += &format!("#SBATCH {o}\n");
        opt(format!("--job-name=uq-{}", self.study));
        opt(format!("--array=0-{}", self.tasks - 1));
        opt("--ntasks=1".into());
        opt(format!("--cpus-per-task={}", self.cpus_per_task));
        opt(format!("--output={dir}/slurm/%A_%a.log"));
        opt("--open-mode=append".into());
        if let Some(p) = &self.partition {
            opt(format!("--partition={p}"));
        }
        if let Some(t) = &self.time {
            opt(format!("--time={t}"));
        }
        if let Some(m) = &self.mem {
            opt(format!("--mem={m}"));
        }
        for e in &self.extra {
            opt(e.clone());
        }
        // exec: the worker itself receives Slurm's SIGTERM (time limit, preemption, scancel).
        s += &format!("exec {} run {} --worker\n", sh_quote(&self.uq), sh_quote(&self.dir));
        s
    }
}

fn sh_quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

/// `[D-]HH:MM:SS`, `MM:SS` or `MM` (minutes), as sbatch reads them, and not zero.
pub fn check_time(t: &str) -> Result<(), InputError> {
    let bad = || InputError::new("--time", format!("{t:?} is not a time limit: use HH:MM:SS, D-HH:MM:SS or minutes, above zero"));
    let (days, clock) = match t.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, t),
    };
    let num = |s: &str| if !s.is_empty() && s.len() <= 6 && s.bytes().all(|b| b.is_ascii_digit()) { s.parse::<u64>().ok() } else { None };
    let parts: Vec<u64> = clock.split(':').map(num).collect::<Option<_>>().ok_or_else(bad)?;
    let d = days.map(|d| num(d).ok_or_else(bad)).transpose()?.unwrap_or(0);
    let secs = match (days.is_some(), parts.as_slice()) {
        (false, [m]) => m * 60,
        (false, [m, s]) if *s < 60 => m * 60 + s,
        (_, [h, m, s]) if *m < 60 && *s < 60 && (days.is_none() || *h < 24) => h * 3600 + m * 60 + s,
        (true, [h]) if *h < 24 => h * 3600,
        (true, [h, m]) if *h < 24 && *m < 60 => h * 3600 + m * 60,
        _ => return Err(bad()),
    };
    if d * 86_400 + secs == 0 {
        return Err(bad());
    }
    Ok(())
}

/// An integer with an optional K, M, G or T suffix, above zero (sbatch's default unit is MB).
pub fn check_mem(m: &str) -> Result<(), InputError> {
    let digits = m.strip_suffix(['K', 'M', 'G', 'T']).unwrap_or(m);
    match digits.parse::<u64>() {
        Ok(n) if n > 0 && digits.bytes().all(|b| b.is_ascii_digit()) => Ok(()),
        _ => Err(InputError::new("--mem", format!("{m:?} is not a memory size: use a whole number with an optional K, M, G or T suffix, e.g. 4G"))),
    }
}

/// Partition names: letters, digits, `-`, `_`, `.` and `,` between several.
pub fn check_partition(p: &str) -> Result<(), InputError> {
    if !p.is_empty() && p.bytes().all(|b| b.is_ascii_alphanumeric() || b"-_.,".contains(&b)) {
        Ok(())
    } else {
        Err(InputError::new("--partition", format!("{p:?} is not a partition name (letters, digits, - _ . and , between several)")))
    }
}

/// Splits `--extra-sbatch` values into one sbatch option each: a word not starting with `-` is
/// the value of the option before it (`--qos short`). Options uq writes itself are refused.
pub fn split_extra(values: &[String]) -> Result<Vec<String>, InputError> {
    let err = |m: String| InputError::new("--extra-sbatch", m);
    let mut out: Vec<String> = Vec::new();
    for v in values {
        if v.contains(['\n', '\r', '#']) {
            return Err(err(format!("{v:?}: sbatch options only, no newline or '#'")));
        }
        for word in v.split_whitespace() {
            if word.starts_with('-') {
                let name = word.trim_start_matches('-');
                let name = name.split('=').next().unwrap_or("");
                let long = word.starts_with("--");
                let short = if long { None } else { name.chars().next() };
                if let Some((_, _, use_)) = OURS.iter().find(|(l, s, _)| if long { *l == name } else { *s == short }) {
                    return Err(err(format!("{word}: uq slurm writes this option itself; use {use_}")));
                }
                out.push(word.to_string());
            } else if let Some(last) = out.last_mut() {
                last.push(' ');
                last.push_str(word);
            } else {
                return Err(err(format!("{v:?}: must start with an option (e.g. --account=proj)")));
            }
        }
    }
    Ok(out)
}

/// Checks every flag and the folder; nothing is written.
fn job(args: &Args) -> anyhow::Result<Job> {
    let results = Results::open(&args.dir)?;
    let m = &results.manifest;
    let chunks = m.n_runs.div_ceil(m.claim_chunk.max(1));
    if args.tasks == 0 || args.tasks > chunks {
        return Err(InputError::new(
            "--tasks",
            format!(
                "{} is outside the allowed range [1, {chunks}]: the study has {} runs in {chunks} claims of {} (more tasks would find nothing to do)",
                args.tasks, m.n_runs, m.claim_chunk
            ),
        )
        .into());
    }
    if args.cpus_per_task == 0 {
        return Err(InputError::new("--cpus-per-task", "0 is outside the allowed range [1, inf)").into());
    }
    if let Some(p) = &args.partition {
        check_partition(p)?;
    }
    if let Some(t) = &args.time {
        check_time(t)?;
    }
    if let Some(mem) = &args.mem {
        check_mem(mem)?;
    }
    let extra = split_extra(&args.extra_sbatch)?;
    let dir = results.dir.canonicalize()?;
    if dir.to_string_lossy().contains(|c: char| c.is_whitespace() || c == '%') {
        return Err(InputError::new(
            "DIR",
            format!("{}: a results folder for Slurm must have no blank or '%' in its path (sbatch reads them in --output)", dir.display()),
        )
        .into());
    }
    Ok(Job {
        uq: std::env::current_exe()?.canonicalize()?,
        dir,
        study: m.study.clone(),
        n_runs: m.n_runs,
        tasks: args.tasks,
        cpus_per_task: args.cpus_per_task,
        partition: args.partition.clone(),
        time: args.time.clone(),
        mem: args.mem.clone(),
        extra,
    })
}


pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let job = job(&args)?;
    if args.dry_run {
        print!("{}", job.script());
        return Ok(ExitCode::SUCCESS);
    }
    let results = Results::open(&job.dir)?;
    let mut index = PartIndex::default();
    index.refresh(&results.runs_dir())?;
    let recorded = index.latest.len() as u64;
    if recorded >= job.n_runs {
        println!("nothing to submit: all {} runs of {} are recorded (`uq status {}`)", job.n_runs, job.study, job.dir.display());
        return Ok(ExitCode::SUCCESS);
    }
    let sbatch = "sbatch";
    let slurm_dir = job.dir.join("slurm");
    std::fs::create_dir_all(&slurm_dir)?;
    let script = slurm_dir.join("array.sbatch");
    crate::results::atomic::write(&script, job.script().as_bytes(), crate::results::atomic::Durability::Synced)?;
    let out = Command::new(sbatch).arg("--parsable").arg(&script).output().map_err(|e| {
        anyhow::anyhow!(
            "cannot start {}: {e} (run this on a Slurm login node, or use --dry-run to print the script; it is in {})",
            sbatch,
            script.display()
        )
    })?;
    if !out.status.success() {
        anyhow::bail!(
            "sbatch refused {}: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let id = stdout.trim().split(';').next().unwrap_or("").to_string();
    println!("{id}");
    eprintln!(
        "submitted job array {id}: {} tasks over the {} unrecorded runs of {}; logs in {}/, progress: uq status {}",
        job.tasks,
        job.n_runs - recorded,
        job.study,
        slurm_dir.display(),
        job.dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_as_sbatch_reads_them() {
        for ok in ["01:00:00", "30", "5:30", "2-00:00:00", "1-12", "1-12:30", "100:00:00"] {
            assert!(check_time(ok).is_ok(), "{ok}");
        }
        for bad in ["", "0", "00:00:00", "1:60:00", "1:00:61", "1-24:00:00", "x", "1:2:3:4", "-1", "1h"] {
            assert!(check_time(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn memory_sizes() {
        for ok in ["4G", "500M", "4000", "1T", "64K"] {
            assert!(check_mem(ok).is_ok(), "{ok}");
        }
        for bad in ["", "0", "0G", "4GB", "-1G", "4.5G", "G"] {
            assert!(check_mem(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn extra_options_one_per_line_and_ours_refused() {
        let v = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(
            split_extra(&v(&["--account=proj --qos short", "-N 1"])).unwrap(),
            vec!["--account=proj", "--qos short", "-N 1"]
        );
        for bad in ["--array=0-3", "-a 1", "--output=x", "-o x", "--time=1", "proj", "--x\n#SBATCH --y", "--cpus-per-task=2"] {
            let e = split_extra(&v(&[bad])).unwrap_err();
            assert_eq!(e.field, "--extra-sbatch", "{bad}");
        }
    }

    #[test]
    fn the_script_runs_one_worker_per_task_with_its_log_under_the_folder() {
        let job = Job {
            uq: "/opt/uq/bin/uq".into(),
            dir: "/shared/it's/results/s".into(),
            study: "s".into(),
            n_runs: 10,
            tasks: 4,
            cpus_per_task: 2,
            partition: Some("short".into()),
            time: Some("01:00:00".into()),
            mem: None,
            extra: vec!["--qos short".into()],
        };
        let s = job.script();
        let lines: Vec<&str> = s.lines().filter(|l| l.starts_with("#SBATCH")).collect();
        assert_eq!(
            lines,
            [
                "#SBATCH --job-name=uq-s",
                "#SBATCH --array=0-3",
                "#SBATCH --ntasks=1",
                "#SBATCH --cpus-per-task=2",
                "#SBATCH --output=/shared/it's/results/s/slurm/%A_%a.log",
                "#SBATCH --open-mode=append",
                "#SBATCH --partition=short",
                "#SBATCH --time=01:00:00",
                "#SBATCH --qos short",
            ]
        );
        assert!(s.starts_with("#!/bin/sh\n"));
        assert!(s.ends_with("exec '/opt/uq/bin/uq' run '/shared/it'\\''s/results/s' --worker\n"), "{s}");
    }
}
