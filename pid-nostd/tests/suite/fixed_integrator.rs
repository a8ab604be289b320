//! The fixed-point integrator (issue 16): small integral steps are neither lost nor biased,
//! and every coefficient a configuration is accepted with actually acts.
#![cfg(feature = "fixed")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pid_nostd::fixed::types::{I16F16, I32F32};
use pid_nostd::{AntiWindup, ConfigError, Gains, Pid, PidConfig, Scalar};

const H: f32 = 0.02;

/// `steps` updates at a constant error `error` (setpoint `error`, measurement 0) of a pure
/// I controller; the integral it ends with, in f64.
fn open_loop_integral<T: Scalar>(ki: f32, error: f32, steps: usize) -> f64 {
    let config = PidConfig::new(Gains::new(0.0, ki, 0.0), H, -10.0, 10.0);
    let mut pid = Pid::new(config.map(T::from_f32)).unwrap();
    for _ in 0..steps {
        pid.update(T::from_f32(error), T::ZERO);
    }
    f64::from(pid.integral().to_f32())
}

/// What the integral must be for the quantised gain, sample time and error.
fn exact_integral<T: Scalar>(ki: f32, error: f32, steps: usize) -> f64 {
    let q = |x: f32| f64::from(T::from_f32(x).to_f32());
    q(ki) * q(H) * q(error) * steps as f64
}

/// Issue 16, bug 1: at ki = 2 for 100 s, an error of ±1e-4 (under one LSB of I16F16 per
/// step) used to give an integral of 0 (positive) and −0.0763 (negative).
#[test]
fn steps_under_one_lsb_integrate_without_bias() {
    let lsb = f64::from(I16F16::DELTA.to_f32());
    for error in [1e-4f32, -1e-4, 3e-5, -3e-5, 0.037, -0.037] {
        let got = open_loop_integral::<I16F16>(2.0, error, 5000);
        let want = exact_integral::<I16F16>(2.0, error, 5000);
        assert!(
            (got - want).abs() <= lsb,
            "error {error}: integral {got}, exact {want}"
        );
        // No one-sided offset: a negative error gives the mirror image.
        let mirror = open_loop_integral::<I16F16>(2.0, -error, 5000);
        assert!(
            (got + mirror).abs() <= lsb,
            "error ±{error}: integrals {got} and {mirror}"
        );
    }
    // Where the error is represented closely, the integral is f32's.
    let fixed = open_loop_integral::<I16F16>(2.0, 0.037, 5000);
    let float = open_loop_integral::<f32>(2.0, 0.037, 5000);
    assert!(
        (fixed - float).abs() < 1e-3 * float,
        "{fixed} against f32 {float}"
    );
    // The same on I32F32, whose steps are far above its LSB: no drift either.
    let got = open_loop_integral::<I32F32>(2.0, -1e-4, 5000);
    let want = exact_integral::<I32F32>(2.0, -1e-4, 5000);
    assert!((got - want).abs() < 1e-8, "I32F32: {got} against {want}");
}

/// `y` of a first-order plant `K/(τs + 1)` (exact zero-order hold) under PI control for
/// `seconds`, from rest; the last measurement.
fn closed_loop<T: Scalar>(setpoint: f32, seconds: f32) -> f32 {
    let (gain, tau_s) = (10.0f32, 2.0f32);
    let config = PidConfig::new(Gains::new(0.05, 0.05, 0.0), H, -1.0, 1.0);
    let mut pid = Pid::new(config.map(T::from_f32)).unwrap();
    let a = (-H / tau_s).exp();
    let mut y = 0.0f32;
    for _ in 0..(seconds / H) as usize {
        let u = pid.update(T::from_f32(setpoint), T::from_f32(y)).to_f32();
        y = a * y + (1.0 - a) * gain * u;
    }
    y
}

/// Issue 16, bug 1, closed loop: a slow PI loop used to stop at +0.0061 (setpoint +0.5)
/// and +0.0092 (setpoint −0.5) off in I16F16, while f32 settles.
#[test]
fn a_slow_fixed_point_loop_settles_on_the_setpoint_both_ways() {
    for setpoint in [0.5f32, -0.5, 0.05, -0.05] {
        let float = closed_loop::<f32>(setpoint, 600.0);
        let fixed = closed_loop::<I16F16>(setpoint, 600.0);
        assert!(
            (float - setpoint).abs() < 1e-3,
            "f32 {float} for {setpoint}"
        );
        assert!(
            (fixed - setpoint).abs() < 1e-3,
            "I16F16 stops at {fixed} for setpoint {setpoint}"
        );
    }
}

