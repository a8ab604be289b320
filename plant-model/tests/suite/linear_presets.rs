//! `fopdt` and `sopdt` are exact for a zero-order-hold input at any dead time, fractions
//! of a sample included: the simulated staircase response equals the continuous-time
//! response (a superposition of closed-form step responses) at every sample.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use pid_nostd::Twist;
use plant_model::{
    AnyPlant, Fopdt, FopdtParams, Plant, Sopdt, SopdtParams, MAX_DEAD_TIME_SAMPLES, SAMPLE_TIME_S,
};
use proptest::prelude::*;

const T: f64 = SAMPLE_TIME_S as f64;

/// Continuous unit-step response of `K/((τ₁s+1)(τ₂s+1))` at `t` s after the step.
fn step_response(gain: f64, tau1: f64, tau2: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let shape = if tau2 <= 0.0 {
        (-t / tau1).exp()
    } else if (tau1 - tau2).abs() < 1e-9 {
        (1.0 + t / tau1) * (-t / tau1).exp()
    } else {
        (tau1 * (-t / tau1).exp() - tau2 * (-t / tau2).exp()) / (tau1 - tau2)
    };
    gain * (1.0 - shape)
}

/// The exact sampled output, `y_k` for `k = 1..=u.len()`, of the delayed system under the
/// staircase `u` (held over each period; the measurement after command `k-1`).
fn exact(gain: f64, tau1: f64, tau2: f64, theta: f64, u: &[f32]) -> Vec<f64> {
    (1..=u.len())
        .map(|k| {
            let t = k as f64 * T;
            let mut previous = 0.0;
            let mut y = 0.0;
            for (j, &uj) in u.iter().enumerate().take(k) {
                let jump = f64::from(uj) - previous;
                previous = f64::from(uj);
                y += jump * step_response(gain, tau1, tau2, t - j as f64 * T - theta);
            }
            y
        })
        .collect()
}

fn simulate(plant: &mut impl Plant, u: &[f32]) -> Vec<f32> {
    plant.reset();
    u.iter()
        .map(|&v| plant.step(Twist::new(v, -v)).linear)
        .collect()
}

fn assert_close(simulated: &[f32], expected: &[f64], scale: f64, what: &str) {
    for (k, (&y, &e)) in simulated.iter().zip(expected).enumerate() {
        let tol = 2e-5 * scale.max(1e-3);
        assert!(
            (f64::from(y) - e).abs() <= tol,
            "{what}: sample {k}: {y} vs exact {e}"
        );
    }
}

fn staircase() -> impl Strategy<Value = Vec<f32>> {
    prop::collection::vec(-1.0_f32..1.0, 4..12).prop_map(|levels| {
        // Each level held 5..=24 samples (from a fixed pattern, so shrinking keeps it).
        levels
            .iter()
            .enumerate()
            .flat_map(|(i, &v)| std::iter::repeat_n(v, 5 + (i * 7) % 20))
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fopdt_is_exact_for_any_dead_time(
        gain in -3.0_f32..3.0,
        tau in 0.01_f32..2.0,
        theta_samples in 0.0_f32..12.0,
        u in staircase(),
    ) {
        let p = FopdtParams { gain, time_constant_s: tau, dead_time_s: theta_samples * SAMPLE_TIME_S };
        let mut plant = Fopdt::new(p, p).unwrap();
        let expected = exact(f64::from(gain), f64::from(tau), 0.0, f64::from(p.dead_time_s), &u);
        assert_close(&simulate(&mut plant, &u), &expected, f64::from(gain.abs()), "fopdt");
    }

    #[test]
    fn sopdt_is_exact_for_any_dead_time(
        gain in -3.0_f32..3.0,
        tau1 in 0.01_f32..2.0,
        ratio in 0.0_f32..1.5,
        theta_samples in 0.0_f32..12.0,
        u in staircase(),
    ) {
        let p = SopdtParams {
            gain,
            time_constant_s: tau1,
            time_constant2_s: tau1 * ratio,
            dead_time_s: theta_samples * SAMPLE_TIME_S,
        };
        let mut plant = Sopdt::new(p, p).unwrap();
        let expected = exact(
            f64::from(gain),
            f64::from(tau1),
            f64::from(p.time_constant2_s),
            f64::from(p.dead_time_s),
            &u,
        );
        assert_close(&simulate(&mut plant, &u), &expected, f64::from(gain.abs()), "sopdt");
    }
}

#[test]
fn equal_time_constants_and_a_zero_second_one_are_exact_too() {
    let u: Vec<f32> = (0..200).map(|k| if k < 100 { 1.0 } else { -0.5 }).collect();
    for tau2 in [0.0, 0.3, 0.3 * (1.0 + 1e-7)] {
        let p = SopdtParams {
            gain: 1.5,
            time_constant_s: 0.3,
            time_constant2_s: tau2,
            dead_time_s: 0.05,
        };
        let mut plant = Sopdt::new(p, p).unwrap();
        let expected = exact(1.5, 0.3, f64::from(tau2), 0.05, &u);
        assert_close(&simulate(&mut plant, &u), &expected, 1.5, "sopdt");
    }
    // τ₂ = 0 is the FOPDT of the other parameters.
    let first = FopdtParams {
        gain: 1.5,
        time_constant_s: 0.3,
        dead_time_s: 0.05,
    };
    let second = SopdtParams {
        gain: 1.5,
        time_constant_s: 0.3,
        time_constant2_s: 0.0,
        dead_time_s: 0.05,
    };
    let a = simulate(&mut Fopdt::new(first, first).unwrap(), &u);
    let b = simulate(&mut Sopdt::new(second, second).unwrap(), &u);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-5, "{x} vs {y}");
    }
}

#[test]
fn the_output_moves_continuously_with_the_dead_time() {
    // Just below and at a whole number of samples, the responses agree closely: no jump
    // at the sample boundary, so a fit can move the dead time smoothly.
    let u: Vec<f32> = (0..100).map(|k| if k < 50 { 1.0 } else { 0.0 }).collect();
    let response = |theta: f32| {
        let p = FopdtParams {
            gain: 1.0,
            time_constant_s: 0.2,
            dead_time_s: theta,
        };
        simulate(&mut Fopdt::new(p, p).unwrap(), &u)
    };
    let at = response(0.06);
    let below = response(0.06 - 0.02 * 1e-3);
    let worst = at
        .iter()
        .zip(&below)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f32, f32::max);
    assert!(worst < 1e-3, "jump {worst}");
}

#[test]
fn dead_times_out_of_range_are_refused_by_name() {
    let bad = |theta: f32| {
        let p = FopdtParams {
            dead_time_s: theta,
            ..FopdtParams::default()
        };
        Fopdt::new(p, p).err().map(|e| e.name())
    };
    assert_eq!(bad(-0.01), Some("dead_time_s"));
    assert_eq!(bad(f32::NAN), Some("dead_time_s"));
    assert_eq!(
        bad(MAX_DEAD_TIME_SAMPLES * SAMPLE_TIME_S + 0.01),
        Some("dead_time_s")
    );
    assert_eq!(bad(MAX_DEAD_TIME_SAMPLES * SAMPLE_TIME_S), None);
    assert_eq!(bad(0.0312), None);
    let p = SopdtParams {
        time_constant2_s: -0.1,
        ..SopdtParams::default()
    };
    assert_eq!(
        Sopdt::new(p, p).err().map(|e| e.name()),
        Some("time_constant2_s")
    );
    assert_eq!(AnyPlant::preset("sopdt").map(|p| p.name()), Some("sopdt"));
}
