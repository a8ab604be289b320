//! Identification for control, the number that matters (issue 11): gains tuned with
//! `--algorithm ep-plus` on the *identified* plant, scored on the *true* plant, have an
//! AE within 5 % of gains tuned on the true plant itself — same algorithm, budget and seed
//! on both sides — for an FOPDT, an SOPDT and a Husky variant (the `husky` grey box fitted
//! from the variant's closed-loop training-route log, the tuner's own `step_train.csv`).
//!
//! Everything goes through the command line a user types: `identify`, the tuner with
//! `--plant-config`, `evaluate --plant-config <truth>`. Each test prints its row of the
//! README's table (`cargo test -p tuner-host --test suite -- identify_for_control::
//! --nocapture --test-threads 1`).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::logs;
use pid_nostd::{Gains, Twist};
use plant_model::{
    AnyPlant, Fopdt, FopdtParams, Husky, HuskyParams, Route, SensorNoise, Sopdt, SopdtParams,
    VariantBounds,
};
use std::path::Path;

/// Evaluations per tuning run, and the seeds: the same for both sides. Under about 2000
/// evaluations ep-plus does not settle on these plants, and two runs of one seed on two
/// near-identical plants can end in different local optima (±10 %): that would measure the
/// search, not the identification.
const BUDGET: &str = "3000";
const SEEDS: [&str; 3] = ["1", "2", "3"];

/// The bar: identified-model gains at most 5 % worse on the true plant.
const TOLERANCE: f64 = 0.05;

fn tuner(args: &[&str], dir: &Path) -> String {
    String::from_utf8(crate::support::cli::tuner_ok(args, dir).stdout).unwrap()
}

#[derive(serde::Serialize)]
struct Pair<P> {
    linear: P,
    angular: P,
}

/// `linear + angular` AE of `evaluate`'s first line (`route=.. ae_linear=.. ae_angular=..`).
fn ae_sum(line: &str) -> f64 {
    line.split(' ')
        .filter_map(|kv| kv.split_once('='))
        .filter(|(k, _)| k.starts_with("ae_"))
        .map(|(_, v)| v.parse::<f64>().unwrap())
        .sum()
}

/// AE (linear + angular) on the true plant of the gains file `gains`, per route.
fn on_truth(gains: &str, preset: &str, dir: &Path) -> [f64; 2] {
    ["train", "test"].map(|route| {
        let out = tuner(
            &[
                "evaluate",
                "--gains",
                gains,
                "--route",
                route,
                "--plant",
                preset,
                "--plant-config",
                "truth.toml",
            ],
            dir,
        );
        ae_sum(out.lines().next().unwrap())
    })
}

/// Identifies `log.csv` in `dir` as `model`, tunes on it and on `truth.toml`, and checks
/// the identified gains on the truth against the truth's own gains.
fn identified_gains_do_as_well(case: &str, preset: &str, model: &str, dir: &Path) {
    // The Husky's log is its training route under a PI: the held-out 30 % barely turns,
    // so its angular fit_percent is under --min-fit although the parameters are the
    // truth's (identify_husky); --force writes it.
    let mut args = vec![
        "identify",
        "--command",
        "effort",
        "--log",
        "log.csv",
        "--model",
        model,
        "--out",
        "identified.toml",
    ];
    if model == "husky" {
        args.push("--force");
    }
    let id = tuner(&args, dir);
    // The robot has one actuator: the truth is tuned with the same [controller] section
    // (command form, range, anti-windup, D filter) identify wrote, so both runs tune the
    // loop the robot runs and differ only in the plant.
    let identified = std::fs::read_to_string(dir.join("identified.toml")).unwrap();
    let section = identified
        .find("\n[controller]")
        .map(|i| &identified[i..])
        .expect("identify writes a [controller] section");
    let mut truth = std::fs::read_to_string(dir.join("truth.toml")).unwrap();
    truth.push_str(section);
    std::fs::write(dir.join("truth.toml"), truth).unwrap();
    let fits: Vec<&str> = id
        .lines()
        .flat_map(|l| l.split(' '))
        .filter(|kv| kv.starts_with("fit_percent="))
        .collect();
    for seed in SEEDS {
        for (config, gains, out) in [
            ("truth.toml", "truth.rs", "run-truth"),
            ("identified.toml", "identified.rs", "run-identified"),
        ] {
            tuner(
                &[
                    "--algorithm",
                    "ep-plus",
                    "--budget",
                    BUDGET,
                    "--seed",
                    seed,
                    "--plant",
                    preset,
                    "--plant-config",
                    config,
                    "--emit",
                    gains,
                    "--out",
                    out,
                    "--quiet",
                ],
                dir,
            );
        }
        let truth = on_truth("truth.rs", preset, dir);
        let identified = on_truth("identified.rs", preset, dir);
        let worse = |i: usize| identified[i] / truth[i] - 1.0;
        println!(
            "| {case} | {} | {seed} | {:.5} | {:.5} | {:+.2} % | {:.5} | {:.5} | {:+.2} % |",
            fits.join(" "),
            truth[0],
            identified[0],
            100.0 * worse(0),
            truth[1],
            identified[1],
            100.0 * worse(1)
        );
        for (i, route) in ["train", "test"].into_iter().enumerate() {
            assert!(
                worse(i) <= TOLERANCE,
                "{case}, seed {seed}, {route} route: identified-model gains AE {} vs {} tuned on the truth ({:+.2} %)",
                identified[i],
                truth[i],
                100.0 * worse(i)
            );
        }
    }
}

