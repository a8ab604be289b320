//! The abort rules on the issue's cases (issue 25, item 4): the oscillation the old rule
//! missed, 200 candidates from ep-plus's start box on a velocity-commanded FOPDT, and the
//! good gains that must run to the end.
#![allow(clippy::expect_used, clippy::indexing_slicing)]

use super::*;
use crate::evaluation::episode::config_for;
use crate::genome::Genome;
use crate::ros2::safety::CommandLimits;
use crate::search::optimizer::TunerRng;
use crate::search::space::{uniform_unit, SearchBox};
use pid_nostd::{DualPid, DualPidConfig};
use plant_model::{AnyPlant, Fopdt, FopdtParams, MorseLike, MorseLikeParams, Plant, Route, Sample};
use plant_model::{CommandShaper, ControllerSetup};
use rand_core::SeedableRng;

const AT_REST: (f64, f64) = (0.0, 0.0);

/// The live loop's default limits (`ros2 evaluate` without `--robot`).
const DEFAULT_LIMITS: CommandLimits = CommandLimits {
    max_linear_m_s: 1.0,
    max_angular_rad_s: 1.0,
    max_linear_accel_m_s2: 10.0,
    max_angular_accel_rad_s2: 20.0,
};

/// `--robot clearpath-a200`'s.
const A200_LIMITS: CommandLimits = CommandLimits {
    max_linear_accel_m_s2: 3.0,
    max_angular_accel_rad_s2: 6.0,
    ..DEFAULT_LIMITS
};

/// The issue's oscillation: ±0.9 m/s at 2 Hz around the train route's setpoints, |e| over
/// 0.5 on 192 of its 300 samples, never for 50 samples in a row.
fn the_issues_oscillation() -> Vec<(Twist<f32>, Twist<f32>)> {
    let route = Route::train();
    route
        .setpoints()
        .enumerate()
        .map(|(k, (_, r))| {
            let t = k as f32 * 0.02;
            let e = 0.9 * (std::f32::consts::TAU * 2.0 * t).sin();
            (r, Twist::new(r.linear - e, r.angular))
        })
        .collect()
}

#[test]
fn the_issues_oscillation_is_aborted_where_the_old_rule_let_it_run() {
    let samples = the_issues_oscillation();
    assert_eq!(samples.len(), 300);
    let above = samples
        .iter()
        .filter(|(r, y)| (r.linear - y.linear).abs() > 0.5)
        .count();
    assert_eq!(above, 192, "the issue's case");
    let mut old = AbortWatch::new(0.5);
    assert!(
        samples.iter().all(|&(r, y)| !old.push(r, y)),
        "the old rule"
    );
    let mut watch = Watch::new(0.5, AbortRules::default());
    let fired = samples
        .iter()
        .enumerate()
        .find_map(|(k, &(r, y))| watch.push(r, y, AT_REST).map(|why| (k, why)));
    let (k, why) = fired.expect("aborted");
    // As soon as the window holds one second.
    assert_eq!(k, 49, "{why}");
    assert!(
        why.to_string().starts_with("the linear error's RMS")
            || why.to_string().contains("oscillates"),
        "{why}"
    );
    // With the RMS rule off, the oscillation rule alone catches it.
    let rules = AbortRules {
        rms: f32::INFINITY,
        ..AbortRules::default()
    };
    let mut watch = Watch::new(0.5, rules);
    let why = samples.iter().find_map(|&(r, y)| watch.push(r, y, AT_REST));
    assert!(
        matches!(why, Some(Abort::Oscillation { channel: Channel::Linear, peak_to_peak, .. }) if peak_to_peak > 1.7),
        "{why:?}"
    );
}

/// A velocity-commanded robot: the controller's output accumulated by the live loop's
/// [`CommandShaper`], then given to `robot` (`ros2 robot`'s plant step).
struct LiveLoop<F> {
    shaper: CommandShaper,
    robot: F,
}

impl<F: FnMut(Twist<f32>) -> Twist<f32>> Plant for LiveLoop<F> {
    fn reset(&mut self) {}

    fn step(&mut self, output: Twist<f32>) -> Twist<f32> {
        let command = self.shaper.next(output);
        (self.robot)(command)
    }
}

/// What the watches saw of one episode.
#[derive(Debug, Default)]
struct Outcome {
    /// The old rule (`--abort-error` only) fired.
    old_abort: bool,
    /// The rule that fired first, if one did.
    abort: Option<Abort>,
    /// Peak to peak of the linear velocity over the episode's last second, m/s.
    final_peak_to_peak: f32,
    ae: f32,
}

