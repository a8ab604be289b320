//! The episode runner's scoring on measurements chosen by hand: a scripted plant returns
//! a given sequence whatever the command, so every metric has a closed form.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use pid_nostd::{DualPid, DualPidConfig, Gains, PidConfig, Twist};
use plant_model::{
    run_episode, run_episode_observed, Plant, Route, Sample, Segment, StepMetrics, DIVERGED_ERROR,
    DIVERGENCE_LIMIT, SAMPLE_TIME_S,
};

/// Returns `script[k]` from its `k`-th step on (the last value once the script ends) and
/// counts its steps and commands.
struct Scripted {
    script: Vec<Twist<f32>>,
    steps: usize,
    commands: Vec<Twist<f32>>,
}

impl Scripted {
    fn new(script: Vec<Twist<f32>>) -> Self {
        Self {
            script,
            steps: 0,
            commands: Vec::new(),
        }
    }

    fn linear(values: &[f32]) -> Self {
        Self::new(values.iter().map(|&v| Twist::new(v, 0.0)).collect())
    }
}

impl Plant for Scripted {
    fn reset(&mut self) {
        self.steps = 0;
        self.commands.clear();
    }

    fn step(&mut self, command: Twist<f32>) -> Twist<f32> {
        self.commands.push(command);
        let y = self.script[self.steps.min(self.script.len() - 1)];
        self.steps += 1;
        y
    }
}

/// P-only, kp = 1, no limits that bind: the command is the error.
fn p_one() -> DualPid<f32> {
    let c = PidConfig::new(Gains::new(1.0, 0.0, 0.0), SAMPLE_TIME_S, -1e9, 1e9);
    DualPid::new(DualPidConfig {
        linear: c,
        angular: c,
    })
    .unwrap()
}

fn observed(plant: &mut Scripted, route: &Route) -> (plant_model::EpisodeReport, Vec<Sample>) {
    let mut samples = Vec::new();
    let report = run_episode_observed(&mut p_one(), plant, route, &mut |s: &Sample| {
        samples.push(*s);
    });
    (report, samples)
}

#[test]
fn a_diverged_run_scores_the_diverged_error_for_every_remaining_sample() {
    // 10 samples at 0.1 (y_0 = 0 from rest, then y_1..y_9), then a NaN measurement.
    let mut script = vec![Twist::new(0.1, 0.0); 9];
    script.push(Twist::new(f32::NAN, 0.0));
    let mut plant = Scripted::new(script);
    let route = Route::new(&[Segment::step(1.0, 0.5, 0.0)]).unwrap(); // 50 samples
    let (report, samples) = observed(&mut plant, &route);

    assert!(report.diverged);
    assert_eq!(samples.len(), 50);
    // The plant is not run past the sample that diverged, and got the controller's
    // commands (kp = 1: the error) until then.
    assert_eq!(plant.steps, 10);
    assert_eq!(plant.commands[0], Twist::new(0.5, 0.0));
    assert_eq!(plant.commands[9], Twist::new(0.4, 0.0));
    assert_eq!(report.final_measurement, Twist::new(0.1, 0.0));
    for (k, s) in samples.iter().enumerate() {
        assert_eq!(s.t_s, k as f32 * SAMPLE_TIME_S, "sample {k}");
        if k >= 10 {
            // Scored as `r + DIVERGED_ERROR` on both channels, with no command.
            assert_eq!(s.measurement.linear, 0.5 + DIVERGED_ERROR, "sample {k}");
            assert_eq!(s.measurement.angular, DIVERGED_ERROR, "sample {k}");
            assert_eq!(s.command, Twist::new(0.0, 0.0), "sample {k}");
        }
    }
    // AE = (0.5 + 9·0.4 + 40·1e6) / 50 on linear, 40·1e6 / 50 on angular.
    let expected = (0.5 + 9.0 * 0.4 + 40.0 * f64::from(DIVERGED_ERROR)) / 50.0;
    assert!(
        (f64::from(report.linear.ae) - expected).abs() < 1e-6 * expected,
        "{} vs {expected}",
        report.linear.ae
    );
    assert!((f64::from(report.angular.ae) - 0.8e6).abs() < 1.0);
    assert_eq!(report.linear.max_abs_error, DIVERGED_ERROR);
}

