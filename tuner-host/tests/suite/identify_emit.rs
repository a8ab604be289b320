//! Log → identify → tune → emit → evaluate (SPEC §7, last bullet): a gains file tuned on
//! an identified `--plant-config` plant carries its parameters (`PLANT_PARAMS`), so
//! `evaluate --gains F` without `--plant-config` prints the file's AE lines exactly, in
//! both forms (`gains.rs`, `gains.h`); and the plain preset's file has no `PLANT_PARAMS`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::logs;
use pid_nostd::Twist;
use plant_model::{Fopdt, FopdtParams, SensorNoise};
use std::path::Path;
use std::process::Output;

fn tuner(args: &[&str], dir: &Path) -> Output {
    crate::support::cli::tuner_ok(args, dir)
}

/// The `// AE <route>: linear=<v> angular=<v>` line of `text` as evaluate's first line.
fn header_as_evaluate_line(text: &str, route: &str) -> String {
    let prefix = format!("// AE {route}: ");
    let values = text
        .lines()
        .find_map(|l| l.strip_prefix(&prefix))
        .unwrap_or_else(|| panic!("no AE {route} line in\n{text}"));
    let (l, a) = values
        .strip_prefix("linear=")
        .and_then(|r| r.split_once(" angular="))
        .unwrap();
    format!("route={route} ae_linear={l} ae_angular={a}")
}

#[test]
fn gains_tuned_on_an_identified_plant_reproduce_their_ae_lines_without_the_toml() {
    let dir = tempfile::tempdir().unwrap();
    let p = |gain, tau, theta| FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: theta,
    };
    let mut robot = Fopdt::new(p(1.3, 0.4, 0.05), p(2.2, 0.15, 0.09))
        .unwrap()
        .with_noise(SensorNoise::new(0.005, 0.005, 7))
        .unwrap();
    let commands = logs::steps(60.0, 7, Twist::new(1.0, 1.0));
    let measured = logs::run_open_loop(&mut robot, &commands);
    logs::write_csv(&dir.path().join("robot.csv"), &commands, &measured);
    tuner(
        &[
            "identify",
            "--command",
            "effort",
            "--log",
            "robot.csv",
            "--out",
            "plant.toml",
        ],
        dir.path(),
    );
    for gains in ["gains.rs", "gains.h"] {
        tuner(
            &[
                "--algorithm",
                "ep-plus",
                "--budget",
                "60",
                "--seed",
                "3",
                "--plant",
                "fopdt",
                "--plant-config",
                "plant.toml",
                "--emit",
                gains,
                "--out",
                "run",
                "--quiet",
            ],
            dir.path(),
        );
        let text = std::fs::read_to_string(dir.path().join(gains)).unwrap();
        assert!(text.contains("PLANT_PARAMS"), "{text}");
        for route in ["train", "test"] {
            let o = tuner(
                &["evaluate", "--gains", gains, "--route", route],
                dir.path(),
            );
            let stdout = String::from_utf8(o.stdout).unwrap();
            assert_eq!(
                stdout.lines().next().unwrap(),
                header_as_evaluate_line(&text, route),
                "{gains} {route}"
            );
        }
    }
    // On the preset's defaults instead, the AE lines differ: the parameters mattered.
    let o = tuner(
        &[
            "evaluate",
            "--gains",
            "gains.rs",
            "--plant",
            "fopdt",
            "--plant-config",
            "/dev/null",
        ],
        dir.path(),
    );
    let text = std::fs::read_to_string(dir.path().join("gains.rs")).unwrap();
    assert_ne!(
        String::from_utf8(o.stdout).unwrap().lines().next().unwrap(),
        header_as_evaluate_line(&text, "train")
    );
}
