//! Behaviour at the edges, each against a closed form or a twin controller: downward and
//! upward windup with conditional integration, back-calculation without integral action,
//! `DualPid::reset`, samples whose intermediate results overflow, and the documented
//! tie rules of `Scalar::min_of` / `max_of`. (Each test here fails for some change of
//! the controller's logic that the other suites let through: see README "Reliability".)
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use pid_nostd::fixed::types::{I16F16, I32F32};
use pid_nostd::{
    sample_time, AntiWindup, DerivativeOn, DualPid, DualPidConfig, Gains, Pid, PidConfig, Scalar,
    Twist,
};

/// PI, kp = 1, ki = 16 at 64 Hz (h = 1/64 s, exact in binary): `ki·h = 0.25`, so with an
/// error of ±0.5 every integral step is ±0.125, exact in `f32` and in `I16F16`.
fn pi_config<T: Scalar>() -> PidConfig<T> {
    PidConfig::new(Gains::new(1.0, 16.0, 0.0), 1.0 / 64.0, -1.0, 1.0).map(T::from_f32)
}

fn run<T: Scalar>(pid: &mut Pid<T>, r: f32, y: f32, n: usize) -> Vec<f32> {
    (0..n)
        .map(|_| pid.update(T::from_f32(r), T::from_f32(y)).to_f32())
        .collect()
}

/// The output limit `sign` (−1 lower, +1 upper) approached and held, then left.
fn windup_and_recovery<T: Scalar>(sign: f32) {
    let mut pid = Pid::new(pi_config::<T>()).unwrap();
    // e = sign·0.5: P = sign·0.5 and the integral steps by sign·0.125 while the output
    // is not pushed past the limit. At the fifth sample the output is exactly on the
    // limit (not past it), so that step is still taken; from the sixth on the output is
    // past the limit and the integral stops, at sign·0.625.
    let out = run(&mut pid, 0.5 * sign, 0.0, 20);
    let want = [0.5, 0.625, 0.75, 0.875, 1.0, 1.0];
    for (k, w) in want.iter().enumerate() {
        assert_eq!(out[k], w * sign, "sample {k}: {out:?}");
    }
    assert!(out[5..].iter().all(|&u| u == sign), "{out:?}");
    assert_eq!(pid.integral().to_f32(), 0.625 * sign, "frozen integral");
    // The error reverses: the output leaves the limit at once (P flips to −sign·0.5
    // against an integral that was not wound up) and walks back by 0.125 per sample.
    let back = run(&mut pid, -0.5 * sign, 0.0, 6);
    let want = [0.125, 0.0, -0.125, -0.25, -0.375, -0.5];
    for (k, w) in want.iter().enumerate() {
        assert_eq!(back[k], w * sign, "after reversal, sample {k}: {back:?}");
    }
}

#[test]
fn conditional_integration_stops_at_the_lower_limit_and_recovers_at_once() {
    windup_and_recovery::<f32>(-1.0);
    windup_and_recovery::<f64>(-1.0);
    windup_and_recovery::<I16F16>(-1.0);
    windup_and_recovery::<I32F32>(-1.0);
}

#[test]
fn conditional_integration_stops_at_the_upper_limit_and_recovers_at_once() {
    windup_and_recovery::<f32>(1.0);
    windup_and_recovery::<I16F16>(1.0);
}

#[test]
fn back_calculation_leaves_a_p_controller_without_bias() {
    // No integral action: saturating the output must not leave an offset behind.
    let config = PidConfig {
        anti_windup: AntiWindup::BackCalculation {
            tracking_time_s: 0.05,
        },
        ..PidConfig::new(Gains::new(2.0_f32, 0.0, 0.0), 0.02, -1.0, 1.0)
    };
    let mut pid = Pid::new(config).unwrap();
    for _ in 0..50 {
        assert_eq!(pid.update(3.0, 0.0), 1.0);
    }
    assert_eq!(pid.integral(), 0.0);
    assert_eq!(
        pid.update(0.2, 0.0),
        0.4,
        "exactly kp·e once inside the limits"
    );
    // With integral action the same saturation is tracked back to the limit.
    let mut pi = Pid::new(PidConfig {
        gains: Gains::new(2.0, 5.0, 0.0),
        ..config
    })
    .unwrap();
    for _ in 0..50 {
        pi.update(3.0, 0.0);
    }
    // Tracked towards 1 − P = −5 and stopped by the integrator's lower limit.
    assert_eq!(pi.integral(), -1.0);
}

