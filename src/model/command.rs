//! The `command` model: any simulator (LAMMPS, LIGGGHTS, Yade, a script) run as an external
//! program, one run per fresh working folder.
//!
//! A study's `[command]` table names template files (rendered with `{placeholder}`s into the run
//! folder), files copied verbatim, the command line(s) to run there, and how each output is read
//! back (a JSON file, a `key = value` file, or a regular expression on stdout or a file).
//! Placeholders are the study's inputs, constant `values`, the numbers of a `scene` file, the
//! run's seeds and id, and values derived by the engine's own functions (`pp.mu_s`, the
//! Schwager-Poeschel damping ratio, the deformability stiffness, `dt`), so both codes get the same
//! physics from one source. The reference is `docs/external.md`.
//!
//! Everything a run needs is read when the model is built, so a bad template, a missing program
//! or an unknown placeholder is refused before any run starts; [`CommandModel::freeze`] writes
//! those bytes into the results folder so `uq run` uses what was planned.

use super::{Model, RunContext, RunInputs, RunOutput, Status};
use crate::dem::material::{MaterialTable, PairLaw};
use crate::dem::restitution::{damping_from_restitution, DampingRelation};
use crate::dem::timestep::{timing, TimeStep};
use crate::dem::{ContactParams, ParticleSpec, Particles, Stiffness, Vec3};
use crate::error::{nearest, InputError};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fs;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The folder (inside a results folder) that holds the frozen templates, files and scene.
pub const FROZEN_DIR: &str = "command";
/// The folder (inside a results folder) that holds the per-run working folders.
pub const RUNS_DIR: &str = "command-runs";

/// The contact types whose derived values uq computes.
const CONTACT_TYPES: [&str; 2] = ["pp", "pw"];

/// The `[command]` table of a study file, as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCommand {
    /// One command line (`["lmp", "-in", "in.deck"]`) or several run in order.
    run: RunLines,
    #[serde(default)]
    templates: Vec<String>,
    #[serde(default)]
    files: Vec<String>,
    /// A scene file whose numbers become placeholders (`{box.length}`), under the study's inputs.
    #[serde(default)]
    scene: Option<String>,
    #[serde(default)]
    values: BTreeMap<String, f64>,
    /// A file name: uq's own initial placement of the scene for the run's placement seed, as a
    /// LAMMPS text dump, so both codes start from the same spheres.
    #[serde(default)]
    placement: Option<String>,
    outputs: BTreeMap<String, OutputSpec>,
    #[serde(default)]
    primary: Vec<String>,
    /// Where the run's status comes from (`ok`, `no_heap`, ...); else `ok` when every command exits 0.
    #[serde(default)]
    status: Option<OutputSpec>,
    #[serde(default)]
    timeout_s: Option<f64>,
    #[serde(default)]
    keep: Keep,
    #[serde(default = "default_keep_max")]
    keep_max: usize,
    #[serde(default = "default_max_run_mb")]
    max_run_mb: f64,
    #[serde(default = "default_stderr_lines")]
    stderr_lines: usize,
    #[serde(default)]
    damping_relation: DampingRelation,
}

fn default_keep_max() -> usize {
    20
}
fn default_max_run_mb() -> f64 {
    1024.0
}
fn default_stderr_lines() -> usize {
    10
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum RunLines {
    One(Vec<String>),
    Many(Vec<Vec<String>>),
}

/// Which run folders survive their run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Keep {
    /// Failed runs only (up to `keep_max` folders), for a post-mortem.
    #[default]
    Failed,
    /// Every run (still up to `keep_max` folders).
    Always,
    /// None.
    Never,
}

/// How one output is read, as written: exactly one of `json`, `key_value`, `regex`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSpec {
    #[serde(default)]
    json: Option<String>,
    #[serde(default)]
    key_value: Option<String>,
    #[serde(default)]
    regex: Option<String>,
    /// For `regex`: the file searched (default: the commands' stdout).
    #[serde(default)]
    file: Option<String>,
    /// For `json` (a dotted path) and `key_value`: the key (default: the output's name).
    #[serde(default)]
    key: Option<String>,
}

/// A validated output reader.
#[derive(Debug, Clone)]
enum Reader {
    Json { file: String, path: Vec<String> },
    KeyValue { file: String, key: String },
    /// The last match's first capture group (a log prints a value many times; the last is final).
    Regex { file: Option<String>, re: regex::Regex, pattern: String },
}

/// A piece of a template: literal text or a placeholder.
#[derive(Debug, Clone, PartialEq)]
enum Piece {
    Text(String),
    /// A placeholder and the line it is on (for errors).
    Slot(String, usize),
}

#[derive(Debug, Clone)]
struct Template {
    /// The file name in the run folder.
    name: String,
    pieces: Vec<Piece>,
}

/// The `command` model of one study.
#[derive(Debug)]
pub struct CommandModel {
    study_file: PathBuf,
    inputs: Vec<String>,
    /// Scene numbers, then `values`, by name (inputs override both per run).
    base: BTreeMap<String, f64>,
    templates: Vec<Template>,
    /// Files copied verbatim: (name in the run folder, bytes).
    files: Vec<(String, Vec<u8>)>,
    /// Every file read, by the path written in the study (what [`CommandModel::freeze`] writes).
    sources: BTreeMap<String, Vec<u8>>,
    lines: Vec<Vec<Vec<Piece>>>,
    placement: Option<String>,
    /// Resolved programs (argv[0]) of each line.
    programs: Vec<PathBuf>,
    outputs: Vec<(String, Reader)>,
    primary: Vec<String>,
    status: Option<Reader>,
    timeout: Option<Duration>,
    keep: Keep,
    keep_max: usize,
    max_run_bytes: u64,
    stderr_lines: usize,
    relation: DampingRelation,
    /// Run folders kept so far by this process (bounded by `keep_max`).
    kept: AtomicUsize,
}

impl CommandModel {
    /// Builds the model of a study's `[command]` table, reading templates, files and the scene
    /// relative to `study_file`'s folder; `inputs` are the names the study defines.
    pub fn from_study(table: &toml::Value, study_file: &Path, inputs: &[String]) -> Result<Self, InputError> {
        let dir = study_file.parent().unwrap_or(Path::new(".")).to_path_buf();
        Self::build(table, study_file, inputs, &|written: &str| dir.join(written))
    }

