//! The same properties on saturating fixed point (`I16F16`, some on `I32F32`), plus what
//! only fixed point has: extremes that must saturate, not panic (tests run in debug, with
//! overflow checks on), and agreement with `f32` in a closed loop.
#![cfg(feature = "fixed")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use crate::common;

use crate::common::{Op, Spec, H};
use pid_nostd::fixed::types::{I16F16, I32F32};
use pid_nostd::{AntiWindup, DerivativeOn, Gains, Pid, PidConfig, Scalar};
use proptest::prelude::*;

fn fx(value: f32) -> I16F16 {
    I16F16::from_f32(value)
}

fn moderate() -> impl Strategy<Value = I16F16> + Clone {
    (-10.0f32..10.0).prop_map(fx)
}

/// Any `I16F16`: moderate values most of the time, but every bit pattern is possible.
fn any_i16f16() -> impl Strategy<Value = I16F16> + Clone {
    prop_oneof![
        3 => moderate(),
        1 => any::<i32>().prop_map(I16F16::from_bits),
        1 => prop::sample::select(vec![I16F16::MIN, I16F16::MAX, I16F16::DELTA, -I16F16::DELTA]),
    ]
}

fn any_i32f32() -> impl Strategy<Value = I32F32> + Clone {
    prop_oneof![
        3 => (-10.0f32..10.0).prop_map(I32F32::from_f32),
        1 => any::<i64>().prop_map(I32F32::from_bits),
        1 => prop::sample::select(vec![I32F32::MIN, I32F32::MAX]),
    ]
}

