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

mod derived;
mod outputs;
mod process;
mod spec;
mod template;

use derived::*;
use outputs::*;
use process::*;
pub use spec::Keep;
use spec::*;
use template::*;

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
        if let Some(t) = raw.timeout_s
            && !(t > 0.0 && t.is_finite()) {
                return Err(err("timeout_s", format!("{t} is outside the allowed range (0, inf) s")));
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