    /// Builds the model from a results folder written by [`CommandModel::freeze`]: the frozen
    /// study file `study_file` and its files under `<results>/command/`.
    pub fn from_frozen(table: &toml::Value, study_file: &Path, inputs: &[String]) -> Result<Self, InputError> {
        let dir = study_file.parent().unwrap_or(Path::new(".")).join(FROZEN_DIR);
        Self::build(table, study_file, inputs, &|written: &str| dir.join(frozen_name(written)))
    }

    /// Writes every file the model read into `<results_dir>/command/`, so a run uses the bytes
    /// that were planned even if the originals change.
    pub fn freeze(&self, results_dir: &Path) -> anyhow::Result<()> {
        let dir = results_dir.join(FROZEN_DIR);
        fs::create_dir_all(&dir)?;
        for (name, bytes) in self.frozen_files() {
            crate::results::atomic::write(&dir.join(&name), bytes, crate::results::atomic::Durability::Synced)?;
        }
        Ok(())
    }

    /// The bytes of every file the model read, by the path written in the study (for hashing).
    pub fn sources(&self) -> &BTreeMap<String, Vec<u8>> {
        &self.sources
    }

    /// The files [`CommandModel::freeze`] writes: (name under `command/`, bytes), in name order.
    pub fn frozen_files(&self) -> BTreeMap<String, &[u8]> {
        self.sources.iter().map(|(written, bytes)| (frozen_name(written), bytes.as_slice())).collect()
    }

    fn build(
        table: &toml::Value,
        study_file: &Path,
        inputs: &[String],
        resolve: &dyn Fn(&str) -> PathBuf,
    ) -> Result<Self, InputError> {
        let err = |field: &str, msg: String| InputError::new(format!("command.{field}"), msg).in_file(study_file);
        let raw: RawCommand = table
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| err("", e.message().trim().replace('\n', " ")).field_trimmed())?;

        let mut sources: BTreeMap<String, Vec<u8>> = BTreeMap::new();
        let mut read = |field: &str, written: &str| -> Result<Vec<u8>, InputError> {
            if let Some(b) = sources.get(written) {
                return Ok(b.clone());
            }
            let path = resolve(written);
            let bytes = fs::read(&path).map_err(|e| {
                err(field, format!("cannot read {} ({e}); expected a file path relative to the study file", path.display()))
            })?;
            sources.insert(written.to_string(), bytes.clone());
            Ok(bytes)
        };

        let mut base = BTreeMap::new();
        if let Some(scene) = &raw.scene {
            let text = String::from_utf8(read("scene", scene)?)
                .map_err(|_| err("scene", format!("{scene} is not UTF-8 text; expected a TOML scene file")))?;
            let value: toml::Table = text
                .parse()
                .map_err(|e: toml::de::Error| err("scene", format!("{scene}: {}", e.message().trim())))?;
            flatten_numbers(&value, "", &mut base);
        }
        for (k, v) in &raw.values {
            base.insert(k.clone(), *v);
        }

        let mut names_in_run: Vec<String> = raw.placement.iter().cloned().collect();
        let mut templates = Vec::new();
        for written in &raw.templates {
            let text = String::from_utf8(read("templates", written)?)
                .map_err(|_| err("templates", format!("{written} is not UTF-8 text; expected a text template")))?;
            let pieces = parse_template(&text).map_err(|m| err("templates", format!("{written}: {m}")))?;
            let name = file_name(written).ok_or_else(|| err("templates", format!("{written:?} names no file")))?;
            names_in_run.push(name.clone());
            templates.push(Template { name, pieces });
        }
        let mut files = Vec::new();
        for written in &raw.files {
            let bytes = read("files", written)?;
            let name = file_name(written).ok_or_else(|| err("files", format!("{written:?} names no file")))?;
            names_in_run.push(name.clone());
            files.push((name, bytes));
        }
        if let Some(dup) = names_in_run.iter().enumerate().find(|(i, n)| names_in_run[..*i].contains(n)).map(|(_, n)| n) {
            return Err(err("files", format!("two templates or files are both named {dup} in the run folder; expected distinct file names")));
        }

        let lines: Vec<Vec<String>> = match raw.run {
            RunLines::One(l) => vec![l],
            RunLines::Many(ls) => ls,
        };
        if lines.is_empty() || lines.iter().any(|l| l.is_empty()) {
            return Err(err("run", "expected a command line as an array of strings, e.g. [\"lmp\", \"-in\", \"in.deck\"]".into()));
        }
        let mut programs = Vec::new();
        let mut parsed_lines = Vec::new();
        for line in &lines {
            let program = &line[0];
            if program.contains('{') {
                return Err(err("run", format!("the program {program:?} may not contain a placeholder; expected a fixed program name")));
            }
            programs.push(find_program(program, &names_in_run).map_err(|m| err("run", m))?);
            let args = line
                .iter()
                .map(|a| parse_template(a).map_err(|m| err("run", format!("argument {a:?}: {m}"))))
                .collect::<Result<Vec<_>, _>>()?;
            parsed_lines.push(args);
        }

        if raw.outputs.is_empty() {
            return Err(err("outputs", "expected at least one output, e.g. angle_deg = { json = \"angle.json\" }".into()));
        }
        let mut outputs = Vec::new();
        for (name, spec) in &raw.outputs {
            outputs.push((name.clone(), reader(spec, name).map_err(|m| err(&format!("outputs.{name}"), m))?));
        }
        let status = raw.status.as_ref().map(|s| reader(s, "status").map_err(|m| err("status", m))).transpose()?;
        for p in &raw.primary {
            if !raw.outputs.contains_key(p) {
                return Err(err("primary", format!("{p} is not an output; expected one of {}", join_keys(&raw.outputs))));
            }
        }
        if let Some(t) = raw.timeout_s {
            if !(t > 0.0 && t.is_finite()) {
                return Err(err("timeout_s", format!("{t} is outside the allowed range (0, inf) s")));
            }
        }
        if raw.max_run_mb.is_nan() || raw.max_run_mb <= 0.0 {
            return Err(err("max_run_mb", format!("{} is outside the allowed range (0, inf) MB", raw.max_run_mb)));
        }

