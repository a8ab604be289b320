//! `--emit gains.h` and `evaluate --gains gains.h`: the same run as `gains.rs`, the same
//! comment lines, the same first line from `evaluate`, read back as strictly.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn tuner-host")
}

fn tune(dir: &Path, emit: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "--algorithm",
        "ep-plus",
        "--budget",
        "200",
        "--seed",
        "4",
        "--out",
        "out",
        "--quiet",
        "--emit",
        emit,
    ];
    args.extend_from_slice(extra);
    run(&args, dir)
}

fn first_line(dir: &Path, gains: &str, route: &str) -> String {
    let o = run(&["evaluate", "--gains", gains, "--route", route], dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string()
}

#[test]
fn the_header_says_what_gains_rs_says_and_evaluates_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(tune(d, "gains.rs", &[]).status.success());
    assert!(tune(d, "gains.h", &[]).status.success());
    let rs = std::fs::read_to_string(d.join("gains.rs")).unwrap();
    let h = std::fs::read_to_string(d.join("gains.h")).unwrap();
    // The comment lines agree but for the file name the command line quotes.
    let comments = |t: &str| -> Vec<String> {
        t.lines()
            .take_while(|l| l.starts_with("//"))
            .map(|l| l.replace("gains.rs", "gains.h"))
            .collect()
    };
    assert_eq!(comments(&rs), comments(&h));
    assert!(comments(&h)
        .iter()
        .any(|l| l.starts_with("// AE test: linear=")));
    assert!(h.contains("\nstatic const DualPidConfigF32 GAINS_CONFIG = {\n"));
    for route in ["train", "test"] {
        let line = first_line(d, "gains.h", route);
        assert_eq!(line, first_line(d, "gains.rs", route));
        // ... which is the header's AE line.
        let header = if route == "train" {
            "// AE train: "
        } else {
            "// AE test: "
        };
        let ae = h.lines().find_map(|l| l.strip_prefix(header)).unwrap();
        let (l, a) = ae.split_once(' ').unwrap();
        assert_eq!(line, format!("route={route} ae_{l} ae_{a}"));
    }
}

#[test]
fn a_hand_edited_header_is_refused_and_fixed_point_cannot_be_a_header() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(tune(d, "gains.h", &[]).status.success());
    let h = std::fs::read_to_string(d.join("gains.h")).unwrap();
    let edited = h.replacen(".setpoint_weight = 1.0f", ".setpoint_weight = 1.00f", 1);
    assert_ne!(edited, h);
    std::fs::write(d.join("edited.h"), edited).unwrap();
    let o = run(&["evaluate", "--gains", "edited.h"], d);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("edited.h") && err.contains("line"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");

    // A gains.rs is not a header, whatever its name says.
    assert!(tune(d, "gains.rs", &[]).status.success());
    std::fs::copy(d.join("gains.rs"), d.join("rust.h")).unwrap();
    assert_eq!(
        run(&["evaluate", "--gains", "rust.h"], d).status.code(),
        Some(1)
    );

    let o = tune(d, "q16.h", &["--scalar", "i16f16"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("q16.h"));
    assert!(!d.join("q16.h").exists());
}
