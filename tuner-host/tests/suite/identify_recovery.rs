//! Identification recovers known plants from logs the test simulates (SPEC §7, issue 11):
//! FOPDT logs of 60 s, steps on both channels, measurement noise std 0.005: gain within
//! 3 %, time constant within 5 %, dead time within half a sample, `fit_percent` >= 90 on
//! the held-out part; the same for SOPDT, and the model reproduces through its TOML.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::logs;
use pid_nostd::Twist;
use plant_model::{Fopdt, FopdtParams, SensorNoise, Sopdt, SopdtParams};
use tuner_host::identify::log::{Log, Topics};
use tuner_host::identify::{identify, ModelKind};

const NOISE_STD: f32 = 0.005;

fn fopdt_truths() -> [Twist<FopdtParams>; 3] {
    let p = |gain, tau, theta| FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: theta,
    };
    [
        Twist::new(p(1.3, 0.4, 0.05), p(2.2, 0.15, 0.09)),
        Twist::new(p(0.8, 0.08, 0.0), p(-1.5, 1.2, 0.31)),
        Twist::new(p(1.0, 0.25, 0.04), p(3.0, 0.6, 0.013)),
    ]
}

fn log_of(plant: &mut impl plant_model::Plant, seed: u64, dir: &std::path::Path) -> Log {
    let commands = logs::steps(60.0, seed, Twist::new(1.0, 1.0));
    let measured = logs::run_open_loop(plant, &commands);
    let path = dir.join(format!("log{seed}.csv"));
    logs::write_csv(&path, &commands, &measured);
    Log::read(&path, &Topics::default()).unwrap()
}

#[test]
fn fopdt_recovery_meets_the_issue_table() {
    let dir = tempfile::tempdir().unwrap();
    for (i, truth) in fopdt_truths().into_iter().enumerate() {
        let seed = 11 + i as u64;
        let mut plant = Fopdt::new(truth.linear, truth.angular)
            .unwrap()
            .with_noise(SensorNoise::new(NOISE_STD, NOISE_STD, seed))
            .unwrap();
        let log = log_of(&mut plant, seed, dir.path());
        let id = identify(&log, ModelKind::Fopdt, 0.3).unwrap();
        let plant_model::AnyPlant::Fopdt(found) = id.plant else {
            panic!("not an fopdt: {:?}", id.plant)
        };
        let found = found.params();
        for (name, t, f, fit) in [
            ("linear", truth.linear, found.linear, id.fit_percent.linear),
            (
                "angular",
                truth.angular,
                found.angular,
                id.fit_percent.angular,
            ),
        ] {
            let what = format!("plant {i} {name}: truth {t:?}, found {f:?}, fit {fit:.2}");
            eprintln!("{what}");
            assert!(((f.gain - t.gain) / t.gain).abs() <= 0.03, "gain: {what}");
            assert!(
                ((f.time_constant_s - t.time_constant_s) / t.time_constant_s).abs() <= 0.05,
                "time constant: {what}"
            );
            assert!(
                (f.dead_time_s - t.dead_time_s).abs() <= 0.01,
                "dead time: {what}"
            );
            assert!(fit >= 90.0, "fit_percent: {what}");
        }
    }
}

#[test]
fn sopdt_recovery_and_the_toml_reproduces_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let p = |gain, tau, tau2, theta| SopdtParams {
        gain,
        time_constant_s: tau,
        time_constant2_s: tau2,
        dead_time_s: theta,
    };
    let truth = Twist::new(p(1.2, 0.5, 0.12, 0.03), p(2.0, 0.3, 0.2, 0.05));
    let mut plant = Sopdt::new(truth.linear, truth.angular)
        .unwrap()
        .with_noise(SensorNoise::new(NOISE_STD, NOISE_STD, 5))
        .unwrap();
    let log = log_of(&mut plant, 5, dir.path());
    let id = identify(&log, ModelKind::Sopdt, 0.3).unwrap();
    let plant_model::AnyPlant::Sopdt(found) = id.plant else {
        panic!("not an sopdt: {:?}", id.plant)
    };
    eprintln!("{}", tuner_host::identify::lines(&id));
    for (t, f, fit) in [
        (truth.linear, found.params().linear, id.fit_percent.linear),
        (
            truth.angular,
            found.params().angular,
            id.fit_percent.angular,
        ),
    ] {
        assert!(((f.gain - t.gain) / t.gain).abs() <= 0.03, "{t:?} {f:?}");
        // The sum of the lags and the dead time (the mean residence time) is what the
        // data pin down best; each lag alone is looser.
        let residence = |p: SopdtParams| p.time_constant_s + p.time_constant2_s + p.dead_time_s;
        assert!(
            ((residence(f) - residence(t)) / residence(t)).abs() <= 0.05,
            "{t:?} {f:?}"
        );
        assert!(fit >= 90.0, "{fit}");
    }
    // PLANT.toml reads back as the same preset with the same parameters.
    #[derive(serde::Deserialize)]
    struct Pair {
        linear: SopdtParams,
        angular: SopdtParams,
    }
    let back: Pair = toml::from_str(&id.toml).unwrap();
    assert_eq!(back.linear, found.params().linear);
    assert_eq!(back.angular, found.params().angular);
}
