//! What a user of the `f32` (and `f64`) controller would notice, as properties.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use crate::common;

use crate::common::{Op, Spec, SATURATED};
use pid_nostd::{AntiWindup, DerivativeOn, Gains, Pid, PidConfig};
use proptest::prelude::*;

/// Moderate values, where the arithmetic does not overflow.
fn moderate() -> impl Strategy<Value = f32> + Clone {
    -10.0f32..10.0
}

/// Any finite `f32`, moderate ones most of the time, but also up to `±f32::MAX`, where
/// intermediate results overflow to infinity.
fn any_finite() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        4 => moderate(),
        1 => -1e6f32..1e6,
        1 => any::<f32>().prop_filter("finite", |v| v.is_finite()),
        1 => prop::sample::select(vec![f32::MAX, f32::MIN, f32::MIN_POSITIVE, -0.0, 0.0]),
    ]
}

fn non_finite() -> impl Strategy<Value = f32> + Clone {
    prop::sample::select(vec![f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -f32::NAN])
}

fn pairs(len: usize) -> impl Strategy<Value = Vec<(f32, f32)>> {
    prop::collection::vec((moderate(), moderate()), 1..len)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn output_and_integral_stay_within_limits(
        spec in common::spec(),
        ops in common::ops(any_finite(), 120),
    ) {
        common::stays_within_limits(spec.config::<f32>(), &ops)?;
    }

    #[test]
    fn f64_output_and_integral_stay_within_limits(
        spec in common::spec(),
        ops in common::ops(any_finite().prop_map(f64::from), 120),
    ) {
        common::stays_within_limits(spec.config::<f64>(), &ops)?;
    }

    /// A non-finite sample (a dropped sensor frame) holds the last output, and afterwards
    /// the controller is bit for bit the one that never saw it.
    #[test]
    fn non_finite_input_holds_and_leaves_no_trace(
        spec in common::spec(),
        samples in prop::collection::vec(
            (moderate(), moderate(), prop::option::weighted(0.2, (non_finite(), 0u8..3))),
            1..120,
        ),
    ) {
        let config = spec.config::<f32>();
        let mut pid = Pid::new(config).unwrap();
        let mut twin = Pid::new(config).unwrap();
        for (r, y, bad) in samples {
            match bad {
                Some((value, which)) => {
                    let (r, y) = match which {
                        0 => (value, y),
                        1 => (r, value),
                        _ => (value, value),
                    };
                    let held = twin.last_output();
                    prop_assert_eq!(pid.update(r, y).to_bits(), held.to_bits());
                    prop_assert_eq!(pid.track_manual(r, y, 0.0).to_bits(), held.to_bits());
                    prop_assert_eq!(pid.track_manual(0.0, 0.0, value).to_bits(), held.to_bits());
                }
                None => {
                    prop_assert_eq!(pid.update(r, y).to_bits(), twin.update(r, y).to_bits());
                    prop_assert_eq!(pid.terms(), twin.terms());
                    prop_assert_eq!(pid.integral().to_bits(), twin.integral().to_bits());
                }
            }
        }
    }

    #[test]
    fn p_only_output_is_exactly_kp_times_weighted_error(
        spec in common::spec(),
        inputs in pairs(60),
    ) {
        common::p_only_is_exact::<f32>(&spec, &inputs)?;
        // Spelled out in plain f32 arithmetic, without the trait.
        let mut pid = Pid::new(PidConfig {
            setpoint_weight: spec.setpoint_weight,
            ..PidConfig::new(Gains::new(spec.kp, 0.0, 0.0), H, -1e9, 1e9)
        })
        .unwrap();
        for (r, y) in inputs {
            prop_assert_eq!(pid.update(r, y), spec.kp * (spec.setpoint_weight * r - y));
        }
    }

    #[test]
    fn setpoint_step_gives_no_derivative_kick(
        spec in common::spec(),
        measurements in prop::collection::vec(moderate(), 2..80),
        setpoints in (moderate(), moderate()),
        step_at in 0usize..80,
    ) {
        common::no_derivative_kick::<f32>(&spec, &measurements, setpoints, step_at)?;
    }

    /// After five seconds at the upper limit, a reversed error brings the output off the
    /// limit within two samples, with either anti-windup scheme, even with an integrator
    /// allowed far beyond the output range.
    #[test]
    fn anti_windup_leaves_saturation_within_a_few_samples(
        kp in 0.5f32..5.0,
        ki in 1.0f32..20.0,
        kd in 0.0f32..0.1,
        high in 0.5f32..2.0,
        reversed in 0.2f32..2.0,
        tracking_fraction in 0.05f32..1.0,
        back_calculation in any::<bool>(),
    ) {
        common::anti_windup_leaves_saturation::<f32>(
            (kp, ki, kd), high, reversed, tracking_fraction, back_calculation,
        )?;
    }

    #[test]
    fn manual_to_auto_transfer_is_bumpless(
        spec in common::bumpless_spec(),
        history in pairs(30),
        hold in (moderate(), moderate()),
        manual in -1000.0f32..1000.0,
    ) {
        common::manual_to_auto_is_bumpless(spec.config::<f32>(), &history, hold, manual)?;
    }

    #[test]
    fn gain_change_is_bumpless(
        spec in common::bumpless_spec(),
        history in pairs(20),
        hold in (moderate(), moderate()),
        new in (0.0f32..10.0, 0.0f32..20.0, 0.0f32..0.5),
    ) {
        let gains = Gains::new(new.0, new.1, new.2);
        common::gain_change_is_bumpless(spec.config::<f32>(), &history, hold, gains)?;
    }
}