/// Issue 16, bug 2: ki·h = 1e-5 is under one LSB of I16F16; it was accepted and the
/// integral never moved. Now it integrates as in f32.
#[test]
fn a_tiny_integral_gain_still_integrates() {
    let fixed = open_loop_integral::<I16F16>(0.0005, 0.5, 50_000);
    let float = open_loop_integral::<f32>(0.0005, 0.5, 50_000);
    assert!((float - 0.25).abs() < 1e-3, "f32 {float}");
    // ki itself rounds to 33 LSB in I16F16 (0.7 % high); that is the whole difference.
    assert!(
        (fixed - float).abs() < 0.01 * float,
        "I16F16 {fixed} vs f32 {float}"
    );
}

/// Issue 16, bug 2: a tracking gain h/Tt or a slew step rate·h that quantises to zero used
/// to be accepted and do nothing; now `new` names it. And (review of the fix) one only a
/// few LSB wide was truncated up to 31 % short; now h/Tt is rounded to nearest, rate·h
/// stays truncated (never a faster slew than asked), and either is refused by name when
/// more than 5 % off.
#[test]
fn coefficients_that_would_vanish_or_be_far_off_are_refused() {
    let base = PidConfig::new(Gains::new(1.0, 1.0, 0.0), H, -1.0, 1.0);
    let tracking = |tracking_time_s: f32| PidConfig {
        anti_windup: AntiWindup::BackCalculation { tracking_time_s },
        ..base
    };
    let slew = |rate: f32| PidConfig {
        output_rate_limit: Some(rate),
        ..base
    };
    let fixed = |c: PidConfig<f32>| Pid::new(c.map(I16F16::from_f32)).err();
    let (tt, rate) = (
        "sample_time_s / tracking_time_s",
        "output_rate_limit * sample_time_s",
    );
    // h/Tt = 0.26 LSB rounds to 0; 0.66 LSB rounds to 1, 53 % off; 6.56 LSB to 7, 6.8 % off.
    assert_eq!(fixed(tracking(5000.0)), Some(ConfigError::Vanishes(tt)));
    assert_eq!(fixed(tracking(2000.0)), Some(ConfigError::Imprecise(tt)));
    assert_eq!(fixed(tracking(200.0)), Some(ConfigError::Imprecise(tt)));
    // Up to 131 s it is at least 10 LSB: always within 5 %.
    for tt_s in [
        0.01_f32, 0.1, 1.0, 5.0, 13.0, 26.0, 30.0, 35.0, 60.0, 100.0, 131.0,
    ] {
        assert_eq!(fixed(tracking(tt_s)), None, "Tt = {tt_s} s");
    }
    // f32 represents every one of them: accepted there.
    for tt_s in [5000.0_f32, 2000.0, 200.0] {
        assert!(Pid::new(tracking(tt_s)).is_ok());
    }

    // rate·h = 0.66 LSB (0.0005/s) truncates to 0; 1.32 LSB (0.001/s) to 1, 24 % off.
    assert_eq!(fixed(slew(0.0005)), Some(ConfigError::Vanishes(rate)));
    assert_eq!(fixed(slew(0.001)), Some(ConfigError::Imprecise(rate)));
    assert!(Pid::new(slew(0.0005)).is_ok());
    // 13.1 LSB, truncated to 13: 0.8 % slow, accepted, and the output does move.
    let mut pid = Pid::new(slew(0.01).map(I16F16::from_f32)).unwrap();
    assert!(pid.update(I16F16::ONE, I16F16::ZERO) > I16F16::ZERO);
    // From 0.015/s it is at least 20 LSB: always within 5 %.
    for rate_per_s in [0.015_f32, 0.04, 0.1, 1.0, 100.0] {
        assert_eq!(fixed(slew(rate_per_s)), None, "rate {rate_per_s}/s");
    }
}

