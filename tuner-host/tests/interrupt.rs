//! Ctrl-C during a run: the run stops after the generation in flight, writes outputs that
//! cover exactly the finished generations, and exits 130.
#![cfg(unix)]

use std::process::{Command, Stdio};
use std::time::Duration;

#[test]
fn sigint_leaves_consistent_outputs_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("gains.rs"), "precious").unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args([
            "--generations",
            "1000000",
            "--population",
            "4",
            "--out",
            "out",
            "--emit",
            "gains.rs",
            "--quiet",
        ])
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Long enough for the handler to be installed and some generations to finish.
    std::thread::sleep(Duration::from_millis(1500));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted after"), "{stderr}");
    assert!(
        stderr.contains("--emit skipped (gains.rs not written)"),
        "the message must say the gains file was not written: {stderr}"
    );
    let generations: usize = stderr
        .split("interrupted after ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!(generations >= 1);
    let csv = std::fs::read_to_string(dir.path().join("out/generations.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + generations * 4,
        "whole generations only"
    );
    let last = csv.lines().last().unwrap();
    assert!(
        last.starts_with(&format!("{},3,", generations - 1)),
        "{last}"
    );
    let summary = std::fs::read_to_string(dir.path().join("out/summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 3);
    // An interrupted run's best never replaces a gains file.
    assert_eq!(
        std::fs::read_to_string(dir.path().join("gains.rs")).unwrap(),
        "precious"
    );
    // No temporary file is left behind.
    for entry in std::fs::read_dir(dir.path().join("out")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(!name.ends_with(".tmp"), "{name}");
    }
}