fn episode(config: &DualPidConfig<f32>, plant: &mut impl Plant, route: &Route) -> Outcome {
    let mut old = AbortWatch::new(0.5);
    let mut watch = Watch::new(0.5, AbortRules::default());
    let mut outcome = Outcome::default();
    let mut linear = Vec::new();
    let mut observe = |s: &Sample| {
        outcome.old_abort |= old.push(s.setpoint, s.measurement);
        if let (None, Some(why)) = (
            &outcome.abort,
            watch.push(s.setpoint, s.measurement, AT_REST),
        ) {
            outcome.abort = Some(why);
        }
        linear.push(s.measurement.linear);
    };
    let mut pid = DualPid::new(*config).expect("a valid configuration");
    let report = plant_model::run_episode_observed(&mut pid, plant, route, &mut observe);
    outcome.ae = report.linear.ae + report.angular.ae;
    let last = &linear[linear.len().saturating_sub(50)..];
    let (lo, hi) = last
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &y| {
            (lo.min(y), hi.max(y))
        });
    outcome.final_peak_to_peak = hi - lo;
    outcome
}

fn velocity_fopdt(limits: CommandLimits) -> LiveLoop<impl FnMut(Twist<f32>) -> Twist<f32>> {
    let p = FopdtParams::default();
    let mut fopdt = Fopdt::new(p, p).expect("the default FOPDT");
    LiveLoop {
        shaper: CommandShaper::new(limits.for_setup(&ControllerSetup::MORSE)),
        robot: move |c| fopdt.step(c),
    }
}

fn live_morse(limits: CommandLimits) -> LiveLoop<impl FnMut(Twist<f32>) -> Twist<f32>> {
    let mut morse = MorseLike::new(MorseLikeParams::default()).expect("the preset");
    LiveLoop {
        shaper: CommandShaper::new(limits.for_setup(&ControllerSetup::MORSE)),
        robot: move |c| morse.step_velocity_command(c),
    }
}

/// The issue's simulation: 200 candidates drawn from ep-plus's start box (uniform in its
/// unit cube, so log-uniform gains over six decades), each run on the train route on a
/// velocity-commanded FOPDT with the controller setup `ros2 tune` uses (`morse-like`'s).
#[test]
fn candidates_that_end_oscillating_are_aborted() {
    let setup = AnyPlant::MorseLike(MorseLike::new(MorseLikeParams::default()).expect("preset"));
    let space = SearchBox::default();
    let mut rng = TunerRng::seed_from_u64(25);
    let (mut old_aborted, mut aborted, mut oscillating_before, mut oscillating_after) =
        (0, 0, 0, 0);
    for _ in 0..200 {
        let genome: Genome = space.genome(&uniform_unit(&mut rng));
        let config = config_for(&setup, &genome);
        let o = episode(
            &config,
            &mut velocity_fopdt(DEFAULT_LIMITS),
            &Route::train(),
        );
        let oscillating = o.final_peak_to_peak > 0.2;
        old_aborted += usize::from(o.old_abort);
        aborted += usize::from(o.abort.is_some());
        oscillating_before += usize::from(oscillating && !o.old_abort);
        oscillating_after += usize::from(oscillating && o.abort.is_none());
    }
    eprintln!(
        "before: {old_aborted} aborted, {oscillating_before} finished oscillating by > 0.2 m/s; \
         after: {aborted} aborted, {oscillating_after} finished oscillating"
    );
    // The issue's finding holds on this plant: most candidates shake, few were stopped.
    assert!(oscillating_before > 100, "{oscillating_before}");
    assert_eq!(oscillating_after, 0);
}

/// The morse-like tuned gains of `tests/ros2.rs` (ep-plus, budget 200, the default seed).
fn tuned_on_morse_like() -> DualPidConfig<f32> {
    let setup = AnyPlant::MorseLike(MorseLike::new(MorseLikeParams::default()).expect("preset"));
    let genome = Genome([
        0.1357259,
        0.00020524993,
        0.001007702,
        0.19286181,
        0.00031411755,
        0.0038632527,
    ]);
    config_for(&setup, &genome)
}

#[test]
fn good_gains_run_to_the_end() {
    let config = tuned_on_morse_like();
    for limits in [DEFAULT_LIMITS, A200_LIMITS] {
        for route in [Route::train(), Route::test()] {
            for o in [
                episode(&config, &mut live_morse(limits), &route),
                episode(&config, &mut velocity_fopdt(limits), &route),
            ] {
                assert_eq!(o.abort, None, "{limits:?} {route:?}");
            }
        }
    }
}