        let model = CommandModel {
            study_file: study_file.to_path_buf(),
            inputs: inputs.to_vec(),
            base,
            templates,
            files,
            sources,
            lines: parsed_lines,
            placement: raw.placement,
            programs,
            outputs,
            primary: raw.primary,
            status,
            timeout: raw.timeout_s.map(Duration::from_secs_f64),
            keep: raw.keep,
            keep_max: raw.keep_max,
            max_run_bytes: (raw.max_run_mb * 1e6) as u64,
            stderr_lines: raw.stderr_lines,
            relation: raw.damping_relation,
            kept: AtomicUsize::new(0),
        };
        model.check_placeholders()?;
        if model.placement.is_some() {
            let defined = |n: &str| model.base.contains_key(n) || model.inputs.iter().any(|i| i == n);
            if let Some(missing) = PLACEMENT_NEEDS.iter().find(|n| !defined(n)) {
                return Err(err("placement", format!("uq's placement needs {missing}; expected a scene (command.scene) or command.values that define {}", PLACEMENT_NEEDS.join(", "))));
            }
        }
        Ok(model)
    }

    /// Every placeholder must name something the study defines or uq derives from it.
    fn check_placeholders(&self) -> Result<(), InputError> {
        let known = self.known_names();
        let mut uses: Vec<(&str, String, &str)> = Vec::new();
        for t in &self.templates {
            for p in &t.pieces {
                if let Piece::Slot(s, line) = p {
                    uses.push(("templates", format!("{} line {line}", t.name), s));
                }
            }
        }
        for line in &self.lines {
            for arg in line {
                for p in arg {
                    if let Piece::Slot(s, _) = p {
                        uses.push(("run", "the command line".into(), s));
                    }
                }
            }
        }
        for (field, place, slot) in uses {
            if known.iter().any(|k| k == slot) {
                continue;
            }
            let message = match self.missing_for_derived(slot) {
                Some(missing) => format!(
                    "{place}: {{{slot}}} is derived from {missing}, which the study does not define (add it to [inputs], command.values or the scene)"
                ),
                None => {
                    let hint = nearest(slot, known.iter().map(String::as_str))
                        .map(|n| format!("; did you mean {n}?"))
                        .unwrap_or_default();
                    format!("{place}: {{{slot}}} names no input of the study{hint} (expected an input, a command value, a scene field, a derived value or seed, placement_seed, run_id)")
                }
            };
            return Err(InputError::new(format!("command.{field}"), message).in_file(&self.study_file));
        }
        Ok(())
    }

    /// Names a placeholder may use.
    fn known_names(&self) -> Vec<String> {
        let mut names: Vec<String> = SPECIALS.iter().map(|s| s.to_string()).collect();
        names.extend(self.base.keys().cloned());
        names.extend(self.inputs.iter().cloned());
        let defined = |n: &str| self.base.contains_key(n) || self.inputs.iter().any(|i| i == n);
        for p in CONTACT_TYPES {
            if contact_needs(p).iter().all(|n| defined(n)) && stiffness_defined(p, &defined) {
                names.extend(CONTACT_DERIVED.iter().map(|d| format!("{p}.{d}")));
            }
        }
        if particle_needs().iter().all(|n| defined(n)) {
            names.extend(["particles.radius", "particles.mass"].map(String::from));
        }
        if names.iter().any(|n| n == "pp.kn") && names.iter().any(|n| n == "pw.kn") {
            names.extend(GLOBAL_DERIVED.iter().map(|s| s.to_string()));
        }
        names
    }

    /// For a derived placeholder whose sources are not all defined, the first missing one.
    fn missing_for_derived(&self, slot: &str) -> Option<String> {
        let defined = |n: &str| self.base.contains_key(n) || self.inputs.iter().any(|i| i == n);
        let mut needs: Vec<String> = Vec::new();
        if let Some((p, d)) = slot.split_once('.') {
            if CONTACT_TYPES.contains(&p) && CONTACT_DERIVED.contains(&d) {
                needs.extend(contact_needs(p));
                if !stiffness_defined(p, &defined) {
                    needs.push("stiffness.youngs_modulus".into());
                }
            } else if slot == "particles.radius" || slot == "particles.mass" {
                needs.extend(particle_needs().iter().map(|s| s.to_string()));
            }
        }
        if GLOBAL_DERIVED.contains(&slot) {
            for p in CONTACT_TYPES {
                needs.extend(contact_needs(p));
                if !stiffness_defined(p, &defined) {
                    needs.push("stiffness.youngs_modulus".into());
                }
            }
        }
        needs.into_iter().find(|n| !defined(n))
    }

    /// Every placeholder's value for one run.
    fn values(&self, inputs: &RunInputs, run_id: u64, run_dir: &Path) -> Result<BTreeMap<String, String>, String> {
        let mut nums = self.base.clone();
        for (n, v) in inputs.names.iter().zip(inputs.values) {
            nums.insert(n.clone(), *v);
        }
        derive(&mut nums, self.relation)?;
        let mut out: BTreeMap<String, String> = nums.into_iter().map(|(k, v)| (k, format_number(v))).collect();
        let s = inputs.seeds;
        out.insert("seed".into(), s.run.to_string());
        out.insert("placement_seed".into(), s.placement.to_string());
        out.insert("seed31".into(), seed31(s.run).to_string());
        out.insert("placement_seed31".into(), seed31(s.placement).to_string());
        out.insert("run_id".into(), run_id.to_string());
        out.insert("run_dir".into(), std::path::absolute(run_dir).unwrap_or_else(|_| run_dir.to_path_buf()).display().to_string());
        Ok(out)
    }

    fn run_dir(&self, ctx: &RunContext, run_id: u64) -> PathBuf {
        // The cache folder is `<results>/cache`: run folders go beside it, under the results folder.
        let root = match ctx.cache_dir.and_then(Path::parent) {
            Some(results) => results.join(RUNS_DIR),
            None => std::env::temp_dir().join(format!("uq-{RUNS_DIR}-{}", std::process::id())),
        };
        root.join(format!("run-{run_id:06}"))
    }

    fn execute(&self, inputs: &RunInputs, ctx: &RunContext, run_id: u64, dir: &Path) -> Result<RunOutput, RunFailure> {
        let values = self.values(inputs, run_id, dir).map_err(|m| RunFailure::failed(format!("run {run_id}: {m}")))?;
        // A fresh folder: whatever a killed earlier attempt left there goes.
        let _ = fs::remove_dir_all(dir);
        fs::create_dir_all(dir).map_err(|e| RunFailure::failed(format!("run {run_id}: cannot create {}: {e}", dir.display())))?;
        for t in &self.templates {
            let text = render(&t.pieces, &values);
            fs::write(dir.join(&t.name), text)
                .map_err(|e| RunFailure::failed(format!("run {run_id}: cannot write {}: {e}", t.name)))?;
        }
        if let Some(name) = &self.placement {
            let text = placement_dump(&values_numbers(&values), inputs.seeds.placement).map_err(|m| RunFailure::failed(format!("run {run_id}: {m}")))?;
            fs::write(dir.join(name), text).map_err(|e| RunFailure::failed(format!("run {run_id}: cannot write {name}: {e}")))?;
        }
        for (name, bytes) in &self.files {
            fs::write(dir.join(name), bytes).map_err(|e| RunFailure::failed(format!("run {run_id}: cannot write {name}: {e}")))?;
            copy_mode(name, dir);
        }
        let start = Instant::now();
        let deadline = [ctx.deadline, self.timeout.map(|t| start + t)].into_iter().flatten().min();
        for (program, line) in self.programs.iter().zip(&self.lines) {
            let args: Vec<String> = line[1..].iter().map(|a| render(a, &values)).collect();
            let shown = std::iter::once(line_program(line)).chain(args.iter().cloned()).collect::<Vec<_>>().join(" ");
            let end = self.supervise(program, &args, dir, ctx, deadline)?;
            if let Some(why) = end.failure() {
                // Some codes (LAMMPS) report errors on stdout: its tail stands in for an empty stderr.
                let (stream, tail) = ["stderr", "stdout"]
                    .iter()
                    .map(|s| (*s, tail_lines(&dir.join(format!("{s}.txt")), self.stderr_lines)))
                    .find(|(_, t)| !t.is_empty())
                    .unwrap_or(("stderr", String::new()));
                let status = if end == Ended::Deadline || end == Ended::Cancelled { Status::Timeout } else { Status::Failed };
                let mut m = format!("run {run_id}: `{shown}` {why}");
                if !tail.is_empty() {
                    m.push_str(&format!("; {stream} tail:\n{tail}"));
                }
                return Err(RunFailure { status, message: m, outputs: Vec::new() });
            }
        }
        let mut outputs = Vec::new();
        let mut problems = Vec::new();
        for (name, r) in &self.outputs {
            match read_output(r, dir).and_then(|s| parse_number(&s).ok_or(format!("{s:?} is not a number"))) {
                Ok(v) => outputs.push((name.clone(), v)),
                Err(m) => {
                    outputs.push((name.clone(), f64::NAN));
                    problems.push(format!("output {name}: {} ({m}; expected {})", r.source(), r.expected()));
                }
            }
        }
        if !problems.is_empty() {
            return Err(RunFailure::failed(format!("run {run_id}: cannot read {}", problems.join("; "))).with_outputs(outputs));
        }
        let status = match &self.status {
            None => Status::Ok,
            Some(r) => {
                let s = read_output(r, dir).map_err(|m| {
                    RunFailure::failed(format!("run {run_id}: cannot read the status from {} ({m}; expected {})", r.source(), r.expected()))
                        .with_outputs(outputs.clone())
                })?;
                let s = s.trim().trim_matches('"');
                Status::parse(s).ok_or_else(|| {
                    RunFailure::failed(format!(
                        "run {run_id}: status {s:?} read from {} is not one of ok, not_settled, no_heap, unstable, timeout, failed",
                        r.source()
                    ))
                    .with_outputs(outputs.clone())
                })?
            }
        };
        let message = if status == Status::Ok { String::new() } else { format!("run {run_id}: the command reported {}", status.as_str()) };
        Ok(RunOutput { status, message, outputs })
    }

    /// Runs one command line to its end, the deadline, a cancel or the disk bound.
    fn supervise(
        &self,
        program: &Path,
        args: &[String],
        dir: &Path,
        ctx: &RunContext,
        deadline: Option<Instant>,
    ) -> Result<Ended, RunFailure> {
        let open = |name: &str| {
            fs::OpenOptions::new().create(true).append(true).open(dir.join(name)).map_err(|e| RunFailure::failed(format!("cannot open {name}: {e}")))
        };
        let mut cmd = Command::new(program);
        cmd.args(args).current_dir(dir).stdin(Stdio::null()).stdout(open("stdout.txt")?).stderr(open("stderr.txt")?);
        own_process_group(&mut cmd);
        let mut child = cmd.spawn().map_err(|e| RunFailure::failed(format!("cannot start {}: {e}", program.display())))?;
        let mut next_disk_check = Instant::now();
        let mut pause = Duration::from_millis(2);
        loop {
            match crate::cpu_time::try_wait(&mut child) {
                Ok(Some(status)) => return Ok(Ended::Exited(status)),
                Ok(None) => {}
                Err(e) => {
                    kill(&mut child);
                    return Err(RunFailure::failed(format!("cannot wait for {}: {e}", program.display())));
                }
            }
            if ctx.cancel.load(Ordering::Relaxed) {
                kill(&mut child);
                return Ok(Ended::Cancelled);
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                kill(&mut child);
                return Ok(Ended::Deadline);
            }
            if Instant::now() >= next_disk_check {
                let used = dir_bytes(dir);
                if used > self.max_run_bytes {
                    kill(&mut child);
                    return Ok(Ended::Disk(used));
                }
                next_disk_check = Instant::now() + Duration::from_millis(500);
            }
            std::thread::sleep(pause);
            pause = (pause * 2).min(Duration::from_millis(50));
        }
    }

    /// Keeps or deletes a finished run's folder; says where a kept one is.
    fn settle_dir(&self, dir: &Path, ok: bool) -> Option<String> {
        let wanted = match self.keep {
            Keep::Always => true,
            Keep::Failed => !ok,
            Keep::Never => false,
        };
        if wanted && self.kept.fetch_add(1, Ordering::Relaxed) < self.keep_max {
            return Some(format!("run folder kept: {}", dir.display()));
        }
        let _ = fs::remove_dir_all(dir);
        wanted.then(|| format!("run folder deleted: keep_max = {} folders already kept", self.keep_max))
    }
}