#[test]
fn divergence_is_the_limit_on_either_channel_and_the_limit_itself_is_valid() {
    let route = Route::new(&[Segment::step(0.2, 0.0, 0.0)]).unwrap(); // 10 samples
                                                                      // Exactly at the limit, on both channels: still a valid measurement.
    let at = Twist::new(DIVERGENCE_LIMIT, -DIVERGENCE_LIMIT);
    let (report, _) = observed(&mut Scripted::new(vec![at]), &route);
    assert!(!report.diverged);
    assert_eq!(report.final_measurement, at);
    // y_0 = 0, then 9 samples at the limit.
    assert!((report.angular.ae - 0.9 * DIVERGENCE_LIMIT).abs() < 0.1);

    // Beyond it on the angular channel alone.
    let beyond = Twist::new(0.0, -2.0 * DIVERGENCE_LIMIT);
    let (report, _) = observed(&mut Scripted::new(vec![beyond]), &route);
    assert!(report.diverged);
    assert_eq!(report.final_measurement, Twist::new(0.0, 0.0));
}

#[test]
fn a_measurement_that_diverges_after_the_last_sample_still_counts() {
    // y_1..y_9 fine, y_10 (after the route's last sample, never scored) is infinite.
    let mut script = vec![Twist::new(0.25, 0.5); 9];
    script.push(Twist::new(0.0, f32::INFINITY));
    let mut plant = Scripted::new(script);
    let route = Route::new(&[Segment::step(0.2, 0.25, 0.5)]).unwrap();
    let (report, samples) = observed(&mut plant, &route);
    assert!(report.diverged, "y_N is where a carry-over run would start");
    assert_eq!(report.final_measurement, Twist::new(0.25, 0.5));
    assert_eq!(plant.steps, 10);
    // No sample was scored as diverged: after y_0 = 0, the error is 0.
    assert!(samples.iter().all(|s| s.measurement.linear < 1.0));
    assert!((report.linear.ae - 0.025).abs() < 1e-7);
}

#[test]
fn an_observer_sees_every_sample_in_order() {
    let mut plant = Scripted::linear(&[0.3]);
    let route = Route::new(&[Segment::step(0.1, 0.3, 0.0), Segment::ramp(0.1, 0.0, 0.5)]).unwrap();
    let (report, samples) = observed(&mut plant, &route);
    let setpoints: Vec<Twist<f32>> = route.setpoints().map(|(_, r)| r).collect();
    assert_eq!(samples.len(), route.len());
    for (k, s) in samples.iter().enumerate() {
        assert_eq!(s.setpoint, setpoints[k]);
        let y = if k == 0 { 0.0 } else { 0.3 };
        assert_eq!(s.measurement, Twist::new(y, 0.0));
        assert_eq!(s.command, plant.commands[k]);
    }
    assert_eq!(report, run_episode(&mut p_one(), &mut plant, &route));
}

/// One step to `target` after a segment at `from`, scored on `ys` (the measurements of the
/// step's segment, `ys[0]` at the sample the step happens).
fn step_of(from: f32, target: f32, ys: &[f32]) -> StepMetrics {
    let n = ys.len();
    let mut script = vec![from; 9];
    script.extend_from_slice(ys);
    // y_0 = 0 from rest: the first segment starts at `from` only from its second sample.
    let route = Route::new(&[
        Segment::step(0.2, from, 0.0),
        Segment::step(n as f32 * SAMPLE_TIME_S, target, 0.0),
    ])
    .unwrap();
    let (report, _) = observed(&mut Scripted::linear(&script), &route);
    let steps: Vec<StepMetrics> = report
        .linear
        .steps
        .iter()
        .copied()
        .filter(|s| s.segment == 1)
        .collect();
    assert_eq!(steps.len(), 1, "{:?}", report.linear.steps);
    steps[0]
}

