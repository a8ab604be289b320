//! SPEC §9, end to end: the paper's main job on the Husky is told it limit-cycles and that
//! SIMC does better; ep-plus is not (only a note on the unreachable test setpoint);
//! `--strict` refuses to emit; `evaluate` reads a gains file that carries warnings.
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

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn lines_with<'a>(text: &'a str, prefix: &str) -> Vec<&'a str> {
    text.lines().filter(|l| l.starts_with(prefix)).collect()
}

#[test]
fn the_default_main_job_warns_of_its_limit_cycle_and_the_simc_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(
        &[
            "--experiment",
            "3",
            "--emit",
            "gains.rs",
            "--out",
            "out",
            "-q",
        ],
        dir.path(),
    );
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    let warnings = lines_with(&err, "warning: ");
    assert!(
        warnings.iter().any(|w| w.contains("oscillat")),
        "no oscillation warning: {err}"
    );
    let baseline = warnings
        .iter()
        .find(|w| w.contains("SIMC"))
        .unwrap_or_else(|| panic!("no SIMC warning: {err}"));
    assert!(
        baseline.contains("`tuner-host --algorithm simc --plant husky`"),
        "{baseline}"
    );

    // The same lines, in the same order, in the header and in report.md.
    let gains = std::fs::read_to_string(dir.path().join("gains.rs")).unwrap();
    let header: Vec<String> = lines_with(&gains, "// warning: ")
        .iter()
        .map(|l| l.trim_start_matches("// ").to_string())
        .collect();
    assert_eq!(header, warnings);
    let report = std::fs::read_to_string(dir.path().join("out/report.md")).unwrap();
    let verdict = report
        .split("## Verdict")
        .nth(1)
        .expect("a Verdict section");
    for w in &warnings {
        assert!(
            verdict.contains(&format!("- {w}\n")),
            "{w} not in report.md"
        );
    }

    // The strict reader takes the file with its warnings, and reproduces its AE line.
    let e = run(&["evaluate", "--gains", "gains.rs"], dir.path());
    assert!(e.status.success(), "{}", text(&e.stderr));
    let first = text(&e.stdout).lines().next().unwrap_or("").to_string();
    let ae = gains
        .lines()
        .find_map(|l| l.strip_prefix("// AE train: "))
        .unwrap();
    assert_eq!(
        first,
        format!(
            "route=train {}",
            ae.replace("linear=", "ae_linear=")
                .replace("angular=", "ae_angular=")
        )
    );
}

#[test]
fn strict_turns_the_warnings_into_exit_1_and_emits_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(
        &[
            "--experiment",
            "3",
            "--emit",
            "gains.rs",
            "--out",
            "out",
            "-q",
            "--strict",
        ],
        dir.path(),
    );
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!lines_with(&err, "warning: ").is_empty(), "{err}");
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.starts_with("tuner-host: --strict:") && last.contains("gains.rs not written"),
        "{last}"
    );
    assert!(!dir.path().join("gains.rs").exists());
    // The run's own files say why.
    let report = std::fs::read_to_string(dir.path().join("out/report.md")).unwrap();
    assert!(report.contains("- warning: "), "{report}");
}

/// EP+ on the Husky: no time-domain warning, only the route's note, but its margins are
/// past the guidelines (Ms over 2 on the angular loop): a doubtful verdict, the last
/// stdout line, naming a re-run under an Ms bound; the file is written with both.
#[test]
fn ep_plus_on_the_husky_is_doubtful_for_its_margins_only() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(
        &[
            "--algorithm",
            "ep-plus",
            "--emit",
            "gains.rs",
            "--out",
            "out",
            "-q",
        ],
        dir.path(),
    );
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    let warnings = lines_with(&err, "warning: ");
    assert!(!warnings.is_empty(), "{err}");
    assert!(warnings.iter().all(|w| w.contains(" loop: ")), "{err}");
    let notes = lines_with(&err, "note: ");
    assert!(
        notes
            .iter()
            .any(|n| n.contains("test route") && n.contains("0.7")),
        "{err}"
    );
    let out = text(&o.stdout);
    let last = out.lines().last().unwrap_or("");
    let first = warnings[0].strip_prefix("warning: ").unwrap();
    assert!(
        last.starts_with(&format!("verdict: doubtful: {first}; try: tuner-host "))
            && last.ends_with(" --max-ms 1.6"),
        "{out}"
    );
    assert_eq!(lines_with(&out, "margins channel=").len(), 2, "{out}");
    let gains = std::fs::read_to_string(dir.path().join("gains.rs")).unwrap();
    assert_eq!(lines_with(&gains, "// warning: ").len(), warnings.len());
    assert_eq!(lines_with(&gains, "// note: ").len(), notes.len());
    assert_eq!(lines_with(&gains, "// margins channel=").len(), 2);
    assert!(gains.contains(&format!("// {last}\n")), "{gains}");
}
