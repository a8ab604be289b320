//! What `identify` prints is what its `PLANT.toml` gives: the fit minimises the error of
//! the very plant it writes (simulated from rest, as the presets start, without the input
//! offset the presets cannot hold), and the printed `fit_percent` is that plant's.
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
use tuner_host::identify::{fit_percent, identify, simulate, ModelKind};

fn truth() -> Twist<FopdtParams> {
    let p = |gain, tau, theta| FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: theta,
    };
    Twist::new(p(1.3, 0.4, 0.05), p(2.2, 0.15, 0.09))
}

/// Squared output error of `plant` (from rest) over the first `split` samples.
fn estimation_cost(plant: &AnyPlant, log: &Log, split: usize) -> f64 {
    let mut plant = *plant;
    let simulated = simulate(&mut plant, log);
    simulated
        .iter()
        .zip(log.linear.measured.iter().zip(&log.angular.measured))
        .take(split)
        .map(|(s, (l, a))| (f64::from(s.linear) - l).powi(2) + (f64::from(s.angular) - a).powi(2))
        .sum()
}

/// The written plant is a minimum of its own from-rest error: no nudge of a gain, a time
/// constant or a dead time lowers it.
fn assert_minimum(found: &FopdtParams, other: &FopdtParams, linear: bool, log: &Log, split: usize) {
    let plant = |c: FopdtParams| {
        let (l, a) = if linear { (c, *other) } else { (*other, c) };
        Fopdt::new(l, a).ok().map(AnyPlant::Fopdt)
    };
    let at = estimation_cost(&plant(*found).unwrap(), log, split);
    let nudges = [
        FopdtParams {
            gain: found.gain * 1.001,
            ..*found
        },
        FopdtParams {
            gain: found.gain * 0.999,
            ..*found
        },
        FopdtParams {
            time_constant_s: found.time_constant_s * 1.001,
            ..*found
        },
        FopdtParams {
            time_constant_s: found.time_constant_s * 0.999,
            ..*found
        },
        FopdtParams {
            dead_time_s: found.dead_time_s + 0.0004,
            ..*found
        },
        FopdtParams {
            dead_time_s: found.dead_time_s - 0.0004,
            ..*found
        },
    ];
    for nudged in nudges {
        // A dead time below 0 is no plant.
        let Some(p) = plant(nudged) else { continue };
        let cost = estimation_cost(&p, log, split);
        assert!(
            cost >= at,
            "{nudged:?} has a lower from-rest error ({cost}) than the written {found:?} ({at})"
        );
    }
}

/// Identifies `log`, reads its `PLANT.toml` back and checks the two claims.
fn check(log: &Log, dir: &std::path::Path) -> Vec<String> {
    let id = identify(log, ModelKind::Fopdt, 0.3).unwrap();
    let toml = dir.join("plant.toml");
    std::fs::write(&toml, &id.toml).unwrap();
    let written = load(PlantName::Fopdt, Some(&toml)).unwrap();
    assert_eq!(written, id.plant);
    let mut again = written;
    let fit = fit_percent(&simulate(&mut again, log), log, id.split).unwrap();
    assert_eq!(fit, id.fit_percent, "the printed fit_percent is the file's");
    let AnyPlant::Fopdt(f) = written else {
        panic!("{written:?}")
    };
    let p = f.params();
    assert_minimum(&p.linear, &p.angular, true, log, id.split);
    assert_minimum(&p.angular, &p.linear, false, log, id.split);
    id.warnings
}

#[test]
fn an_input_offset_is_refit_away_not_dropped() {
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
fn a_log_that_starts_moving_is_fit_as_the_preset_runs_it_from_rest() {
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
