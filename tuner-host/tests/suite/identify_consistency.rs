//! Operating points (issue 27 item 1): a log with an input offset, or one that starts
//! moving, gives the robot's K, τ and θ; the offset and the level are the log's, said in a
//! warning and not written (the presets start at rest without an offset).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::logs;
use pid_nostd::Twist;
use plant_model::{AnyPlant, Fopdt, FopdtParams, Plant, SensorNoise};
use tuner_host::evaluation::plants::{load, PlantName};
use tuner_host::identify::log::{Log, Topics};
use tuner_host::identify::{identify, ModelKind};

fn truth() -> Twist<FopdtParams> {
    let p = |gain, tau, theta| FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: theta,
    };
    Twist::new(p(1.3, 0.4, 0.05), p(2.2, 0.15, 0.09))
}

/// Identifies `log`, reads its `PLANT.toml` back as the same plant, and checks that the
/// parameters are the truth's (K 3 %, τ 5 %, θ half a sample): the log's operating point
/// (its level, its input offset) is fit, not folded into them.
fn check(log: &Log, dir: &std::path::Path) -> Vec<String> {
    let id = identify(log, ModelKind::Fopdt, 0.3).unwrap();
    let toml = dir.join("plant.toml");
    std::fs::write(&toml, &id.toml).unwrap();
    let written = load(PlantName::Fopdt, Some(&toml)).unwrap();
    assert_eq!(written, id.plant);
    let AnyPlant::Fopdt(f) = written else {
        panic!("{written:?}")
    };
    let p = f.params();
    let t = truth();
    for (f, t) in [(p.linear, t.linear), (p.angular, t.angular)] {
        assert!(((f.gain - t.gain) / t.gain).abs() <= 0.03, "{f:?} {t:?}");
        assert!(
            ((f.time_constant_s - t.time_constant_s) / t.time_constant_s).abs() <= 0.05,
            "{f:?} {t:?}"
        );
        assert!((f.dead_time_s - t.dead_time_s).abs() <= 0.01, "{f:?} {t:?}");
    }
    id.warnings
}

#[test]
fn an_input_offset_is_the_logs_and_the_parameters_stay_the_robots() {
    let dir = tempfile::tempdir().unwrap();
    let t = truth();
    let mut plant = Fopdt::new(t.linear, t.angular)
        .unwrap()
        .with_noise(SensorNoise::new(0.005, 0.005, 3))
        .unwrap();
    // The robot's driver adds 0.15 to every linear command the log records.
    let commands = logs::steps(60.0, 3, Twist::new(1.0, 1.0));
    let biased: Vec<Twist<f32>> = commands
        .iter()
        .map(|u| Twist::new(u.linear + 0.15, u.angular))
        .collect();
    let measured = logs::run_open_loop(&mut plant, &biased);
    let path = dir.path().join("offset.csv");
    logs::write_csv(&path, &commands, &measured);
    let log = Log::read(&path, &Topics::default()).unwrap();
    let warnings = check(&log, dir.path());
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("channel=linear") && w.contains("input offset")),
        "{warnings:?}"
    );
}

#[test]
fn a_log_that_starts_moving_is_fit_from_its_level_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let t = truth();
    let mut plant = Fopdt::new(t.linear, t.angular)
        .unwrap()
        .with_noise(SensorNoise::new(0.005, 0.005, 4))
        .unwrap();
    // Two seconds of driving before a short log starts (its start-up is a large part).
    plant.reset();
    for _ in 0..100 {
        plant.step(Twist::new(0.6, -0.4));
    }
    let commands = logs::steps(10.0, 4, Twist::new(1.0, 1.0));
    let mut y = plant.step(Twist::new(0.6, -0.4));
    let measured: Vec<Twist<f32>> = commands
        .iter()
        .map(|&u| {
            let m = y;
            y = plant.step(u);
            m
        })
        .collect();
    let path = dir.path().join("moving.csv");
    logs::write_csv(&path, &commands, &measured);
    let log = Log::read(&path, &Topics::default()).unwrap();
    let warnings = check(&log, dir.path());
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("does not start at rest")),
        "{warnings:?}"
    );
}
