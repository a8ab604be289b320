//! Step metrics, divergence handling and scalar types, on responses known by hand.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use pid_nostd::fixed::types::I16F16;
use pid_nostd::{DualPid, Gains};
use plant_model::controller_setup::{default_controller, textbook_loop};
use plant_model::{
    run_episode, AnyPlant, MorseLike, MorseLikeParams, Route, Segment, DIVERGED_ERROR,
};

fn ideal() -> AnyPlant {
    AnyPlant::MorseLike(MorseLike::new(MorseLikeParams::IDEAL).unwrap())
}

fn p_only(kp: f32) -> DualPid<f32> {
    let g = Gains::new(kp, 0.0, 0.0);
    DualPid::new(default_controller(&ideal(), g, g)).unwrap()
}

#[test]
fn step_measures_of_a_geometric_response() {
    // kp = 0.5 on the ideal plant: progress p_j = 1 − 0.5^j.
    let route = Route::new(&[Segment::step(2.0, 0.4, 0.0)]).unwrap();
    let report = run_episode(&mut p_only(0.5), &mut ideal(), &route);
    let step = report.linear.steps[0];
    assert_eq!(step.segment, 0);
    assert_eq!(step.overshoot_pct, 0.0);
    // t10 = 0.2 samples, t90 = 3 + (0.9 − 0.875)/0.0625 = 3.4 samples.
    assert!(
        (step.rise_time_s.unwrap() - 3.2 * 0.02).abs() < 1e-5,
        "{step:?}"
    );
    // |e_j| = 0.5^j·A <= 2 % of A from j = 6 on.
    assert!(
        (step.settling_time_s.unwrap() - 0.12).abs() < 1e-6,
        "{step:?}"
    );
    assert!(step.steady_state_error < 1e-6);
    // AE = A·Σ0.5^j / N = 0.4·2 / 100.
    assert!((report.linear.ae - 0.008).abs() < 1e-6);
    assert!((report.linear.iae - 0.4 * 2.0 * 0.02).abs() < 1e-6);
    assert!((report.linear.ise - 0.16 * (4.0 / 3.0) * 0.02).abs() < 1e-6);
    assert!((report.linear.mse - 0.16 * (4.0 / 3.0) / 100.0).abs() < 1e-7);
    // ITAE = T²·Σ j·0.5^j·A = 0.0004 · 2 · 0.4.
    assert!((report.linear.itae - 0.0004 * 2.0 * 0.4).abs() < 1e-7);
    assert_eq!(report.linear.max_abs_error, 0.4);
    // The angular channel never steps: no step entry, zero error.
    assert!(report.angular.steps.is_empty());
    assert_eq!(report.angular.ae, 0.0);
}

#[test]
fn overshoot_of_an_alternating_response() {
    // kp = 1.5: p_j = 1 − (−0.5)^j, peak 1.5 at j = 1.
    let route = Route::new(&[Segment::step(1.0, 0.0, -0.5)]).unwrap();
    let report = run_episode(&mut p_only(1.5), &mut ideal(), &route);
    let step = report.angular.steps[0];
    assert!((step.overshoot_pct - 50.0).abs() < 1e-3, "{step:?}");
    assert!(report.linear.steps.is_empty());
}

#[test]
fn per_segment_ae_and_one_step_per_changed_setpoint() {
    let route = Route::new(&[
        Segment::step(1.0, 0.2, 0.0),
        Segment::step(1.0, 0.2, 0.5),
        Segment::ramp(1.0, -0.2, 0.5),
    ])
    .unwrap();
    let report = run_episode(&mut p_only(0.5), &mut ideal(), &route);
    assert_eq!(report.linear.segment_ae.len(), 3);
    let mean = report.linear.segment_ae.iter().sum::<f32>() / 3.0;
    assert!((mean - report.linear.ae).abs() < 1e-6);
    // Linear steps only in segment 0 (segment 2 is a ramp); angular only in segment 1.
    let segments =
        |m: &plant_model::ChannelMetrics| m.steps.iter().map(|s| s.segment).collect::<Vec<_>>();
    assert_eq!(segments(&report.linear), [0]);
    assert_eq!(segments(&report.angular), [1]);
    // A P-only loop on an integrating plant lags a ramp by a constant: the ramp's AE > 0.
    assert!(report.linear.segment_ae[2] > 0.0);
}

/// P-only with output limits so wide that nothing stops the loop from blowing up.
fn unlimited(kp: f32) -> DualPid<f32> {
    let mut c = textbook_loop(Gains::new(kp, 0.0, 0.0));
    c.output_min = -1e30;
    c.output_max = 1e30;
    DualPid::new(pid_nostd::DualPidConfig {
        linear: c,
        angular: c,
    })
    .unwrap()
}

#[test]
fn a_diverging_loop_is_reported_with_finite_terrible_metrics() {
    let route = Route::train();
    let slow = run_episode(&mut unlimited(2.2), &mut ideal(), &route);
    let fast = run_episode(&mut unlimited(3.0), &mut ideal(), &route);
    for report in [&slow, &fast] {
        assert!(report.diverged);
        for m in [&report.linear, &report.angular] {
            for v in [m.ae, m.iae, m.ise, m.mse, m.itae, m.max_abs_error] {
                assert!(v.is_finite(), "{m:?}");
            }
            assert!(m.ae > 1e3 && m.ae <= DIVERGED_ERROR * 1.01, "{}", m.ae);
        }
        assert!(report.final_measurement.linear.is_finite());
    }
    // Diverging sooner scores worse.
    assert!(fast.linear.ae > slow.linear.ae);
    // A stable run, or one in a bounded limit cycle, is never worse than a diverged one.
    let good = run_episode(&mut p_only(0.1), &mut ideal(), &route);
    assert!(!good.diverged && good.linear.ae < slow.linear.ae);
    let cycling = run_episode(&mut p_only(2.2), &mut ideal(), &route);
    assert!(!cycling.diverged && cycling.linear.ae < slow.linear.ae);
}

#[test]
fn fixed_point_controller_runs_the_same_loop() {
    let gains = Gains::new(I16F16::from_num(0.1), I16F16::ZERO, I16F16::ZERO);
    let f = textbook_loop(Gains::new(0.1, 0.0, 0.0));
    let config = pid_nostd::PidConfig::new(
        gains,
        I16F16::from_num(0.02),
        I16F16::from_num(f.output_min),
        I16F16::from_num(f.output_max),
    );
    let mut pid = DualPid::new(pid_nostd::DualPidConfig {
        linear: config,
        angular: config,
    })
    .unwrap();
    let fixed = run_episode(&mut pid, &mut ideal(), &Route::train());
    let float = run_episode(&mut p_only(0.1), &mut ideal(), &Route::train());
    assert!(!fixed.diverged);
    assert!((fixed.linear.ae - float.linear.ae).abs() < 1e-3);
}
