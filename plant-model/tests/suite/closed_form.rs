//! Closed forms the plants and the episode runner must reproduce.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use pid_nostd::{DualPid, Gains, Twist};
use plant_model::controller_setup::default_controller;
use plant_model::{
    run_episode, run_episode_carry_over, run_episode_observed, AnyPlant, Fopdt, FopdtParams,
    MorseLike, MorseLikeParams, Plant, Route, Sample, SAMPLE_TIME_S,
};

fn textbook(plant: &AnyPlant, kp: f32, ki: f32, kd: f32) -> DualPid<f32> {
    let g = Gains::new(kp, ki, kd);
    DualPid::new(default_controller(plant, g, g)).unwrap()
}

#[test]
fn fopdt_open_loop_step_matches_its_formula_at_every_sample() {
    for params in [
        FopdtParams::default(),
        FopdtParams {
            gain: 2.5,
            time_constant_s: 0.7,
            dead_time_s: 0.0,
        },
        FopdtParams {
            gain: -0.8,
            time_constant_s: 0.05,
            dead_time_s: 0.3,
        },
    ] {
        let mut plant = Fopdt::new(params, params).unwrap();
        for k in 1..=300_u32 {
            let y = plant.step(Twist::new(1.0, 1.0));
            let t = k as f64 * 0.02;
            let theta = f64::from(params.dead_time_s);
            let expected = if t >= theta - 1e-9 {
                f64::from(params.gain)
                    * (1.0 - (-(t - theta) / f64::from(params.time_constant_s)).exp())
            } else {
                0.0
            };
            let tol = 5e-5 * f64::from(params.gain.abs());
            assert!(
                (f64::from(y.linear) - expected).abs() <= tol,
                "{params:?} k={k}: {} vs {expected}",
                y.linear
            );
            assert_eq!(y.linear, y.angular);
        }
    }
}

#[test]
fn p_only_on_fopdt_matches_the_hand_derived_recursion() {
    let params = FopdtParams::default(); // K = 1, τ = 0.25 s, θ = 2 samples
    let kp = 0.8_f64;
    let mut plant = AnyPlant::Fopdt(Fopdt::new(params, params).unwrap());
    let mut pid = textbook(&plant, kp as f32, 0.0, 0.0);
    let route = Route::train();

    // y_{k+1} = a·y_k + K(1−a)·u_{k−2},  u_k = kp·(r_k − y_k),  y_0 = 0.
    let a = (-0.02_f64 / 0.25).exp();
    let (mut y, mut u_1, mut u_2) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut expected = Vec::new();
    let mut abs_sum = 0.0;
    for k in 0..route.len() {
        let r = f64::from(route.setpoint(k).linear);
        let e = r - y;
        expected.push(y);
        abs_sum += e.abs();
        let u = kp * e;
        y = a * y + (1.0 - a) * u_2;
        u_2 = u_1;
        u_1 = u;
    }
    let mut k = 0;
    let report = run_episode_observed(&mut pid, &mut plant, &route, &mut |s: &Sample| {
        assert!(
            (f64::from(s.measurement.linear) - expected[k]).abs() < 1e-5,
            "k={k}"
        );
        k += 1;
    });
    assert_eq!(k, 300);
    let ae = abs_sum / 300.0;
    assert!(
        (f64::from(report.linear.ae) - ae).abs() < 1e-5,
        "{} vs {ae}",
        report.linear.ae
    );
    assert_eq!(report.linear, report.angular);
}

/// AE = Σ_i |step_i|·(1 − (1 − kp)^{n_i}) / (kp·N) for e_{k+1} = (1 − kp)·e_k, 0 < kp <= 1
/// (issue 3's formula); for 1 < kp < 2 the error alternates in sign and `1 − kp` becomes
/// `|1 − kp|` in both places.
fn morse_ae(steps: &[(f64, i32)], kp: f64) -> f64 {
    let n: i32 = steps.iter().map(|s| s.1).sum();
    let ratio = (1.0 - kp).abs();
    steps
        .iter()
        .map(|&(step, len)| step.abs() * (1.0 - ratio.powi(len)))
        .sum::<f64>()
        / ((1.0 - ratio) * f64::from(n))
}

#[test]
fn p_only_on_ideal_morse_like_gives_the_geometric_error_ae() {
    for kp in [0.08_f32, 0.0816, 0.1, 0.123, 0.2, 0.5, 1.0, 1.5] {
        for (route, steps) in [
            (Route::train(), [(0.3, 150), (0.6, 150)]),
            (Route::test(), [(0.1, 150), (0.6, 150)]),
        ] {
            let mut plant = AnyPlant::MorseLike(MorseLike::new(MorseLikeParams::IDEAL).unwrap());
            let mut pid = textbook(&plant, kp, 0.0, 0.0);
            let report = run_episode(&mut pid, &mut plant, &route);
            let expected = morse_ae(&steps, f64::from(kp));
            for channel in [&report.linear, &report.angular] {
                assert!(
                    (f64::from(channel.ae) - expected).abs() < 1e-4,
                    "kp={kp}: {} vs {expected}",
                    channel.ae
                );
            }
        }
    }
}

#[test]
fn morse_like_error_decays_geometrically_sample_by_sample() {
    let kp = 0.3_f32;
    let mut plant = AnyPlant::MorseLike(MorseLike::new(MorseLikeParams::IDEAL).unwrap());
    let mut pid = textbook(&plant, kp, 0.0, 0.0);
    let route = Route::train();
    let mut previous: Option<(usize, f32)> = None;
    let mut k = 0;
    run_episode_observed(&mut pid, &mut plant, &route, &mut |s: &Sample| {
        let e = s.setpoint.linear - s.measurement.linear;
        if let Some((pk, pe)) = previous {
            if pk != 149 {
                // Within a segment: e_{k+1} = (1 − kp)·e_k.
                assert!((e - (1.0 - kp) * pe).abs() < 1e-6, "k={k}: {e} vs {pe}");
            }
        }
        previous = Some((k, e));
        k += 1;
    });
}

#[test]
fn carry_over_starts_where_the_previous_run_left_the_robot() {
    let kp = 0.1_f64;
    let mut plant = AnyPlant::MorseLike(MorseLike::new(MorseLikeParams::IDEAL).unwrap());
    let mut pid = textbook(&plant, kp as f32, 0.0, 0.0);
    let route = Route::train();
    let first = run_episode(&mut pid, &mut plant, &route);
    assert!((first.final_measurement.linear - 0.3).abs() < 1e-4);
    let second = run_episode_carry_over(
        &mut pid,
        &mut plant,
        &route,
        first.final_measurement,
        &mut (),
    );
    // Now the first step is 0.3 → −0.3: twice as large as from rest.
    let expected = morse_ae(&[(0.6, 150), (0.6, 150)], kp);
    assert!((f64::from(second.linear.ae) - expected).abs() < 1e-4);
    assert!(second.linear.ae > first.linear.ae);
}

#[test]
fn sample_times_and_count_follow_the_route() {
    let mut plant = AnyPlant::preset("fopdt").unwrap();
    let mut pid = textbook(&plant, 0.5, 0.1, 0.0);
    let mut times = Vec::new();
    run_episode_observed(&mut pid, &mut plant, &Route::test(), &mut |s: &Sample| {
        times.push(s.t_s)
    });
    assert_eq!(times.len(), 300);
    assert_eq!(times[0], 0.0);
    assert!((times[299] - 299.0 * SAMPLE_TIME_S).abs() < 1e-5);
}