/// How one command line ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ended {
    Exited(ExitStatus),
    Deadline,
    Cancelled,
    Disk(u64),
}

impl Ended {
    fn failure(self) -> Option<String> {
        match self {
            Ended::Exited(s) if s.success() => None,
            Ended::Exited(s) => Some(match (s.code(), signal_of(&s)) {
                (Some(c), _) => format!("exited with status {c}"),
                (None, Some(sig)) => format!("was killed by signal {sig}"),
                (None, None) => "ended abnormally".into(),
            }),
            Ended::Deadline => Some("was killed at the run's time limit".into()),
            Ended::Cancelled => Some("was stopped (cancelled)".into()),
            Ended::Disk(b) => Some(format!("was killed: its run folder reached {:.1} MB, above max_run_mb", b as f64 / 1e6)),
        }
    }
}

struct RunFailure {
    status: Status,
    message: String,
    outputs: Vec<(String, f64)>,
}

impl RunFailure {
    fn failed(message: String) -> Self {
        RunFailure { status: Status::Failed, message, outputs: Vec::new() }
    }
    fn with_outputs(mut self, outputs: Vec<(String, f64)>) -> Self {
        self.outputs = outputs;
        self
    }
}

impl Model for CommandModel {
    fn input_names(&self) -> Vec<String> {
        self.inputs.clone()
    }

