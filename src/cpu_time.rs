//! CPU time of a run: the calling thread's, plus that of the child processes it waited for.
//!
//! Wall time counts every wait behind other work on a shared machine or node (and a paused
//! worker's pause); CPU time is what the run itself cost, the figure to plan a campaign with. A
//! worker thread runs one model at a time, so a [`Meter`] started on it measures one run. Child
//! processes (the command model's simulator) are counted when they are reaped through [`wait`] or
//! [`try_wait`], which take their resource usage from the kernel as they reap them.

use std::cell::Cell;
use std::process::{Child, ExitStatus};

thread_local! {
    /// CPU seconds of the child processes this thread reaped through [`wait`] / [`try_wait`].
    static CHILDREN_S: Cell<f64> = const { Cell::new(0.0) };
}

/// CPU time of the calling thread [s] (`None` where the platform has no thread clock).
pub fn thread_s() -> Option<f64> {
    #[cfg(unix)]
    {
        let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: `t` is a valid, writable timespec; the clock id is a constant of the platform.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
        (rc == 0).then_some(t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9)
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// CPU time of this thread since [`Meter::start`], its reaped children's included.
#[derive(Debug, Clone, Copy)]
pub struct Meter {
    thread0: Option<f64>,
    children0: f64,
}

impl Meter {
    pub fn start() -> Meter {
        Meter { thread0: thread_s(), children0: CHILDREN_S.with(Cell::get) }
    }

    /// CPU seconds so far (NaN where the platform has no thread clock).
    pub fn elapsed_s(&self) -> f64 {
        match (self.thread0, thread_s()) {
            (Some(a), Some(b)) => (b - a) + (CHILDREN_S.with(Cell::get) - self.children0),
            _ => f64::NAN,
        }
    }
}

/// `child.try_wait()`, booking the child's CPU time to this thread when it reaps it. A reaped
/// child is gone: std's own `wait` on it would then fail, so wait for it through here only.
pub fn try_wait(child: &mut Child) -> std::io::Result<Option<ExitStatus>> {
    reap(child, false)
}

/// `child.wait()`, booking the child's CPU time to this thread.
pub fn wait(child: &mut Child) -> std::io::Result<ExitStatus> {
    reap(child, true).map(|s| s.expect("a blocking wait returns a status"))
}

#[cfg(unix)]
fn reap(child: &mut Child, block: bool) -> std::io::Result<Option<ExitStatus>> {
    use std::os::unix::process::ExitStatusExt;
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: `rusage` is plain data, zero is a valid value of it.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: valid pointers to a status and a rusage; `pid` is this process's child.
        let rc = unsafe { libc::wait4(pid, &mut status, if block { 0 } else { libc::WNOHANG }, &mut usage) };
        if rc == pid {
            let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
            CHILDREN_S.with(|c| c.set(c.get() + s(usage.ru_utime) + s(usage.ru_stime)));
            return Ok(Some(ExitStatus::from_raw(status)));
        }
        if rc == 0 {
            return Ok(None);
        }
        let e = std::io::Error::last_os_error();
        if e.kind() != std::io::ErrorKind::Interrupted {
            return Err(e);
        }
    }
}

#[cfg(not(unix))]
fn reap(child: &mut Child, block: bool) -> std::io::Result<Option<ExitStatus>> {
    if block { child.wait().map(Some) } else { child.try_wait() }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use std::process::{Command, Stdio};

    /// The child's CPU time as the shell itself reports it (`times`: its own user and system
    /// time, then its children's) against what the meter booked when it reaped the shell.
    #[test]
    fn a_reaped_child_is_booked_as_it_reports_itself() {
        let meter = Meter::start();
        let script = "i=0; while [ $i -lt 300000 ]; do i=$((i+1)); done; times";
        let mut child = Command::new("sh").args(["-c", script]).stdout(Stdio::piped()).spawn().unwrap();
        let mut out = String::new();
        std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut out).unwrap();
        let status = loop {
            if let Some(s) = try_wait(&mut child).unwrap() {
                break s;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        assert!(status.success());
        // `times` prints "0m0.31s 0m0.00s" (user, system): the shell's own line comes first.
        let secs = |f: &str| {
            let (m, s) = f.trim_end_matches('s').split_once('m').unwrap();
            m.parse::<f64>().unwrap() * 60.0 + s.parse::<f64>().unwrap()
        };
        let own: f64 = out.lines().next().unwrap().split_whitespace().map(secs).sum();
        let booked = meter.elapsed_s();
        assert!(own > 0.05, "the loop should take a measurable CPU time: {out}");
        // The kernel's figure at reaping is the one `times` read a moment earlier plus the
        // shell's exit (< 10 ms); `times` prints to 1-10 ms; this thread's own polling adds a
        // few ms. So the two agree within 30 ms.
        assert!((booked - own).abs() < 0.03, "booked {booked} s, the shell reports {own} s ({out})");
    }
}