fn dual_config() -> DualPidConfig<f32> {
    let linear = PidConfig {
        derivative_filter_s: 0.04,
        ..PidConfig::new(Gains::new(1.2, 4.0, 0.05), 0.02, -1.0, 1.0)
    };
    let angular = PidConfig {
        derivative_on: DerivativeOn::Error,
        output_rate_limit: Some(20.0),
        ..PidConfig::new(Gains::new(2.0, 6.0, 0.02), 0.02, -0.5, 2.0)
    };
    DualPidConfig { linear, angular }
}

#[test]
fn dual_reset_gives_back_the_first_sample_behaviour_on_both_channels() {
    let mut pid = DualPid::new(dual_config()).unwrap();
    let steps = [
        (Twist::new(0.5, 1.0), Twist::new(0.1, -0.2)),
        (Twist::new(0.5, 1.0), Twist::new(0.3, 0.4)),
        (Twist::new(-0.2, 0.0), Twist::new(0.2, 0.9)),
    ];
    let fresh: Vec<Twist<f32>> = {
        let mut new = DualPid::new(dual_config()).unwrap();
        steps.iter().map(|&(r, y)| new.update(r, y)).collect()
    };
    for _ in 0..40 {
        pid.update(Twist::new(0.5, 1.0), Twist::new(0.0, 0.0));
    }
    assert_ne!(pid.linear.integral(), 0.0);
    assert_ne!(pid.angular.last_output(), 0.0);
    pid.reset();
    assert_eq!(pid.linear.integral(), 0.0);
    assert_eq!(pid.angular.integral(), 0.0);
    assert_eq!(pid.linear.last_output(), 0.0);
    assert_eq!(pid.angular.last_output(), 0.0);
    let again: Vec<Twist<f32>> = steps.iter().map(|&(r, y)| pid.update(r, y)).collect();
    assert_eq!(
        again, fresh,
        "no D kick, no integral, no slew from before the reset"
    );
}

/// `op` is refused as a whole: it returns the last output, and afterwards the controller
/// answers as a twin that never saw it.
fn leaves_no_trace(config: PidConfig<f32>, warm: &[(f32, f32)], op: impl Fn(&mut Pid<f32>) -> f32) {
    let mut pid = Pid::new(config).unwrap();
    let mut twin = pid;
    for &(r, y) in warm {
        pid.update(r, y);
        twin.update(r, y);
    }
    let before = pid.last_output();
    assert_eq!(
        op(&mut pid),
        before,
        "the refused sample returns the last output"
    );
    for (r, y) in [(0.3, 0.1), (0.3, 0.2), (-0.1, 0.25)] {
        assert_eq!(pid.update(r, y), twin.update(r, y), "a trace was left");
    }
    assert_eq!(pid.integral(), twin.integral());
    assert_eq!(pid.terms(), twin.terms());
}

#[test]
fn a_sample_whose_arithmetic_overflows_leaves_no_trace() {
    let base = PidConfig::new(Gains::new(1.0_f32, 2.0, 0.0), 0.02, -1.0, 1.0);
    let warm = [(0.2, 0.0), (0.2, 0.1)];
    // r − y overflows: the P term is infinite; D (kd = 0) and the integral (its step
    // frozen by the anti-windup) stay finite.
    leaves_no_trace(base, &warm, |pid| pid.update(3e38, -3e38));
    // Setpoint weight 0 keeps P finite, but the error r − y is infinite: without
    // integral action its step is 0·∞, NaN, the only non-finite value of the sample.
    let no_i = PidConfig {
        gains: Gains::new(1.0, 0.0, 0.0),
        setpoint_weight: 0.0,
        ..base
    };
    leaves_no_trace(no_i, &warm, |pid| pid.update(3e38, -3e38));
    // A measurement that jumps across the whole f32 range: the D term overflows.
    let pd = PidConfig {
        gains: Gains::new(1.0, 2.0, 0.5),
        derivative_filter_s: 0.01,
        ..base
    };
    leaves_no_trace(pd, &[(0.0, -3e38)], |pid| pid.update(0.0, 3e38));
}