    fn output_names(&self) -> Vec<String> {
        self.outputs.iter().map(|(n, _)| n.clone()).collect()
    }

    fn primary_outputs(&self) -> Vec<String> {
        if self.primary.is_empty() { self.output_names() } else { self.primary.clone() }
    }

    fn evaluate(&self, inputs: &RunInputs, ctx: &RunContext) -> RunOutput {
        let run_id = inputs.run_id;
        let dir = self.run_dir(ctx, run_id);
        let result = self.execute(inputs, ctx, run_id, &dir);
        let ok = matches!(&result, Ok(o) if o.status == Status::Ok);
        let mut out = match result {
            Ok(o) => o,
            Err(f) => {
                let mut outputs = f.outputs;
                if outputs.is_empty() {
                    outputs = self.outputs.iter().map(|(n, _)| (n.clone(), f64::NAN)).collect();
                }
                RunOutput { status: f.status, message: f.message, outputs }
            }
        };
        if let Some(note) = self.settle_dir(&dir, ok) {
            out.message = if out.message.is_empty() { note } else { format!("{} ({note})", out.message) };
        }
        out
    }
}

// ---------------------------------------------------------------- placeholders and derived values

/// Placeholders every run has.
const SPECIALS: [&str; 6] = ["seed", "placement_seed", "seed31", "placement_seed31", "run_id", "run_dir"];
/// Derived per contact type `pp`/`pw`.
const CONTACT_DERIVED: [&str; 8] = ["mu_s", "mu_d", "damping_ratio", "kn", "kt", "cn", "gamma_n", "m_star"];
/// Derived from both contact types (the engine's time step).
const GLOBAL_DERIVED: [&str; 3] = ["dt", "t_c", "dt_critical"];

fn contact_needs(p: &str) -> Vec<String> {
    let mut v: Vec<String> = ["restitution", "static_friction_deg", "dynamic_friction_deg"].iter().map(|f| format!("{p}.{f}")).collect();
    v.extend(particle_needs().iter().map(|s| s.to_string()));
    v
}

fn particle_needs() -> [&'static str; 2] {
    ["particles.diameter", "particles.density"]
}

/// `K_n` comes from `stiffness.kn_<p>` (when > 0) or `stiffness.youngs_modulus`.
fn stiffness_defined(p: &str, defined: &dyn Fn(&str) -> bool) -> bool {
    defined("stiffness.youngs_modulus") || defined(&format!("stiffness.kn_{p}"))
}

/// Adds the derived values to `nums`, computed by the engine's own functions: the material
/// table (`mu = tan`, damping ratio by the chosen relation, `K_n` by the deformability relation
/// or given directly, `C_n = 2 eta sqrt(m* K_n)`) and the time step (`dt = t_c / n_c`).
fn derive(nums: &mut BTreeMap<String, f64>, relation: DampingRelation) -> Result<(), String> {
    let get = |n: &str| nums.get(n).copied();
    let (Some(d), Some(rho)) = (get("particles.diameter"), get("particles.density")) else { return Ok(()) };
    let spec = ParticleSpec::new(Vec3::ZERO, 0.5 * d, rho);
    spec.validate(0).map_err(|e| format!("particles: {e}"))?;
    let (r, m) = (spec.radius, spec.mass());
    let mut derived = vec![("particles.radius".to_string(), r), ("particles.mass".to_string(), m)];
    let mut laws = Vec::new();
    for p in CONTACT_TYPES {
        let field = |f: &str| get(&format!("{p}.{f}"));
        let (Some(e), Some(s), Some(dy)) = (field("restitution"), field("static_friction_deg"), field("dynamic_friction_deg")) else {
            continue;
        };
        let stiffness = match (get(&format!("stiffness.kn_{p}")), get("stiffness.youngs_modulus")) {
            (Some(k), _) if k > 0.0 => Stiffness::Direct(k),
            (_, Some(y)) => Stiffness::YoungsModulus(y),
            _ => continue,
        };
        let mut params = ContactParams::new(e, s, dy, stiffness);
        params.damping_relation = relation;
        if let Some(rk) = get("stiffness.tangential_ratio") {
            params.stiffness_ratio = rk;
        }
        // The engine's own table, built for this contact type alone.
        let table = MaterialTable::new(&params, &params).map_err(|e| e.to_string().replacen("pw.", &format!("{p}."), 1).replacen("pp.", &format!("{p}."), 1))?;
        let law: PairLaw = table.pp;
        debug_assert_eq!(law.eta, damping_from_restitution(e, relation));
        let (phys, m_star) = if p == "pp" { (table.pp_physics(r, m, r, m), 0.5 * m) } else { (table.pw_physics(r, m), m) };
        derived.extend([
            (format!("{p}.mu_s"), law.mu_s),
            (format!("{p}.mu_d"), law.mu_d),
            (format!("{p}.damping_ratio"), law.eta),
            (format!("{p}.kn"), phys.kn),
            (format!("{p}.kt"), law.r_k * phys.kn),
            (format!("{p}.cn"), phys.cn),
            (format!("{p}.gamma_n"), phys.cn / m_star),
            (format!("{p}.m_star"), m_star),
        ]);
        laws.push((p, params));
    }
    if let [(_, pp), (_, pw)] = laws.as_slice() {
        let table = MaterialTable::new(pp, pw).map_err(|e| e.to_string())?;
        let particles = Particles::from_specs(&[spec]);
        let choice = match (get("time.dt"), get("time.steps_per_collision")) {
            (Some(dt), _) if dt > 0.0 => TimeStep::Fixed(dt),
            (_, Some(n)) => TimeStep::CollisionFraction(n),
            _ => TimeStep::default(),
        };
        let t = timing(choice, &table, &particles, false).map_err(|e| format!("time step: {e}"))?;
        derived.extend([("dt".to_string(), t.dt), ("t_c".to_string(), t.t_c), ("dt_critical".to_string(), t.dt_critical)]);
    }
    nums.extend(derived);
    Ok(())
}