const H: f32 = common::H;

/// The comparison the anti-windup property needs: the same five seconds against the limit
/// with no protection (and an integrator allowed to grow to ±1000) keeps the output pinned
/// for longer than it was saturated: over nine seconds here.
#[test]
fn unprotected_integrator_stays_saturated_long_after_the_reversal() {
    let base = PidConfig {
        integral_min: -1000.0,
        integral_max: 1000.0,
        ..PidConfig::new(Gains::new(1.0, 5.0, 0.0), H, -1.0, 1.0)
    };
    let wait = |anti_windup| {
        common::samples_to_leave_saturation(
            PidConfig {
                anti_windup,
                ..base
            },
            1.0,
            -0.5,
            2000,
        )
    };
    let unprotected = wait(AntiWindup::None);
    assert!(unprotected > SATURATED, "left after {unprotected}");
    assert!(wait(AntiWindup::Conditional) <= 2);
    assert!(
        wait(AntiWindup::BackCalculation {
            tracking_time_s: 0.2
        }) <= 2
    );
}

/// The property above would catch a kick: on error, the same step does kick.
#[test]
fn derivative_on_error_does_kick() {
    let config = PidConfig {
        derivative_on: DerivativeOn::Error,
        ..PidConfig::new(Gains::new(1.0, 0.0, 0.1), H, -100.0, 100.0)
    };
    let mut pid = Pid::new(config).unwrap();
    pid.update(0.0, 0.0);
    pid.update(1.0, 0.0);
    assert_eq!(pid.terms().d, 0.1 / H);
    let mut on_measurement = Pid::new(PidConfig {
        derivative_on: DerivativeOn::Measurement,
        ..config
    })
    .unwrap();
    on_measurement.update(0.0, 0.0);
    on_measurement.update(1.0, 0.0);
    assert_eq!(on_measurement.terms().d, 0.0);
}

/// Huge finite inputs overflow intermediate results to infinity; the controller holds its
/// output instead of returning NaN or leaving its limits.
#[test]
fn overflowing_inputs_hold_the_output() {
    let mut pid = Pid::new(PidConfig::new(Gains::new(10.0, 1.0, 1.0), H, -1.0, 1.0)).unwrap();
    let u = pid.update(0.5, 0.0);
    assert_eq!(pid.update(f32::MAX, f32::MIN), u);
    let ops = [
        Op::Update(f32::MAX, -f32::MAX),
        Op::Update(f32::MIN, f32::MAX),
    ];
    let spec = Spec {
        kp: 50.0,
        ki: 200.0,
        kd: 5.0,
        sample_time_s: 0.001,
        output: (-1.0, 2.0),
        integral: (-3.0, 3.0),
        windup: 2,
        tracking_time_s: 0.01,
        derivative_on_error: true,
        filter_s: 0.0,
        setpoint_weight: 1.0,
        feed_forward: 2.0,
        rate: Some(1000.0),
    };
    common::stays_within_limits(spec.config::<f32>(), &ops).unwrap();
}
