//! A command whose reader goes away (`footsteps path spline wp.csv | head`) ends quietly:
//! no panic message, and either success or the SIGPIPE a Unix filter dies of.
#![allow(clippy::unwrap_used)]

use std::io::Read;
use std::process::{Command, Stdio};

#[test]
fn piping_path_spline_into_head_does_not_panic() {
    let dir = std::env::temp_dir().join(format!("footsteps-closed-stdout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let waypoints = dir.join("wp.csv");
    // Enough waypoints that the JSON is far larger than a pipe's buffer, so the command
    // is still writing when the reader closes.
    let mut csv = String::from("x,y\n");
    for k in 0..4000 {
        let x = k as f64 * 0.5;
        csv.push_str(&format!("{x},{}\n", (x * 0.3).sin()));
    }
    std::fs::write(&waypoints, csv).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_footsteps"))
        .args(["path", "spline"])
        .arg(&waypoints)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut head = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut head).unwrap();
    // The reader is dropped here: every later write by the child hits a closed pipe.
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    assert!(!stderr.contains("failed printing"), "stderr: {stderr}");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        assert!(
            status.success() || status.signal() == Some(13),
            "status {status:?}, stderr: {stderr}"
        );
    }
    #[cfg(not(unix))]
    assert!(status.success(), "status {status:?}, stderr: {stderr}");
    std::fs::remove_dir_all(&dir).ok();
}