/// The scene fields uq's initial placement is made from.
const PLACEMENT_NEEDS: [&str; 6] =
    ["particles.count", "particles.diameter", "box.length", "box.width", "fill.top", "placement.max_attempts"];

fn values_numbers(values: &BTreeMap<String, String>) -> BTreeMap<String, f64> {
    values.iter().filter_map(|(k, v)| v.parse().ok().map(|x| (k.clone(), x))).collect()
}

/// uq's own initial placement (the scene's fill: random sequential, seeded by the placement
/// seed) as a LAMMPS text dump (`read_dump FILE 0 x y z box no add keep`). Numbers are written
/// to round-trip exactly.
fn placement_dump(nums: &BTreeMap<String, f64>, seed: u64) -> Result<String, String> {
    let get = |n: &str| nums.get(n).copied().ok_or(format!("the placement needs {n}"));
    let (n, r) = (get("particles.count")? as usize, 0.5 * get("particles.diameter")?);
    let hi = [get("box.length")?, get("box.width")?, get("fill.top")?];
    let centres = crate::scene::placement::random_sequential(n, r, hi, seed, get("placement.max_attempts")? as u64)
        .map_err(|e| format!("only {} of {n} particles fit below fill.top = {} m after {} random trials", e.placed, hi[2], e.attempts))?;
    let mut out = format!(
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n0 {}\n0 {}\n0 {}\nITEM: ATOMS id type x y z radius\n",
        centres.len(),
        format_number(hi[0]),
        format_number(hi[1]),
        format_number(hi[2])
    );
    for (i, c) in centres.iter().enumerate() {
        out.push_str(&format!("{} 1 {} {} {} {}\n", i + 1, format_number(c[0]), format_number(c[1]), format_number(c[2]), format_number(r)));
    }
    Ok(out)
}

/// Splits a template into text and `{name}` placeholders. `{{` and `}}` are literal braces, and
/// `${...}` (shell, LAMMPS and LIGGGHTS variables) passes through untouched.
fn parse_template(text: &str) -> Result<Vec<Piece>, String> {
    let mut pieces = Vec::new();
    let mut lit = String::new();
    let mut chars = text.char_indices().peekable();
    let line_of = |i: usize| text[..i].matches('\n').count() + 1;
    while let Some((i, c)) = chars.next() {
        match c {
            '$' if chars.peek().is_some_and(|&(_, n)| n == '{') => {
                let end = text[i..].find('}').ok_or(format!("line {}: unclosed ${{", line_of(i)))?;
                lit.push_str(&text[i..i + end + 1]);
                while chars.peek().is_some_and(|&(j, _)| j <= i + end) {
                    chars.next();
                }
            }
            '{' if chars.peek().is_some_and(|&(_, n)| n == '{') => {
                chars.next();
                lit.push('{');
            }
            '}' if chars.peek().is_some_and(|&(_, n)| n == '}') => {
                chars.next();
                lit.push('}');
            }
            '{' => {
                let end = text[i..].find('}').ok_or(format!("line {}: unclosed {{ (write {{{{ for a literal brace)", line_of(i)))?;
                let name = &text[i + 1..i + end];
                if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.') {
                    return Err(format!(
                        "line {}: {{{name}}} is not a placeholder; expected {{name}} with letters, digits, '_' and '.' (write {{{{ for a literal brace)",
                        line_of(i)
                    ));
                }
                if !lit.is_empty() {
                    pieces.push(Piece::Text(std::mem::take(&mut lit)));
                }
                pieces.push(Piece::Slot(name.to_string(), line_of(i)));
                while chars.peek().is_some_and(|&(j, _)| j <= i + end) {
                    chars.next();
                }
            }
            '}' => return Err(format!("line {}: a lone }} (write }}}} for a literal brace)", line_of(i))),
            _ => lit.push(c),
        }
    }
    if !lit.is_empty() {
        pieces.push(Piece::Text(lit));
    }
    Ok(pieces)
}

fn render(pieces: &[Piece], values: &BTreeMap<String, String>) -> String {
    pieces
        .iter()
        .map(|p| match p {
            Piece::Text(t) => t.as_str(),
            // Every placeholder was checked against the known names when the model was built.
            Piece::Slot(s, _) => values.get(s).map(String::as_str).unwrap_or("nan"),
        })
        .collect()
}

/// The shortest text that reads back as exactly `v` (Rust's `{:e}` round-trips), in a form every
/// simulator's parser takes; whole numbers are written as integers.
fn format_number(v: f64) -> String {
    if v.is_finite() && v == v.trunc() && v.abs() < 1e15 {
        format!("{v:.0}") // a count stays an integer (LAMMPS refuses `800.0` atoms)
    } else if (1e-5..1e15).contains(&v.abs()) {
        format!("{v}") // shortest round-trip decimal: 0.809, 3.5e-1 would read badly
    } else {
        format!("{v:e}") // shortest round-trip with an exponent: 1e-9, not 0.000000001
    }
}