fn pairs(len: usize) -> impl Strategy<Value = Vec<(I16F16, I16F16)>> {
    prop::collection::vec((moderate(), moderate()), 1..len)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn output_and_integral_stay_within_limits(
        spec in common::spec(),
        ops in common::ops(any_i16f16(), 120),
    ) {
        common::stays_within_limits(spec.config::<I16F16>(), &ops)?;
    }

    #[test]
    fn i32f32_output_and_integral_stay_within_limits(
        spec in common::spec(),
        ops in common::ops(any_i32f32(), 120),
    ) {
        common::stays_within_limits(spec.config::<I32F32>(), &ops)?;
    }

    /// Any bit pattern in every configuration field: either `Pid::new` refuses it, or the
    /// controller saturates within its limits; it never panics (overflow checks are on).
    #[test]
    fn arbitrary_bit_patterns_never_panic(
        bits in prop::collection::vec(any::<i32>(), 11),
        windup in 0u8..3,
        on_error in any::<bool>(),
        rate in any::<bool>(),
        ops in common::ops(any_i16f16(), 60),
    ) {
        let b = |k: usize| I16F16::from_bits(bits[k]);
        let config = PidConfig {
            integral_min: b(4),
            integral_max: b(5),
            anti_windup: match windup {
                0 => AntiWindup::None,
                1 => AntiWindup::Conditional,
                _ => AntiWindup::BackCalculation { tracking_time_s: b(6) },
            },
            derivative_on: if on_error { DerivativeOn::Error } else { DerivativeOn::Measurement },
            derivative_filter_s: b(7),
            setpoint_weight: b(8),
            feed_forward: b(9),
            output_rate_limit: rate.then(|| b(10)),
            ..PidConfig::new(
                Gains::new(b(0).abs(), b(1).abs(), b(2).abs()),
                b(3).abs(),
                b(0).min(b(1)),
                b(0).max(b(1)),
            )
        };
        if Pid::new(config).is_ok() {
            common::stays_within_limits(config, &ops)?;
        }
    }

    #[test]
    fn p_only_output_is_exactly_kp_times_weighted_error(
        spec in common::spec(),
        inputs in pairs(60),
    ) {
        common::p_only_is_exact::<I16F16>(&spec, &inputs)?;
    }

    #[test]
    fn setpoint_step_gives_no_derivative_kick(
        spec in common::spec(),
        measurements in prop::collection::vec(moderate(), 2..80),
        setpoints in (moderate(), moderate()),
        step_at in 0usize..80,
    ) {
        common::no_derivative_kick::<I16F16>(&spec, &measurements, setpoints, step_at)?;
    }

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
        common::anti_windup_leaves_saturation::<I16F16>(
            (kp, ki, kd), high, reversed, tracking_fraction, back_calculation,
        )?;
    }

    #[test]
    fn manual_to_auto_transfer_is_bumpless(
        spec in common::bumpless_spec(),
        history in pairs(30),
        hold in (moderate(), moderate()),
        manual in (-1000.0f32..1000.0).prop_map(fx),
    ) {
        common::manual_to_auto_is_bumpless(spec.config::<I16F16>(), &history, hold, manual)?;
    }

    #[test]
    fn gain_change_is_bumpless(
        spec in common::bumpless_spec(),
        history in pairs(20),
        hold in (moderate(), moderate()),
        new in (0.0f32..10.0, 0.0f32..20.0, 0.0f32..0.5),
    ) {
        let gains = Gains::new(fx(new.0), fx(new.1), fx(new.2));
        common::gain_change_is_bumpless(spec.config::<I16F16>(), &history, hold, gains)?;
    }

    /// I16F16 follows f32 in a closed loop: the same gains on a first-order plant
    /// (`tau·dy/dt = u − y`, simulated in f32) give trajectories within 0.05 of each other
    /// over six seconds of steps of up to 1.6 (the paper's route shape). Not tighter: the
    /// loops saturate and are slew-limited, and the sample at which they leave a limit can
    /// differ by one between the two number types, which the D term then carries for a
    /// few samples. Measured over 200 000 random cases of this very distribution: worst
    /// 0.035 (kd near 0.05, tau near 0.1); typical cases agree to 1e-3.
    #[test]
    fn i16f16_tracks_f32_in_a_closed_loop(
        kp in 0.2f32..3.0,
        ki in 0.5f32..5.0,
        kd in 0.0f32..0.05,
        tau in 0.1f32..1.0,
        start in -0.8f32..0.8,
        end in -0.8f32..0.8,
        back_calculation in any::<bool>(),
    ) {
        let f32_config = PidConfig {
            anti_windup: if back_calculation {
                AntiWindup::BackCalculation { tracking_time_s: 0.1 }
            } else {
                AntiWindup::Conditional
            },
            derivative_filter_s: 0.01,
            setpoint_weight: 0.8,
            feed_forward: 0.2,
            output_rate_limit: Some(20.0),
            ..PidConfig::new(Gains::new(kp, ki, kd), H, -1.0, 1.0)
        };
        let fixed_config = convert(&f32_config);
        let float = closed_loop(Pid::new(f32_config).unwrap(), tau, start, end);
        let fixed = closed_loop(Pid::new(fixed_config).unwrap(), tau, start, end);
        for (k, (a, b)) in float.iter().zip(&fixed).enumerate() {
            prop_assert!((a - b).abs() < 0.05, "sample {}: f32 {} vs I16F16 {}", k, a, b);
        }
    }
}

fn convert(config: &PidConfig<f32>) -> PidConfig<I16F16> {
    config.map(fx)
}

/// Three seconds at `start`, three at `end`, on `y += h/tau·(u − y)`; the measurements.
fn closed_loop<T: Scalar>(mut pid: Pid<T>, tau: f32, start: f32, end: f32) -> Vec<f32> {
    let mut y = 0.0f32;
    (0..300)
        .map(|k| {
            let r = if k < 150 { start } else { end };
            let u = pid.update(T::from_f32(r), T::from_f32(y)).to_f32();
            y += H / tau * (u - y);
            y
        })
        .collect()
}

