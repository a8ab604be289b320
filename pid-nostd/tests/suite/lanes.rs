//! `PidLanes` against `Pid<f32>`: across a population of controllers that share their
//! options but not their values, every lane's output is, bit for bit and sample by sample,
//! what its own scalar controller returns, including samples where only some lanes get a
//! non-finite input or overflow (those lanes hold, the others go on), and after a reset.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use crate::common::{self, Spec};
use pid_nostd::{DualPid, DualPidConfig, DualPidLanes, Pid, PidLanes, Twist};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

const L: usize = 8;

/// A lane's input: moderate most of the time, now and then huge (the arithmetic
/// overflows in that lane only) or not finite (that lane holds).
fn input() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        12 => -10.0f32..10.0,
        1 => prop::sample::select(vec![3e38f32, -3e38, 1e30, -1e30]),
        1 => prop::sample::select(vec![f32::NAN, f32::INFINITY, f32::NEG_INFINITY]),
    ]
}

/// One sample for every lane: `(setpoints, measurements)`.
type Sample = ([f32; L], [f32; L]);

/// A sample in which every lane's inputs are drawn on their own, or (now and then) one
/// in which every lane holds: all measurements NaN.
fn sample() -> impl Strategy<Value = Sample> {
    prop_oneof![
        20 => (prop::array::uniform8(input()), prop::array::uniform8(input())),
        1 => prop::array::uniform8(input()).prop_map(|r| (r, [f32::NAN; L])),
    ]
}

/// `L` configurations with the options of `first` (anti-windup, D on error or
/// measurement, slew limit on or off) and their own values; some lanes without integral
/// action (the back-calculation guard), some without D.
fn population() -> impl Strategy<Value = [Spec; L]> {
    (
        common::spec(),
        prop::array::uniform8((common::spec(), 0u8..4)),
    )
        .prop_map(|(first, lanes)| {
            lanes.map(|(mut spec, zero)| {
                spec.windup = first.windup;
                spec.derivative_on_error = first.derivative_on_error;
                spec.rate = first
                    .rate
                    .map(|_| spec.rate.unwrap_or(first.rate.unwrap_or(1.0)));
                match zero {
                    0 => spec.ki = 0.0,
                    1 => spec.kd = 0.0,
                    _ => {}
                }
                spec
            })
        })
}

fn scalars(specs: &[Spec; L]) -> [Pid<f32>; L] {
    specs
        .each_ref()
        .map(|s| Pid::new(s.config::<f32>()).unwrap())
}

fn bits(x: [f32; L]) -> [u32; L] {
    x.map(f32::to_bits)
}

/// What can be read of every lane's state is its scalar controller's, bit for bit.
fn same_state(lanes: &PidLanes<L>, alone: &[Pid<f32>; L]) -> Result<(), TestCaseError> {
    prop_assert_eq!(
        bits(lanes.last_outputs()),
        bits(alone.map(|p| p.last_output()))
    );
    prop_assert_eq!(bits(lanes.integrals()), bits(alone.map(|p| p.integral())));
    prop_assert_eq!(lanes.saturated(), alone.map(|p| p.terms().saturated));
    Ok(())
}

/// A value exact in binary, ±0 included.
fn exact() -> impl Strategy<Value = f32> + Clone {
    prop::sample::select(vec![-2.0f32, -1.0, -0.5, -0.0, 0.0, 0.5, 1.0, 2.0])
}

fn exact_sample() -> impl Strategy<Value = Sample> {
    (
        prop::array::uniform8(exact()),
        prop::array::uniform8(exact()),
    )
}