#[test]
fn step_measures_of_a_response_known_by_hand() {
    // From 0 to 1 over 50 samples: 0.05, 0.3, 0.95, a peak of 1.1, then 1.01 and, for the
    // last 30 samples, 0.99.
    let mut ys = vec![0.0, 0.05, 0.3, 0.95, 1.1, 1.01, 1.01, 1.01, 1.01, 1.01];
    ys.extend(std::iter::repeat_n(1.01, 10));
    ys.extend(std::iter::repeat_n(0.99, 30));
    let s = step_of(0.0, 1.0, &ys);
    // Interpolated crossings: 10 % at 1 + 0.05/0.25 samples, 90 % at 2 + 0.6/0.65.
    let t10 = 1.2 * 0.02;
    let t90 = (2.0 + 0.6 / 0.65) * 0.02;
    let rise = s.rise_time_s.unwrap();
    assert!((rise - (t90 - t10)).abs() < 1e-6, "{s:?}");
    assert!((s.overshoot_pct - 10.0).abs() < 1e-3, "{s:?}");
    // Last outside ±0.02 at sample 4 (1.1): settled from sample 5.
    assert!((s.settling_time_s.unwrap() - 0.1).abs() < 1e-6, "{s:?}");
    // The last 25 samples are all 0.99.
    assert!((s.steady_state_error - 0.01).abs() < 1e-6, "{s:?}");
}

#[test]
fn steady_state_error_averages_exactly_the_last_half_second() {
    // 60 samples: |e| = 0.5 for the first 34, then 0.1 for 1 sample, 0.2 for the last 25.
    let mut ys = vec![0.5; 34];
    ys.push(0.9);
    ys.extend(std::iter::repeat_n(0.8, 25));
    let s = step_of(0.0, 1.0, &ys);
    assert!((s.steady_state_error - 0.2).abs() < 1e-6, "{s:?}");
    assert_eq!(s.settling_time_s, None, "outside the band at the end");
    assert_eq!(s.rise_time_s, None, "never reached 90 %");
    assert_eq!(s.overshoot_pct, 0.0);

    // A segment shorter than 0.5 s averages all of it.
    let s = step_of(0.0, 1.0, &[0.0, 0.5, 0.75, 1.0]);
    assert!((s.steady_state_error - 0.4375).abs() < 1e-6, "{s:?}");
}

#[test]
fn the_band_includes_its_edge() {
    // From −1 to 0: A = 1, band ±0.02. −0.02 is exactly on the edge, so it is inside.
    let band = 0.02_f32; // 2 % of |A| = 1
    let s = step_of(-1.0, 0.0, &[-1.0, -0.5, -0.1, -band, -band, -band]);
    assert!(
        (s.settling_time_s.unwrap() - 3.0 * 0.02).abs() < 1e-6,
        "{s:?}"
    );
    // Just outside the edge at the last sample: never settled.
    let s = step_of(-1.0, 0.0, &[-1.0, -0.5, -0.1, -band, -band, -0.0201]);
    assert_eq!(s.settling_time_s, None, "{s:?}");
}

#[test]
fn a_step_the_measurement_already_sits_at_is_measured_by_the_setpoint_change() {
    // The plant is at 0.5 when the setpoint steps there from −0.5: A = 1 (the setpoint
    // change), already settled, no rise to speak of, no overshoot.
    let s = step_of(-0.5, 0.5, &[0.5, 0.5, 0.5, 0.5]);
    assert_eq!(s.rise_time_s, Some(0.0), "{s:?}");
    assert_eq!(s.settling_time_s, Some(0.0), "{s:?}");
    assert_eq!(s.overshoot_pct, 0.0, "{s:?}");
    assert_eq!(s.steady_state_error, 0.0, "{s:?}");
    // Going past it by 0.25 is an overshoot of 25 % of that change.
    let s = step_of(-0.5, 0.5, &[0.5, 0.75, 0.5, 0.5]);
    assert!((s.overshoot_pct - 25.0).abs() < 1e-3, "{s:?}");
}

#[test]
fn a_response_that_never_moves_has_no_rise_time() {
    let s = step_of(0.0, 1.0, &[0.0; 10]);
    assert_eq!(s.rise_time_s, None);
    assert_eq!(s.settling_time_s, None);
    assert!((s.steady_state_error - 1.0).abs() < 1e-6);
}