/// A seed in `[1, 2^31 - 1]`, for codes that take a positive 32-bit seed (LAMMPS).
fn seed31(seed: u64) -> u64 {
    seed % 0x7FFF_FFFF + 1
}

/// Numbers of a scene file by dotted name (`box.length`).
fn flatten_numbers(table: &toml::Table, prefix: &str, out: &mut BTreeMap<String, f64>) {
    for (k, v) in table {
        let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Float(x) => {
                out.insert(name, *x);
            }
            toml::Value::Integer(x) => {
                out.insert(name, *x as f64);
            }
            toml::Value::Table(t) => flatten_numbers(t, &name, out),
            _ => {}
        }
    }
}

// ---------------------------------------------------------------- outputs

fn reader(spec: &OutputSpec, name: &str) -> Result<Reader, String> {
    let key = spec.key.clone().unwrap_or_else(|| name.to_string());
    match (&spec.json, &spec.key_value, &spec.regex) {
        (Some(f), None, None) if spec.file.is_none() => {
            Ok(Reader::Json { file: f.clone(), path: key.split('.').map(String::from).collect() })
        }
        (None, Some(f), None) if spec.file.is_none() => Ok(Reader::KeyValue { file: f.clone(), key }),
        (None, None, Some(p)) if spec.key.is_none() => {
            let re = regex::Regex::new(p).map_err(|e| format!("regex {p:?} does not compile: {e}"))?;
            if re.captures_len() < 2 {
                return Err(format!("regex {p:?} has no capture group; expected one, around the number"));
            }
            Ok(Reader::Regex { file: spec.file.clone(), re, pattern: p.clone() })
        }
        _ => Err("expected exactly one of json = \"FILE\" (with key), key_value = \"FILE\" (with key), or regex = \"PATTERN\" (with file, default stdout)".into()),
    }
}

impl Reader {
    fn source(&self) -> String {
        match self {
            Reader::Json { file, .. } | Reader::KeyValue { file, .. } => file.clone(),
            Reader::Regex { file: Some(f), .. } => f.clone(),
            Reader::Regex { file: None, .. } => "stdout".into(),
        }
    }

    fn expected(&self) -> String {
        match self {
            Reader::Json { path, .. } => format!("a JSON object with a number at {}", path.join(".")),
            Reader::KeyValue { key, .. } => format!("a line `{key} = NUMBER`"),
            Reader::Regex { pattern, .. } => format!("a match of /{pattern}/ whose first group is a number"),
        }
    }
}

/// The raw text of one output.
fn read_output(r: &Reader, dir: &Path) -> Result<String, String> {
    let read = |f: &str| fs::read_to_string(dir.join(f)).map_err(|e| format!("cannot read {f}: {e}"));
    match r {
        Reader::Json { file, path } => {
            let v: serde_json::Value = serde_json::from_str(&read(file)?).map_err(|e| format!("not JSON: {e}"))?;
            let mut at = &v;
            for k in path {
                at = at.get(k).ok_or(format!("no key {k:?}"))?;
            }
            match at {
                serde_json::Value::Number(n) => Ok(n.to_string()),
                serde_json::Value::String(s) => Ok(s.clone()),
                serde_json::Value::Null => Ok("nan".into()),
                other => Err(format!("found {other}")),
            }
        }
        Reader::KeyValue { file, key } => {
            let text = read(file)?;
            text.lines()
                .rev()
                .filter_map(|l| l.split_once('=').or_else(|| l.split_once(':')))
                .find(|(k, _)| k.trim() == key)
                .map(|(_, v)| v.trim().to_string())
                .ok_or(format!("no line {key} = ..."))
        }
        Reader::Regex { file, re, .. } => {
            let text = read(file.as_deref().unwrap_or("stdout.txt"))?;
            re.captures_iter(&text)
                .last()
                .and_then(|c| c.get(1))
                .map(|m| m.as_str().to_string())
                .ok_or("no match".to_string())
        }
    }
}

fn parse_number(s: &str) -> Option<f64> {
    let s = s.trim().trim_matches('"');
    match s.to_ascii_lowercase().as_str() {
        "nan" | "null" => Some(f64::NAN),
        _ => s.parse().ok(),
    }
}

// ---------------------------------------------------------------- processes and files

/// `program` as run: a name searched on PATH, or a path (relative ones are files shipped into the
/// run folder, or relative to the current folder).
fn find_program(program: &str, shipped: &[String]) -> Result<PathBuf, String> {
    if program.contains('/') {
        let p = Path::new(program);
        if p.is_absolute() {
            return if p.is_file() { Ok(p.to_path_buf()) } else { Err(format!("program {program} does not exist")) };
        }
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if program.strip_prefix("./") == Some(name.as_str()) && shipped.contains(&name) {
            return Ok(PathBuf::from(program));
        }
        return match fs::canonicalize(p) {
            Ok(abs) if abs.is_file() => Ok(abs),
            _ => Err(format!("program {program} is neither a shipped file (./NAME of `files`) nor an existing path")),
        };
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|d| d.join(program))
        .find(|p| is_executable(p))
        .ok_or_else(|| format!("program {program:?} is not found on PATH; expected an installed program (PATH = {})", path.to_string_lossy()))
}

#[cfg(unix)]
fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}
#[cfg(not(unix))]
fn is_executable(p: &Path) -> bool {
    p.is_file()
}

fn line_program(line: &[Vec<Piece>]) -> String {
    line[0].iter().map(|p| if let Piece::Text(t) = p { t.as_str() } else { "" }).collect()
}

/// Shipped files keep their executable bit (a script run as `./stand_in.sh`).
fn copy_mode(name: &str, dir: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = fs::set_permissions(dir.join(name), fs::Permissions::from_mode(0o755));
    }
}

/// The child gets its own process group, so a kill reaches whatever it started (`sh -c`, mpirun).
fn own_process_group(cmd: &mut Command) {
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        cmd.process_group(0);
    }
}

