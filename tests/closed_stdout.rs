//! A reader that goes away (`uq verify | head -1`) ends `uq` like any Unix tool, by SIGPIPE, not
//! with a panic about a failed print. The pipe's read end is closed before `uq` writes, so its
//! first line already meets it.
//!
//! The test has its binary to itself: a process a sibling test spawned from another thread
//! holds a copy of the read end until its exec, and a write that lands in that window succeeds,
//! so `uq` exits 0.
#![cfg(unix)]

use std::process::Command;

#[test]
fn a_closed_stdout_ends_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_uq")).args(["verify", "--only", "relation"]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "uq panicked on a closed pipe:\n{stderr}");
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "status {:?}, stderr:\n{stderr}", out.status);
}