/// 60 s of steps on both channels, noise std 0.005, open loop: the README's recording.
fn open_loop_log(plant: &mut impl plant_model::Plant, seed: u64, dir: &Path) {
    let commands = logs::steps(60.0, seed, Twist::new(1.0, 1.0));
    let measured = logs::run_open_loop(plant, &commands);
    logs::write_csv(&dir.join("log.csv"), &commands, &measured);
}

#[test]
fn fopdt() {
    let dir = tempfile::tempdir().unwrap();
    let p = |gain, tau, theta| FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: theta,
    };
    let truth = Pair {
        linear: p(1.3, 0.4, 0.05),
        angular: p(2.2, 0.15, 0.09),
    };
    std::fs::write(
        dir.path().join("truth.toml"),
        toml::to_string(&truth).unwrap(),
    )
    .unwrap();
    let mut plant = Fopdt::new(truth.linear, truth.angular)
        .unwrap()
        .with_noise(SensorNoise::new(0.005, 0.005, 21))
        .unwrap();
    open_loop_log(&mut plant, 21, dir.path());
    identified_gains_do_as_well("fopdt", "fopdt", "fopdt", dir.path());
}

#[test]
fn sopdt() {
    let dir = tempfile::tempdir().unwrap();
    let p = |gain, tau, tau2, theta| SopdtParams {
        gain,
        time_constant_s: tau,
        time_constant2_s: tau2,
        dead_time_s: theta,
    };
    let truth = Pair {
        linear: p(1.2, 0.5, 0.12, 0.03),
        angular: p(2.0, 0.3, 0.2, 0.05),
    };
    std::fs::write(
        dir.path().join("truth.toml"),
        toml::to_string(&truth).unwrap(),
    )
    .unwrap();
    let mut plant = Sopdt::new(truth.linear, truth.angular)
        .unwrap()
        .with_noise(SensorNoise::new(0.005, 0.005, 22))
        .unwrap();
    open_loop_log(&mut plant, 22, dir.path());
    identified_gains_do_as_well("sopdt", "sopdt", "sopdt", dir.path());
}

#[test]
fn husky_variant() {
    let dir = tempfile::tempdir().unwrap();
    let truth = HuskyParams::A200.variant(1, &VariantBounds::default());
    std::fs::write(
        dir.path().join("truth.toml"),
        toml::to_string(&truth).unwrap(),
    )
    .unwrap();
    // The variant's own training-route log under a plain PI (the tuner's step_train.csv).
    let mut plant = AnyPlant::Husky(Husky::new(truth).unwrap());
    let (u, y) = logs::closed_loop(&mut plant, Gains::new(1.0, 5.0, 0.0), &Route::train());
    logs::write_csv(&dir.path().join("log.csv"), &u, &y);
    identified_gains_do_as_well("husky variant 1", "husky", "husky", dir.path());
}