fn kill(child: &mut Child) {
    #[cfg(unix)]
    unsafe {
        // SAFETY: signals the process group this child leads (created by `own_process_group`).
        libc::kill(-(child.id() as i32), libc::SIGKILL);
    }
    let _ = child.kill();
    let _ = crate::cpu_time::wait(child);
}

fn signal_of(s: &ExitStatus) -> Option<i32> {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        s.signal()
    }
    #[cfg(not(unix))]
    {
        let _ = s;
        None
    }
}

fn dir_bytes(dir: &Path) -> u64 {
    let Ok(entries) = fs::read_dir(dir) else { return 0 };
    entries
        .flatten()
        .map(|e| match e.metadata() {
            Ok(m) if m.is_dir() => dir_bytes(&e.path()),
            Ok(m) => m.len(),
            Err(_) => 0,
        })
        .sum()
}

/// The last `n` lines of a file (reading at most its last 64 KiB).
fn tail_lines(path: &Path, n: usize) -> String {
    let Ok(mut f) = fs::File::open(path) else { return String::new() };
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    let _ = f.seek(SeekFrom::Start(len.saturating_sub(65536)));
    let mut buf = Vec::new();
    let _ = f.read_to_end(&mut buf);
    let text = String::from_utf8_lossy(&buf);
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

fn file_name(written: &str) -> Option<String> {
    Path::new(written).file_name().map(|n| n.to_string_lossy().into_owned())
}

/// The name a file read as `written` has in the frozen folder (a flat, unique name).
fn frozen_name(written: &str) -> String {
    written.replace("../", "up__").replace('/', "__")
}

fn join_keys<V>(m: &BTreeMap<String, V>) -> String {
    m.keys().cloned().collect::<Vec<_>>().join(", ")
}

trait FieldTrimmed {
    fn field_trimmed(self) -> Self;
}

impl FieldTrimmed for InputError {
    /// `command.` with nothing after it reads badly: the table itself is the field.
    fn field_trimmed(mut self) -> Self {
        self.field = self.field.trim_end_matches('.').to_string();
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn templates_split_into_text_and_placeholders() {
        let p = parse_template("a {pp.restitution} b {{x}} ${lmp} $x {seed}").unwrap();
        assert_eq!(
            p,
            vec![
                Piece::Text("a ".into()),
                Piece::Slot("pp.restitution".into(), 1),
                Piece::Text(" b {x} ${lmp} $x ".into()),
                Piece::Slot("seed".into(), 1),
            ]
        );
        assert!(parse_template("x {a b}").unwrap_err().contains("line 1"));
        assert!(parse_template("x\n{oops").unwrap_err().contains("line 2"));
        assert!(parse_template("x }").is_err());
    }

    #[test]
    fn numbers_render_so_they_read_back_exactly() {
        for v in [0.809, 2.0e8, 1.0e-9, 1.0 / 3.0, 35.5, 0.0, -2.5e-17, 7.0] {
            let s = format_number(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{v} -> {s}");
        }
        assert_eq!(format_number(2.0e8), "200000000");
        assert_eq!(format_number(800.0), "800");
    }

    #[test]
    fn derived_values_are_the_engines() {
        let mut nums: BTreeMap<String, f64> = [
            ("particles.diameter", 0.01),
            ("particles.density", 1111.0),
            ("stiffness.youngs_modulus", 2.0e8),
            ("pp.restitution", (-std::f64::consts::FRAC_PI_2).exp()),
            ("pp.static_friction_deg", 45.0),
            ("pp.dynamic_friction_deg", 30.0),
            ("pw.restitution", 1.0),
            ("pw.static_friction_deg", 27.2),
            ("pw.dynamic_friction_deg", 16.5),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        derive(&mut nums, DampingRelation::SchwagerPoeschel).unwrap();
        // Schwager-Poeschel: e = exp(-pi/2) <-> zeta = 1/sqrt 2.
        assert!((nums["pp.damping_ratio"] - 0.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(nums["pw.damping_ratio"], 0.0);
        assert!((nums["pp.mu_s"] - 1.0).abs() < 1e-15);
        assert!((nums["pp.mu_d"] - 30f64.to_radians().tan()).abs() < 1e-15);
        // Deformability relation: pp K_n = pi r^2 E / (2 r), pw K_n = pi r^2 E / r.
        let r = 0.005;
        assert!((nums["pp.kn"] / (std::f64::consts::PI * r * 2.0e8 / 2.0) - 1.0).abs() < 1e-14);
        assert!((nums["pw.kn"] / (std::f64::consts::PI * r * 2.0e8) - 1.0).abs() < 1e-14);
        assert!((nums["pp.kt"] / nums["pp.kn"] - 2.0 / 7.0).abs() < 1e-15);
        // LAMMPS's gamma_n = C_n / m* = 2 zeta w0.
        let m = 1111.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let w0 = (nums["pp.kn"] / (0.5 * m)).sqrt();
        assert!((nums["pp.gamma_n"] / (2.0 * 0.5f64.sqrt() * w0) - 1.0).abs() < 1e-12);
        // dt = min(t_c / 20, the dense-pile bound). Here both contact types share w0 (pw K_n is
        // twice pp's, on twice the reduced mass), so t_c / 20 = pi / (20 w0) for the undamped wall
        // contact, while twelve damped pp contacts bound the step by
        // 2 (sqrt(1 + 12 zeta^2) - sqrt(12) zeta) / (sqrt(12) w0) = 2 (sqrt 7 - sqrt 6) / (sqrt(12) w0),
        // which is smaller (0.113 / w0 against 0.157 / w0): the dense bound is the step.
        let w0_pw = (nums["pw.kn"] / m).sqrt();
        assert!((w0_pw / w0 - 1.0).abs() < 1e-12);
        let t_c_pw = std::f64::consts::PI / w0_pw;
        let dense = 2.0 * (7f64.sqrt() - 6f64.sqrt()) / (12f64.sqrt() * w0);
        assert!(dense < t_c_pw / 20.0);
        assert!((nums["dt"] / dense - 1.0).abs() < 1e-12, "dt {} against the dense bound {dense}", nums["dt"]);
    }
}