/// Every combination of extreme inputs with large gains, in every mode: the output
/// saturates in the direction of the error, nothing panics.
#[test]
fn extremes_saturate_without_panicking() {
    fn run<T: Scalar + core::fmt::Debug>(values: &[T], big: T, h: T) {
        for windup in [
            AntiWindup::None,
            AntiWindup::Conditional,
            AntiWindup::BackCalculation { tracking_time_s: h },
        ] {
            for derivative_on in [DerivativeOn::Measurement, DerivativeOn::Error] {
                for rate in [None, Some(big)] {
                    let config = PidConfig {
                        integral_min: values[0],
                        integral_max: values[values.len() - 1],
                        anti_windup: windup,
                        derivative_on,
                        derivative_filter_s: h,
                        setpoint_weight: big,
                        feed_forward: big,
                        output_rate_limit: rate,
                        ..PidConfig::new(
                            Gains::new(big, big, big),
                            h,
                            values[0],
                            values[values.len() - 1],
                        )
                    };
                    let Ok(mut pid) = Pid::new(config) else {
                        continue;
                    };
                    for &r in values {
                        for &y in values {
                            let u = pid.update(r, y);
                            assert!(config.output_min <= u && u <= config.output_max);
                            pid.track_manual(y, r, y);
                            let _ = pid.set_gains(Gains::new(big, T::ZERO, big));
                            let _ = pid.terms();
                        }
                    }
                    // Held at the extremes, the output ends (ramps, if slew-limited) at the limit the
                    // error points to.
                    pid.reset();
                    let (lo, hi) = (values[0], values[values.len() - 1]);
                    let mut u = T::ZERO;
                    for _ in 0..5000 {
                        u = pid.update(hi, lo);
                    }
                    assert_eq!(
                        u, config.output_max,
                        "{windup:?} {derivative_on:?} {rate:?}"
                    );
                    pid.reset();
                    for _ in 0..5000 {
                        u = pid.update(lo, hi);
                    }
                    assert_eq!(
                        u, config.output_min,
                        "{windup:?} {derivative_on:?} {rate:?}"
                    );
                }
            }
        }
    }
    let i16 = [
        I16F16::MIN,
        -I16F16::ONE,
        -I16F16::DELTA,
        I16F16::ZERO,
        I16F16::DELTA,
        I16F16::ONE,
        I16F16::MAX,
    ];
    run(&i16, I16F16::from_num(1000), I16F16::from_num(0.5));
    run(&i16, I16F16::MAX, I16F16::DELTA);
    let i32 = [
        I32F32::MIN,
        -I32F32::ONE,
        I32F32::ZERO,
        I32F32::ONE,
        I32F32::MAX,
    ];
    run(&i32, I32F32::from_num(1_000_000), I32F32::from_num(0.5));
    run(&i32, I32F32::MAX, I32F32::DELTA);
}

/// Configurations fixed point cannot represent are refused, not wrapped.
#[test]
fn unrepresentable_coefficients_are_refused() {
    // kd / h = 1000 / 2⁻¹⁶ does not fit I16F16.
    let config = PidConfig::new(
        Gains::new(I16F16::ONE, I16F16::ZERO, I16F16::from_num(1000)),
        I16F16::DELTA,
        -I16F16::ONE,
        I16F16::ONE,
    );
    assert_eq!(
        Pid::new(config).err(),
        Some(pid_nostd::ConfigError::Overflow(
            "kd / (derivative_filter_s + sample_time_s)"
        ))
    );
    // A sample time that rounds to 0 in I16F16 is not positive.
    let config = Spec {
        sample_time_s: 1e-6,
        ..common_spec()
    }
    .config::<I16F16>();
    assert_eq!(
        Pid::new(config).err(),
        Some(pid_nostd::ConfigError::NotPositive("sample_time_s"))
    );
    // Set-gains refuses the same overflow and keeps the controller as it was.
    let mut pid = Pid::new(common_spec().config::<I16F16>()).unwrap();
    let before = pid.update(fx(1.0), fx(0.0));
    assert!(pid
        .set_gains(Gains::new(fx(1.0), fx(0.0), I16F16::MAX))
        .is_err());
    let mut twin = Pid::new(common_spec().config::<I16F16>()).unwrap();
    assert_eq!(twin.update(fx(1.0), fx(0.0)), before);
    assert_eq!(pid.update(fx(1.0), fx(0.5)), twin.update(fx(1.0), fx(0.5)));
    let ops = [Op::Update(I16F16::MAX, I16F16::MIN)];
    common::stays_within_limits(common_spec().config::<I16F16>(), &ops).unwrap();
}

fn common_spec() -> Spec {
    Spec {
        kp: 1.0,
        ki: 2.0,
        kd: 0.1,
        sample_time_s: H,
        output: (-1.0, 1.0),
        integral: (-1.0, 1.0),
        windup: 1,
        tracking_time_s: 0.1,
        derivative_on_error: false,
        filter_s: 0.01,
        setpoint_weight: 1.0,
        feed_forward: 0.0,
        rate: None,
    }
}