/// Configurations whose coefficients are exact (h = 0.25 s, so `ki·h`, `kd/h`, `h/Tt`
/// and `rate·h` are whole or half units), limits of whole units or 0, options shared.
fn exact_population() -> impl Strategy<Value = [Spec; L]> {
    let limits = prop::sample::select(vec![(-1.0f32, 1.0), (0.0, 1.0), (-1.0, 0.0), (-2.0, 2.0)]);
    let one = (
        prop::sample::select(vec![0.0f32, 0.5, 1.0, 2.0]),
        prop::sample::select(vec![0.0f32, 1.0, 2.0, 4.0]),
        prop::sample::select(vec![0.0f32, 0.25]),
        limits.clone(),
        limits,
        prop::sample::select(vec![1.0f32, 0.5]),
        prop::sample::select(vec![0.0f32, 0.5]),
        prop::sample::select(vec![2.0f32, 4.0]),
    );
    let shared = (
        0u8..3,
        any::<bool>(),
        any::<bool>(),
        prop::sample::select(vec![0.25f32, 0.5]),
    );
    (shared, prop::array::uniform8(one)).prop_map(|((windup, on_error, rated, tt), lanes)| {
        lanes.map(|(kp, ki, kd, output, integral, weight, ff, rate)| Spec {
            kp,
            ki,
            kd,
            sample_time_s: 0.25,
            output,
            integral,
            windup,
            tracking_time_s: tt,
            derivative_on_error: on_error,
            filter_s: 0.0,
            setpoint_weight: weight,
            feed_forward: ff,
            rate: rated.then_some(rate),
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn lanes_equal_scalar_controllers(
        specs in population(),
        samples in prop::collection::vec(sample(), 1..80),
        reset_at in 0usize..80,
    ) {
        let mut alone = scalars(&specs);
        let mut lanes = PidLanes::from_lanes(&alone).expect("shared options");
        prop_assert_eq!(bits(lanes.last_outputs()), bits(alone.map(|p| p.last_output())));
        for (k, (r, y)) in samples.iter().enumerate() {
            if k == reset_at {
                lanes.reset();
                alone.iter_mut().for_each(Pid::reset);
            }
            let want: [f32; L] = core::array::from_fn(|i| alone[i].update(r[i], y[i]));
            let got = lanes.update(*r, *y);
            prop_assert_eq!(bits(got), bits(want), "sample {}", k);
            same_state(&lanes, &alone)?;
        }
    }

    /// Values that are exact in binary (gains, limits, a sample time of 0.25 s, inputs
    /// of whole and half units), so that outputs land exactly on their limits and on ±0:
    /// where `>` and `>=` (or a +0 and a −0) part ways, lanes still match bit for bit.
    #[test]
    fn lanes_equal_scalar_controllers_on_exact_values(
        specs in exact_population(),
        samples in prop::collection::vec(exact_sample(), 1..60),
    ) {
        let mut alone = scalars(&specs);
        let mut lanes = PidLanes::from_lanes(&alone).expect("shared options");
        for (k, (r, y)) in samples.iter().enumerate() {
            let want: [f32; L] = core::array::from_fn(|i| alone[i].update(r[i], y[i]));
            prop_assert_eq!(bits(lanes.update(*r, *y)), bits(want), "sample {}", k);
            same_state(&lanes, &alone)?;
        }
    }

    /// Lanes built from controllers in the middle of a run continue each one exactly.
    #[test]
    fn lanes_continue_controllers_mid_run(
        specs in population(),
        before in prop::collection::vec(sample(), 0..40),
        after in prop::collection::vec(sample(), 1..40),
    ) {
        let mut alone = scalars(&specs);
        for (r, y) in &before {
            for (i, pid) in alone.iter_mut().enumerate() {
                pid.update(r[i], y[i]);
            }
        }
        let mut lanes = PidLanes::from_lanes(&alone).expect("shared options");
        same_state(&lanes, &alone)?;
        for (r, y) in &after {
            let want: [f32; L] = core::array::from_fn(|i| alone[i].update(r[i], y[i]));
            prop_assert_eq!(bits(lanes.update(*r, *y)), bits(want));
            same_state(&lanes, &alone)?;
        }
    }
}

/// Lane groups of other widths than the tuner's 8, odd ones and one wider than a vector
/// register included: lane `i` is the population's controller `pick(i)`, fed its inputs
/// (lanes 8-15 of 16 are 1-7, 0: no lane has the controller of the lane 8 below it).
fn width<const N: usize>(specs: &[Spec; L], samples: &[Sample]) -> Result<(), TestCaseError> {
    let pick = |i: usize| (i + i / L) % L;
    let mut alone: [Pid<f32>; N] =
        core::array::from_fn(|i| Pid::new(specs[pick(i)].config::<f32>()).unwrap());
    let mut lanes = PidLanes::<N>::from_lanes(&alone).expect("shared options");
    for (k, (r, y)) in samples.iter().enumerate() {
        let (r, y): ([f32; N], [f32; N]) = (
            core::array::from_fn(|i| r[pick(i)]),
            core::array::from_fn(|i| y[pick(i)]),
        );
        let want: [f32; N] = core::array::from_fn(|i| alone[i].update(r[i], y[i]));
        let got = lanes.update(r, y);
        prop_assert_eq!(
            got.map(f32::to_bits),
            want.map(f32::to_bits),
            "N={} sample {}",
            N,
            k
        );
        prop_assert_eq!(
            lanes.integrals().map(f32::to_bits),
            alone.map(|p| p.integral().to_bits())
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn lanes_of_other_widths_equal_scalar_controllers(
        specs in population(),
        samples in prop::collection::vec(sample(), 1..40),
    ) {
        width::<1>(&specs, &samples)?;
        width::<3>(&specs, &samples)?;
        width::<4>(&specs, &samples)?;
        width::<16>(&specs, &samples)?;
    }
}

/// Two populations' strategies nested in one case overflow the 2 MiB test thread of an
/// unoptimised build: this one runs on a thread of its own with room.
#[test]
fn dual_lanes_equal_dual_controllers() {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(|| {
            let mut runner =
                proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(128));
            let strategy = (
                population(),
                population(),
                prop::collection::vec((sample(), sample()), 1..40),
            );
            runner
                .run(&strategy, |(linear, angular, samples)| {
                    dual_case(&linear, &angular, &samples)
                })
                .unwrap();
        })
        .unwrap()
        .join()
        .unwrap();
}

fn dual_case(
    linear: &[Spec; L],
    angular: &[Spec; L],
    samples: &[(Sample, Sample)],
) -> Result<(), TestCaseError> {
    let mut alone: [DualPid<f32>; L] = core::array::from_fn(|i| {
        DualPid::new(DualPidConfig {
            linear: linear[i].config::<f32>(),
            angular: angular[i].config::<f32>(),
        })
        .unwrap()
    });
    let mut lanes = DualPidLanes::from_lanes(&alone).expect("shared options");
    for (k, ((rl, yl), (ra, ya))) in samples.iter().enumerate() {
        if k == 20 {
            lanes.reset();
            alone.iter_mut().for_each(DualPid::reset);
        }
        let want: [Twist<f32>; L] = core::array::from_fn(|i| {
            alone[i].update(Twist::new(rl[i], ra[i]), Twist::new(yl[i], ya[i]))
        });
        let got = lanes.update(Twist::new(*rl, *ra), Twist::new(*yl, *ya));
        prop_assert_eq!(bits(got.linear), bits(want.map(|u| u.linear)));
        prop_assert_eq!(bits(got.angular), bits(want.map(|u| u.angular)));
    }
    Ok(())
}

/// Options are one per group: controllers that differ in one are refused, whichever lane
/// differs and whichever option it is.
#[test]
fn lanes_refuse_controllers_whose_options_differ() {
    let base = Spec {
        kp: 1.0,
        ki: 2.0,
        kd: 0.1,
        sample_time_s: 0.02,
        output: (-1.0, 1.0),
        integral: (-1.0, 1.0),
        windup: 1,
        tracking_time_s: 0.5,
        derivative_on_error: false,
        filter_s: 0.01,
        setpoint_weight: 1.0,
        feed_forward: 0.0,
        rate: None,
    };
    let same: [Spec; L] = core::array::from_fn(|_| base.clone());
    assert!(PidLanes::from_lanes(&scalars(&same)).is_some());
    let variants: [fn(&mut Spec); 4] = [
        |s| s.windup = 0,
        |s| s.windup = 2,
        |s| s.derivative_on_error = true,
        |s| s.rate = Some(10.0),
    ];
    for change in variants {
        for lane in [0, 1, L - 1] {
            let mut specs = same.clone();
            change(&mut specs[lane]);
            assert!(
                PidLanes::from_lanes(&scalars(&specs)).is_none(),
                "lane {lane}"
            );
        }
    }
    // A dual controller is refused if either channel's options differ.
    let pid = |s: &Spec| s.config::<f32>();
    let mut odd = base.clone();
    odd.derivative_on_error = true;
    let duals = |angular_of_last: &Spec| -> [DualPid<f32>; L] {
        core::array::from_fn(|i| {
            let angular = if i == L - 1 { angular_of_last } else { &base };
            DualPid::new(DualPidConfig {
                linear: pid(&base),
                angular: pid(angular),
            })
            .unwrap()
        })
    };
    assert!(DualPidLanes::from_lanes(&duals(&base)).is_some());
    assert!(DualPidLanes::from_lanes(&duals(&odd)).is_none());
    let linear_odd: [DualPid<f32>; L] = core::array::from_fn(|i| {
        let linear = if i == 0 { &odd } else { &base };
        DualPid::new(DualPidConfig {
            linear: pid(linear),
            angular: pid(&base),
        })
        .unwrap()
    });
    assert!(DualPidLanes::from_lanes(&linear_odd).is_none());
    // No lanes at all: nothing to run.
    assert!(PidLanes::<0>::from_lanes(&[]).is_none());
}