#[test]
fn reported_ae_is_the_ae_or_the_largest_f32() {
    let mut plant = Scripted::linear(&[0.1]);
    let route = Route::new(&[Segment::step(0.2, 0.5, 0.0)]).unwrap();
    let report = run_episode(&mut p_one(), &mut plant, &route);
    assert!(report.linear.ae > 0.3);
    assert_eq!(report.linear.reported_ae(), report.linear.ae);
    assert_eq!(report.angular.reported_ae(), 0.0);
    for bad in [f32::NAN, f32::INFINITY] {
        let mut m = report.linear.clone();
        m.ae = bad;
        assert_eq!(m.reported_ae(), f32::MAX);
    }
}

#[test]
fn a_step_within_a_millionth_of_the_measurement_is_measured_by_the_setpoint_change() {
    // The measurement is exactly 1e-6 (f32) short of the new setpoint: not more than the
    // 1e-6 the scorer calls "already there", so the amplitude is the setpoint change
    // (about 1) and a 2e-6 bump is no overshoot to speak of.
    let target = 1e-6_f32;
    let s = step_of(-1.0, target, &[0.0, 2e-6, 1e-6, 1e-6]);
    assert!(s.overshoot_pct < 0.01, "{s:?}");
    // Twice that far, the distance to the measurement is the amplitude: going from 0 to
    // 4e-6 on the way to 2e-6 is a 100 % overshoot.
    let s = step_of(-1.0, 2e-6, &[0.0, 4e-6, 2e-6, 2e-6]);
    assert!((s.overshoot_pct - 100.0).abs() < 0.01, "{s:?}");
}

/// The AE runner (`run_episodes_ae`, what a search uses) scores a scripted lane as the
/// full runner does, bit for bit, in the two places its own code decides: a diverged lane
/// counted as `r + DIVERGED_ERROR` at a setpoint where `f32` rounding makes that differ
/// from `r − DIVERGED_ERROR` (900 000.3: |r − (r + 10⁶)| is 999 999.94, not 10⁶), and a
/// measurement that goes bad only on the last step (never scored, still `diverged`).
#[test]
fn the_ae_runner_scores_divergence_as_the_full_runner() {
    let ae_of = |script: Vec<Twist<f32>>, route: &Route| {
        let full = run_episode(&mut p_one(), &mut Scripted::new(script.clone()), route);
        let mut controllers = [p_one(), p_one()];
        let mut plants = [Scripted::new(script.clone()), Scripted::new(script)];
        let [ae, twin] = plant_model::run_episodes_ae(&mut controllers, &mut plants, route);
        assert_eq!(
            (ae.linear.to_bits(), ae.angular.to_bits(), ae.diverged),
            (twin.linear.to_bits(), twin.angular.to_bits(), twin.diverged)
        );
        (full, ae)
    };
    // Diverged from the first step on: one sample at 0 (y_0 = 0 scores 0), then one at a
    // large setpoint, scored as diverged (a longer sum would round the difference away).
    let r = 900_000.3_f32;
    let route = Route::new(&[Segment::step(0.02, 0.0, 0.0), Segment::step(0.02, r, 0.0)]).unwrap();
    assert_eq!(route.len(), 2);
    let (full, ae) = ae_of(vec![Twist::new(f32::NAN, 0.0)], &route);
    assert!(full.diverged && ae.diverged);
    assert_eq!(ae.linear.to_bits(), full.linear.ae.to_bits());
    assert_eq!(ae.angular.to_bits(), full.angular.ae.to_bits());
    let per_sample = (r - (r + DIVERGED_ERROR)).abs();
    assert_ne!(
        per_sample, DIVERGED_ERROR,
        "the setpoint must tell + from −"
    );
    assert_eq!(ae.linear, per_sample / 2.0);

    // Bad only on the last step: y_10 of a 10-sample route.
    let route = Route::new(&[Segment::step(0.2, 0.5, 0.0)]).unwrap();
    let mut script = vec![Twist::new(0.1, 0.0); 9];
    script.push(Twist::new(f32::NAN, 0.0));
    let (full, ae) = ae_of(script, &route);
    assert!(full.diverged, "the full runner calls it diverged");
    assert!(ae.diverged, "so does the AE runner");
    assert_eq!(ae.linear.to_bits(), full.linear.ae.to_bits());
}
