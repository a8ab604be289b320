//! Logs with known truth: a plant driven open loop by steps on both channels, its
//! measurement (noise included) written as the CSV log of SPEC §7.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

use pid_nostd::Twist;
use plant_model::Plant;
use std::fmt::Write as _;
use std::path::Path;

/// Step levels held 1–3 s each, both channels moving, both signs: the excitation the
/// README's "Your own robot" asks for. Deterministic in `seed`.
pub fn steps(seconds: f64, seed: u64, amplitude: Twist<f32>) -> Vec<Twist<f32>> {
    let mut rng = plant_model::noise::SplitMix64::new(seed);
    let n = (seconds / 0.02).round() as usize;
    let mut out = Vec::with_capacity(n);
    let (mut hold_l, mut hold_a) = (0_usize, 0_usize);
    let (mut l, mut a) = (0.0_f32, 0.0_f32);
    for k in 0..n {
        if k < 50 {
            out.push(Twist::new(0.0, 0.0));
            continue;
        }
        if hold_l == 0 {
            l = amplitude.linear * rng.uniform(-1.0, 1.0);
            hold_l = 50 + rng.below_or_equal(100) as usize;
        }
        if hold_a == 0 {
            a = amplitude.angular * rng.uniform(-1.0, 1.0);
            hold_a = 50 + rng.below_or_equal(100) as usize;
        }
        hold_l -= 1;
        hold_a -= 1;
        out.push(Twist::new(l, a));
    }
    out
}

/// `measured[k]` before `commands[k]` acts, from rest (the log convention).
pub fn run_open_loop(plant: &mut impl Plant, commands: &[Twist<f32>]) -> Vec<Twist<f32>> {
    plant.reset();
    let mut y = Twist::new(0.0, 0.0);
    commands
        .iter()
        .map(|&u| {
            let measured = y;
            y = plant.step(u);
            measured
        })
        .collect()
}

/// The CSV text of a log (an extra column, as the tuner's step files have).
pub fn csv_text(commands: &[Twist<f32>], measured: &[Twist<f32>]) -> String {
    let mut s = String::from(
        "t,setpoint_linear,command_linear,measured_linear,command_angular,measured_angular\n",
    );
    for (k, (u, y)) in commands.iter().zip(measured).enumerate() {
        let _ = writeln!(
            s,
            "{},0,{},{},{},{}",
            k as f64 * 0.02,
            u.linear,
            y.linear,
            u.angular,
            y.angular
        );
    }
    s
}

pub fn write_csv(path: &Path, commands: &[Twist<f32>], measured: &[Twist<f32>]) {
    std::fs::write(path, csv_text(commands, measured)).unwrap();
}

/// A closed-loop log: `plant` under the Husky's firmware-grade controller with `gains`
/// on `route`, rows as the tuner's `step_*.csv` (measurement, then the command it caused).
pub fn closed_loop(
    plant: &mut plant_model::AnyPlant,
    gains: pid_nostd::Gains<f32>,
    route: &plant_model::Route,
) -> (Vec<Twist<f32>>, Vec<Twist<f32>>) {
    let config = plant_model::controller_setup::default_controller(plant, gains, gains);
    let mut pid = pid_nostd::DualPid::new(config).unwrap();
    let (mut u, mut y) = (Vec::new(), Vec::new());
    plant_model::run_episode_observed(&mut pid, plant, route, &mut |s: &plant_model::Sample| {
        u.push(s.command);
        y.push(s.measurement);
    });
    (u, y)
}