#[test]
fn manual_samples_that_cannot_be_tracked_leave_no_trace() {
    let base = PidConfig::new(Gains::new(1.0_f32, 2.0, 0.0), 0.02, -1.0, 1.0);
    // An infinite manual output is ignored like a NaN one.
    leaves_no_trace(base, &[(0.2, 0.0)], |pid| {
        pid.track_manual(0.2, 0.1, f32::INFINITY)
    });
    // Right after a reset (no D history yet), an infinite measurement.
    leaves_no_trace(base, &[], |pid| pid.track_manual(0.2, f32::INFINITY, 0.3));
    // kp = 0 and an error of ∞ make the P term 0·∞: the integral to absorb it is NaN.
    let no_p = PidConfig {
        gains: Gains::new(0.0, 2.0, 0.0),
        ..base
    };
    leaves_no_trace(no_p, &[(0.2, 0.0)], |pid| {
        pid.track_manual(3e38, -3e38, 0.3)
    });
    // A filtered D term that overflows while the integral it feeds stays finite.
    let pd = PidConfig {
        gains: Gains::new(1.0, 2.0, 0.5),
        derivative_filter_s: 0.01,
        ..base
    };
    leaves_no_trace(pd, &[(0.0, -3e38)], |pid| pid.track_manual(0.0, 3e38, 0.3));
}

#[test]
fn a_gain_change_whose_bumpless_correction_overflows_is_refused() {
    let config = PidConfig::new(Gains::new(1.0_f32, 2.0, 0.0), 0.02, -1.0, 1.0);
    let mut pid = Pid::new(config).unwrap();
    pid.update(1e30, 0.0); // P = 1e30, limited to 1
    let mut twin = pid;
    // The new P term for the last inputs, 1e10 · 1e30, is infinite.
    assert!(pid.set_gains(Gains::new(1e10, 2.0, 0.0)).is_err());
    for (r, y) in [(0.3, 0.1), (0.3, 0.2)] {
        assert_eq!(
            pid.update(r, y),
            twin.update(r, y),
            "the refusal changed something"
        );
    }
}

#[test]
fn min_and_max_keep_the_first_of_equal_or_unordered_values() {
    fn check<T: Scalar>() {
        let (one, two) = (T::ONE, T::ONE.add_sat(T::ONE));
        assert_eq!(one.min_of(two), one);
        assert_eq!(two.min_of(one), one);
        assert_eq!(one.max_of(two), two);
        assert_eq!(two.max_of(one), two);
        assert_eq!(two.clamp_to(T::ZERO, one), one);
    }
    check::<f32>();
    check::<f64>();
    check::<I16F16>();
    // Equal but distinguishable: the sign of zero. The first is kept, as documented.
    assert!(0.0_f32.min_of(-0.0).is_sign_positive());
    assert!((-0.0_f32).min_of(0.0).is_sign_negative());
    assert!(0.0_f32.max_of(-0.0).is_sign_positive());
    assert!((-0.0_f32).max_of(0.0).is_sign_negative());
    // Unordered: NaN first stays NaN, NaN second is ignored.
    assert!(f32::NAN.min_of(1.0).is_nan());
    assert_eq!(1.0_f32.min_of(f32::NAN), 1.0);
    assert!(f32::NAN.max_of(1.0).is_nan());
    assert_eq!(1.0_f32.max_of(f32::NAN), 1.0);
}

#[test]
fn a_period_that_is_not_positive_is_left_for_new_to_refuse() {
    // Converted as from_f32 does (not an InexactSampleTime), so Pid::new names the field.
    assert_eq!(sample_time::<I16F16>(-0.001), Ok(I16F16::from_f32(-0.001)));
    assert_eq!(sample_time::<I16F16>(0.0), Ok(I16F16::ZERO));
    assert!(sample_time::<I16F16>(f32::NAN).is_ok());
    assert!(sample_time::<I16F16>(0.001).is_err());
}
