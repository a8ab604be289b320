//! What a new user hits first (issue 17): clap's whole messages for command-line mistakes,
//! `plant show` files that `--plant-config` reads back to the very same run, and a run on
//! such a file that names it and does not overwrite the nominal run's folder.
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

#[test]
fn command_line_mistakes_get_clap_s_whole_message() {
    let dir = tempfile::tempdir().unwrap();
    for (args, wanted) in [
        (
            vec!["evaluate"],
            vec!["required arguments", "--gains <FILE>", "Usage:"],
        ),
        (
            vec!["compare"],
            vec!["required arguments", "--out <DIR>", "Usage:"],
        ),
        (
            vec!["--robust-worst"],
            vec!["required arguments", "--robust <K>", "Usage:"],
        ),
        (
            vec!["--plant", "huskyy"],
            vec![
                "possible values: husky, morse-like, fopdt",
                "a similar value exists: 'husky'",
            ],
        ),
        (
            vec!["--experimnt", "3"],
            vec!["a similar argument exists: '--experiment'", "Usage:"],
        ),
        (
            vec!["plant", "show", "segway"],
            vec!["possible values: husky"],
        ),
    ] {
        let o = run(&args, dir.path());
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for w in wanted {
            assert!(err.contains(w), "{args:?}: no {w:?} in {err}");
        }
        assert!(err.contains("try '--help'"), "{args:?}: {err}");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// A short run's result files, by name.
fn result_files(dir: &Path) -> Vec<(String, String)> {
    [
        "generations.csv",
        "summary.csv",
        "step_train.csv",
        "step_test.csv",
    ]
    .iter()
    .map(|f| (f.to_string(), std::fs::read_to_string(dir.join(f)).unwrap()))
    .collect()
}

#[test]
fn plant_show_round_trips_through_plant_config_to_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    for preset in ["husky", "morse-like", "fopdt"] {
        let shown = run(&["plant", "show", preset], dir.path());
        assert!(shown.status.success(), "{}", text(&shown.stderr));
        let toml = text(&shown.stdout);
        // Every key has its comment line (unit and source) right above it.
        let lines: Vec<&str> = toml.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            if line.contains(" = ") {
                assert!(
                    i > 0 && lines[i - 1].starts_with("# "),
                    "{preset}: {line} has no comment"
                );
            }
        }
        let file = format!("{preset}.toml");
        std::fs::write(dir.path().join(&file), &toml).unwrap();
        let short = [
            "--experiment",
            "2",
            "--generations",
            "3",
            "--population",
            "6",
            "-q",
        ];
        let mut nominal = vec!["--plant", preset, "--out", "nominal"];
        nominal.extend(short);
        let mut shown_run = vec!["--plant", preset, "--plant-config", &file, "--out", "shown"];
        shown_run.extend(short);
        for args in [&nominal, &shown_run] {
            let o = run(args, dir.path());
            assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
        }
        assert_eq!(
            result_files(&dir.path().join("nominal")),
            result_files(&dir.path().join("shown")),
            "{preset}: the shown defaults are not the defaults"
        );
    }
}

#[test]
fn a_plant_config_run_is_named_and_keeps_the_nominal_folder() {
    let dir = tempfile::tempdir().unwrap();
    let shown = run(&["plant", "show", "husky"], dir.path());
    let heavier = text(&shown.stdout).replace("mass_kg = 56.582", "mass_kg = 70.0");
    std::fs::write(dir.path().join("heavy.toml"), heavier).unwrap();
    let short = [
        "--experiment",
        "2",
        "--generations",
        "2",
        "--population",
        "4",
    ];
    let o = run(&short, dir.path());
    assert!(o.status.success(), "{}", text(&o.stderr));
    let mut args = vec!["--plant-config", "heavy.toml"];
    args.extend(short);
    let o = run(&args, dir.path());
    assert!(o.status.success(), "{}", text(&o.stderr));
    let banner = text(&o.stdout);
    assert!(
        banner
            .lines()
            .next()
            .unwrap()
            .contains("plant=husky plant-config=heavy.toml"),
        "{banner}"
    );
    let nominal = dir.path().join("runs/exp2-husky-seed20190527");
    let heavy = dir.path().join("runs/exp2-husky-heavy-seed20190527");
    assert_ne!(result_files(&nominal), result_files(&heavy));
    let report = std::fs::read_to_string(heavy.join("report.md")).unwrap();
    assert!(report.contains("parameters from `heavy.toml`"), "{report}");
}

#[test]
fn generations_csv_ends_on_the_emitted_individual_s_score() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(
        &[
            "--algorithm",
            "ep-plus",
            "--budget",
            "200",
            "--emit",
            "g.rs",
            "--out",
            "out",
            "-q",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("out/generations.csv")).unwrap();
    let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
    let gains = std::fs::read_to_string(dir.path().join("g.rs")).unwrap();
    // ep-plus trains on the paper's objective: its score is the AE train it emits.
    assert!(
        gains.contains(&format!(
            "// AE train: linear={} angular={}\n",
            last[10], last[11]
        )),
        "{last:?}"
    );
}