/// The slew step is never larger than the asked rate allows (truncated, not rounded up):
/// the first steps of a limited output move by at most `rate · h`.
#[test]
fn the_slew_step_never_exceeds_the_asked_rate() {
    for rate_per_s in [0.02_f32, 0.05, 0.3, 1.7] {
        let config = PidConfig {
            output_rate_limit: Some(rate_per_s),
            ..PidConfig::new(Gains::new(100.0, 0.0, 0.0), H, -1.0, 1.0)
        };
        let mut pid = Pid::new(config.map(I16F16::from_f32)).unwrap();
        let first = pid.update(I16F16::ONE, I16F16::ZERO).to_f32();
        let h = I16F16::from_f32(H).to_f32();
        let asked = I16F16::from_f32(rate_per_s).to_f32() * h;
        assert!(
            first > 0.0 && first <= asked,
            "{first} > {asked} at {rate_per_s}/s"
        );
        assert!(first >= 0.95 * asked, "{first} too slow at {rate_per_s}/s");
    }
}

/// `checked_div_nearest` against exact rational rounding (ties away from zero), on random
/// operands of every sign and on the type's edges.
#[test]
fn division_rounds_to_the_nearest_lsb_for_any_operands() {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let edges = [
        i32::MIN,
        i32::MIN + 1,
        -3,
        -2,
        -1,
        0,
        1,
        2,
        3,
        i32::MAX - 1,
        i32::MAX,
    ];
    let mut pairs: Vec<(i32, i32)> = edges
        .iter()
        .flat_map(|&a| edges.iter().map(move |&b| (a, b)))
        .collect();
    // Random bits, and random small magnitudes (quotients near the rounding points).
    for _ in 0..20_000 {
        let (a, b) = (next() as i32, next() as i32);
        pairs.push((a, b));
        pairs.push((a >> (next() % 31), b >> (next() % 31)));
    }
    for (a, b) in pairs {
        let got = I16F16::from_bits(a).checked_div_nearest(I16F16::from_bits(b));
        let want = if b == 0 {
            None
        } else {
            // round(a · 2^16 / b), ties away from zero, in exact integers.
            let (n, d) = (i128::from(a) << 16, i128::from(b));
            let q = (2 * n.abs() + d.abs()) / (2 * d.abs());
            let q = if (n < 0) != (d < 0) { -q } else { q };
            i32::try_from(q).ok().map(I16F16::from_bits)
        };
        assert_eq!(got, want, "{a} / {b} (bits)");
    }
}

/// The tracking gain is rounded to nearest: with Tt = 30 s, back-calculation pulls an
/// integral beyond the limit back at 44 LSB per unit of excess and sample, not 43.
#[test]
fn the_tracking_gain_is_rounded_to_nearest() {
    let h = I16F16::from_f32(H);
    let gain = h.checked_div_nearest(I16F16::from_num(30)).unwrap();
    assert_eq!(gain.to_bits(), 44);
    assert_eq!(h.checked_div(I16F16::from_num(30)).unwrap().to_bits(), 43);
    // Negative operands round the same way, away from zero.
    let neg = (-h).checked_div_nearest(I16F16::from_num(30)).unwrap();
    assert_eq!(neg.to_bits(), -44);
    assert_eq!(h.checked_div_nearest(I16F16::ZERO), None);
    assert_eq!(I16F16::MAX.checked_div_nearest(I16F16::from_bits(1)), None);
}

/// Review of issue 16: a finite reading beyond the fixed-point range is a reading at the
/// limit (a saturated sensor), not a missing frame that holds the output forever.
#[test]
fn a_reading_beyond_the_range_saturates_and_only_non_finite_is_missing() {
    assert_eq!(I16F16::checked_from_f32(40_000.0), Some(I16F16::MAX));
    assert_eq!(I16F16::checked_from_f32(-40_000.0), Some(I16F16::MIN));
    assert_eq!(I16F16::checked_from_f32(0.25), Some(I16F16::from_num(0.25)));
    for missing in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(I16F16::checked_from_f32(missing), None);
        assert_eq!(f32::checked_from_f32(missing), None);
    }
    // The loop keeps acting on the saturated reading: the output falls to its minimum.
    let mut pid =
        Pid::new(PidConfig::new(Gains::new(1.0, 1.0, 0.0), H, -1.0, 1.0).map(I16F16::from_f32))
            .unwrap();
    let r = I16F16::from_f32(0.5);
    let mut out = pid.update_or_hold(r, I16F16::checked_from_f32(0.5));
    for _ in 0..10 {
        out = pid.update_or_hold(r, I16F16::checked_from_f32(1e9));
    }
    assert_eq!(out, I16F16::from_num(-1));
}

