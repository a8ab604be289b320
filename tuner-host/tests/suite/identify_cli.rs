//! `tuner-host identify` end to end: the printed lines, the TOML the tuner reads back, the
//! figure; and bad logs: exit 1, one line on stderr, no file written.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use std::path::Path;
use std::process::{Command, Output};

fn tuner(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn fixture() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/robot_fopdt.mcap")
        .display()
        .to_string()
}

#[test]
fn a_bag_gives_the_spec_lines_a_plant_file_and_a_figure() {
    let dir = tempfile::tempdir().unwrap();
    let o = tuner(
        &[
            "identify",
            "--log",
            &fixture(),
            "--out",
            "robot.toml",
            "--plot",
            // The fixture's held-out part has one step per channel: refused without it.
            "--force",
        ],
        dir.path(),
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: --force: channel=linear: too little excitation"),
        "{err}"
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("log measurement_period_s=0.020")),
        "{stdout}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("interval channel=angular gain_2sigma=")),
        "{stdout}"
    );
    assert!(lines.len() >= 3, "{stdout}");
    for (line, channel) in lines.iter().zip(["linear", "angular"]) {
        let keys: Vec<&str> = line
            .split(' ')
            .map(|kv| kv.split('=').next().unwrap())
            .collect();
        assert_eq!(
            keys,
            [
                "channel",
                "model",
                "gain",
                "time_constant_s",
                "dead_time_s",
                "fit_percent"
            ],
            "{line}"
        );
        assert!(
            line.starts_with(&format!("channel={channel} model=fopdt ")),
            "{line}"
        );
    }
    assert_eq!(lines[2], "plant=fopdt config=robot.toml");
    // The file names its preset and how to use it (its keys alone would not say).
    let toml = std::fs::read_to_string(dir.path().join("robot.toml")).unwrap();
    let header: Vec<&str> = toml.lines().take(2).collect();
    assert!(
        header[0].starts_with("# Parameters of the `fopdt` plant preset")
            && header[1].ends_with("Use: tuner-host --plant fopdt --plant-config robot.toml"),
        "{toml}"
    );
    // Its keys read as sopdt's too (sopdt has every fopdt key), but its first line says
    // whose they are: another preset refuses it, naming the right one.
    let o = tuner(
        &[
            "--plant",
            "sopdt",
            "--plant-config",
            "robot.toml",
            "--generations",
            "1",
        ],
        dir.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(
            "its first line says it holds `fopdt` parameters, not `sopdt`'s; use --plant fopdt"
        ),
        "{err}"
    );
    let svg = std::fs::read_to_string(dir.path().join("identify.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("held out"));
    // Per channel, under the model over the measurement: the residual and the command.
    for panel in [
        "linear: residual, measured − model (m/s)",
        "angular: residual, measured − model (rad/s)",
        "linear: command",
        "angular: command",
    ] {
        assert!(svg.contains(panel), "{panel}");
    }
    // The file is a --plant-config the tuner accepts for the preset.
    let o = tuner(
        &[
            "--algorithm",
            "simc",
            "--plant",
            "fopdt",
            "--plant-config",
            "robot.toml",
            "--out",
            "run",
            "--quiet",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn bad_logs_exit_1_with_one_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let good_rows: String = (0..400)
        .map(|k| {
            format!(
                "{},{},0.1,0,0\n",
                k as f64 * 0.02,
                if k < 200 { 0.0 } else { 1.0 }
            )
        })
        .collect();
    std::fs::write(
        dir.path().join("no_column.csv"),
        format!("t,command_linear,command_angular,measured_linear\n{good_rows}"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("no_excitation.csv"),
        format!("t,command_linear,command_angular,measured_linear,measured_angular\n{good_rows}"),
    )
    .unwrap();
    for (args, wanted) in [
        (
            vec!["--log", "no_column.csv"],
            "no column `measured_angular`",
        ),
        (
            vec!["--log", "no_excitation.csv"],
            "command_angular never changes",
        ),
        (vec!["--log", "missing.csv"], "missing.csv"),
        (
            vec!["--log", &fixture(), "--command-topic", "/robot/cmd_vel"],
            "/odom [nav_msgs/msg/Odometry]",
        ),
    ] {
        let mut full = vec![
            "identify",
            "--command",
            "effort",
            "--out",
            "plant.toml",
            "--plot",
        ];
        full.extend(args.iter().copied());
        let o = tuner(&full, dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(wanted), "{args:?}: {err}");
        assert!(!dir.path().join("plant.toml").exists(), "{args:?}");
        assert!(!dir.path().join("identify.svg").exists(), "{args:?}");
    }
}

#[test]
fn a_csv_as_people_write_it_reads_with_the_csv_options() {
    use crate::support::continuous;
    let dir = tempfile::tempdir().unwrap();
    let mut robot = continuous::Robot::new(continuous::TRUTH, pid_nostd::Twist::new(0.0, 0.0), 3);
    let commands = continuous::steps(
        30.0,
        3,
        pid_nostd::Twist::new(1.0, 1.0),
        pid_nostd::Twist::new(0.0, 0.0),
    );
    let rows = continuous::open_loop(
        &mut robot,
        &continuous::grid(30.0, 50.0),
        &commands,
        0.002,
        3,
    );
    let mut text = String::from("time [ms];cmd_lin;cmd_ang;v [m/s];w [rad/s]\n");
    for r in &rows {
        text.push_str(&format!(
            "{};{};{};{};{}\n",
            r.t * 1e3,
            r.command.linear,
            r.command.angular,
            r.measured.linear,
            r.measured.angular
        ));
    }
    std::fs::write(dir.path().join("people.csv"), text).unwrap();
    let o = tuner(
        &[
            "identify",
            "--log",
            "people.csv",
            "--command",
            "effort",
            "--columns",
            "t=time,command_linear=cmd_lin,command_angular=cmd_ang,measured_linear=v,measured_angular=w",
        ],
        dir.path(),
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let gain: f64 = stdout
        .split_whitespace()
        .find_map(|kv| kv.strip_prefix("gain="))
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        stdout.starts_with("channel=linear model=fopdt "),
        "{stdout}"
    );
    assert!((gain / 0.95 - 1.0).abs() < 0.03, "{stdout}");
    assert!(
        stdout.contains("log measurement_period_s=0.020000"),
        "{stdout}"
    );
    let o = tuner(
        &[
            "identify",
            "--log",
            "people.csv",
            "--command",
            "effort",
            "--columns",
            "speed=v",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("`speed` is not one of"));
}
