//! `identify` writes the `[controller]` section (docs/controller-section.md): the command
//! form from `--command` (required for a CSV) or the bag (`cmd_vel`: velocity), the
//! limits the log was seen to take, back-calculation, D on measurement.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use crate::support::logs;
use pid_nostd::Twist;
use plant_model::{Fopdt, FopdtParams};
use std::path::Path;
use std::process::{Command, Output};

fn tuner(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn controller_of(path: &Path) -> toml::Value {
    let text = std::fs::read_to_string(path).unwrap();
    let v: toml::Value = toml::from_str(&text).unwrap();
    v["controller"].clone()
}

#[test]
fn a_csv_needs_command_and_gets_its_limits_and_a_bag_is_velocity() {
    let dir = tempfile::tempdir().unwrap();
    let p = FopdtParams {
        gain: 1.0,
        time_constant_s: 0.2,
        dead_time_s: 0.04,
    };
    let mut plant = Fopdt::new(p, p).unwrap();
    let commands = logs::steps(30.0, 2, Twist::new(0.8, 0.5));
    let measured = logs::run_open_loop(&mut plant, &commands);
    logs::write_csv(&dir.path().join("log.csv"), &commands, &measured);
    let o = tuner(&["identify", "--log", "log.csv"], dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--command effort|velocity"), "{err}");
    assert!(!dir.path().join("plant.toml").exists());

    let o = tuner(
        &["identify", "--log", "log.csv", "--command", "effort"],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let c = controller_of(&dir.path().join("plant.toml"));
    assert_eq!(c["command"].as_str(), Some("effort"));
    assert_eq!(c["anti_windup"].as_str(), Some("back-calculation"));
    assert_eq!(c["derivative_on"].as_str(), Some("measurement"));
    assert_eq!(c["derivative_filter_s"].as_float(), Some(0.04));
    assert_eq!(c["sample_time_s"].as_float(), Some(0.02));
    let largest =
        |f: fn(&Twist<f32>) -> f32| commands.iter().map(|u| f(u).abs()).fold(0.0_f32, f32::max);
    for (name, limit) in [
        ("linear", largest(|u| u.linear)),
        ("angular", largest(|u| u.angular)),
    ] {
        let max = c[name]["output_max"].as_float().unwrap();
        assert!(
            (max - f64::from(limit)).abs() < 1e-6,
            "{name}: {max} vs {limit}"
        );
        assert_eq!(c[name]["output_min"].as_float(), Some(-max));
        assert!(c[name]["rate_limit"].as_float().unwrap().is_infinite());
    }

    let bag = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/robot_fopdt.mcap");
    let o = tuner(
        &[
            "identify",
            "--log",
            bag.to_str().unwrap(),
            "--out",
            "bag.toml",
            "--force",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let c = controller_of(&dir.path().join("bag.toml"));
    assert_eq!(c["command"].as_str(), Some("velocity"));
    assert_eq!(c["linear"]["rate_limit"].as_float(), Some(10.0));
    assert_eq!(c["angular"]["rate_limit"].as_float(), Some(20.0));
}