/// Issue 16, bug 2: an f32 `ki·h` that overflows to infinity is refused, not run.
#[test]
fn an_integral_coefficient_that_overflows_is_refused() {
    let config = PidConfig::new(Gains::new(1.0, 3e38_f32, 0.0), 10.0, -1.0, 1.0);
    assert_eq!(
        Pid::new(config).err(),
        Some(ConfigError::Overflow("ki * sample_time_s"))
    );
    let mut pid = Pid::new(PidConfig::new(
        Gains::new(1.0_f32, 1.0, 0.0),
        10.0,
        -1.0,
        1.0,
    ))
    .unwrap();
    assert_eq!(
        pid.set_gains(Gains::new(1.0, 3e38, 0.0)),
        Err(ConfigError::Overflow("ki * sample_time_s"))
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// For any integral gain and any small constant error (down to a fraction of an LSB
    /// per step), the I16F16 integral is the exact sum of its steps, within one LSB.
    #[test]
    fn small_steps_sum_exactly(ki in 0.001f32..5.0, error in -2e-3f32..2e-3, steps in 1usize..3000) {
        let got = open_loop_integral::<I16F16>(ki, error, steps);
        let want = exact_integral::<I16F16>(ki, error, steps);
        let lsb = f64::from(I16F16::DELTA.to_f32());
        proptest::prop_assert!((got - want).abs() <= lsb, "integral {} against exact {}", got, want);
    }
}

/// Review of issue 16: kd/(Tf + h) under one LSB (kd = 1e-4, Tf = 10 s in I16F16) used to
/// be accepted with a dead D term; `new` and `set_gains` now name it.
#[test]
fn a_derivative_coefficient_that_would_vanish_is_refused() {
    let config = PidConfig {
        derivative_filter_s: 10.0,
        ..PidConfig::new(Gains::new(1.0, 0.0, 1e-4), H, -1.0, 1.0)
    };
    let vanishes = Some(ConfigError::Vanishes(
        "kd / (derivative_filter_s + sample_time_s)",
    ));
    assert_eq!(Pid::new(config.map(I16F16::from_f32)).err(), vanishes);
    assert!(Pid::new(config).is_ok());
    let mut pid = Pid::new(
        PidConfig {
            gains: Gains::new(1.0, 0.0, 0.0),
            ..config
        }
        .map(I16F16::from_f32),
    )
    .unwrap();
    let tiny = Gains::new(1.0, 0.0, 1e-4).map(I16F16::from_f32);
    assert_eq!(pid.set_gains(tiny).err(), vanishes);
}

/// Floating point is never refused as imprecise: even where the `f32` used to judge a
/// coefficient is a subnormal 33 % off (an `f64` period of 2.1e-45 s), `f64` itself holds
/// `h/Tt` exactly.
#[test]
fn floating_point_is_never_refused_as_imprecise() {
    let config = PidConfig {
        anti_windup: AntiWindup::BackCalculation {
            tracking_time_s: 2.1e-44_f64,
        },
        output_rate_limit: Some(1e-30),
        ..PidConfig::new(Gains::new(1.0_f64, 0.0, 0.0), 2.1e-45, -1.0, 1.0)
    };
    assert_eq!(Pid::new(config).err(), None);
}

/// `ConfigError::field` names what each variant names (the C API maps errors by it).
#[test]
fn every_config_error_gives_its_field() {
    for (error, field) in [
        (ConfigError::NonFinite("ki"), "ki"),
        (ConfigError::NotPositive("sample_time_s"), "sample_time_s"),
        (ConfigError::Negative("kd"), "kd"),
        (
            ConfigError::InvertedLimits("output_min > output_max"),
            "output_min > output_max",
        ),
        (
            ConfigError::Overflow("derivative_filter_s"),
            "derivative_filter_s",
        ),
        (
            ConfigError::Vanishes("sample_time_s / tracking_time_s"),
            "sample_time_s / tracking_time_s",
        ),
        (
            ConfigError::Imprecise("output_rate_limit * sample_time_s"),
            "output_rate_limit * sample_time_s",
        ),
    ] {
        assert_eq!(error.field(), field, "{error:?}");
    }
}
