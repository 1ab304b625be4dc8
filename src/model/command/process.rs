//! Running the command lines: finding programs, process groups, kills, how a line ended,
//! the run folder's size and a log's tail.

use super::*;

/// How one command line ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Ended {
    Exited(ExitStatus),
    Deadline,
    Cancelled,
    Disk(u64),
}

impl Ended {
    pub(super) fn failure(self) -> Option<String> {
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

pub(super) struct RunFailure {
    pub(super) status: Status,
    pub(super) message: String,
    pub(super) outputs: Vec<(String, f64)>,
}

impl RunFailure {
    pub(super) fn failed(message: String) -> Self {
        RunFailure { status: Status::Failed, message, outputs: Vec::new() }
    }
    pub(super) fn with_outputs(mut self, outputs: Vec<(String, f64)>) -> Self {
        self.outputs = outputs;
        self
    }
}

/// `program` as run: a name searched on PATH, or a path (relative ones are files shipped into the
/// run folder, or relative to the current folder).
pub(super) fn find_program(program: &str, shipped: &[String]) -> Result<PathBuf, String> {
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
pub(super) fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}
#[cfg(not(unix))]
pub(super) fn is_executable(p: &Path) -> bool {
    p.is_file()
}

pub(super) fn line_program(line: &[Vec<Piece>]) -> String {
    line[0].iter().map(|p| if let Piece::Text(t) = p { t.as_str() } else { "" }).collect()
}

/// Shipped files keep their executable bit (a script run as `./stand_in.sh`).
pub(super) fn copy_mode(name: &str, dir: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = fs::set_permissions(dir.join(name), fs::Permissions::from_mode(0o755));
    }
}

/// The child gets its own process group, so a kill reaches whatever it started (`sh -c`, mpirun).
pub(super) fn own_process_group(cmd: &mut Command) {
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        cmd.process_group(0);
    }
}

pub(super) fn kill(child: &mut Child) {
    #[cfg(unix)]
    unsafe {
        // SAFETY: signals the process group this child leads (created by `own_process_group`).
        libc::kill(-(child.id() as i32), libc::SIGKILL);
    }
    let _ = child.kill();
    let _ = crate::cpu_time::wait(child);
}

pub(super) fn signal_of(s: &ExitStatus) -> Option<i32> {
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

pub(super) fn dir_bytes(dir: &Path) -> u64 {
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
pub(super) fn tail_lines(path: &Path, n: usize) -> String {
    let Ok(mut f) = fs::File::open(path) else { return String::new() };
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    let _ = f.seek(SeekFrom::Start(len.saturating_sub(65536)));
    let mut buf = Vec::new();
    let _ = f.read_to_end(&mut buf);
    let text = String::from_utf8_lossy(&buf);
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

pub(super) fn file_name(written: &str) -> Option<String> {
    Path::new(written).file_name().map(|n| n.to_string_lossy().into_owned())
}

/// The name a file read as `written` has in the frozen folder (a flat, unique name).
pub(super) fn frozen_name(written: &str) -> String {
    written.replace("../", "up__").replace('/', "__")
}
