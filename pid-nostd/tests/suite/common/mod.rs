//! Strategies and scalar-generic properties shared by the f32 and fixed-point test files.
//!
//! Each property is a generic function over [`Scalar`] returning `TestCaseResult`, so the
//! f32 and I16F16 files state the same behaviour once and differ only in their inputs.

#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

use pid_nostd::{AntiWindup, DerivativeOn, Gains, Pid, PidConfig, Scalar};
use proptest::prelude::*;
use proptest::test_runner::TestCaseResult;

/// Sample time of the robot's loop (50 Hz).
pub const H: f32 = 0.02;

/// A configuration drawn in `f32` and converted to the scalar under test, so one strategy
/// serves every type. Every field is in a range that `I16F16` can hold, and every option
/// is exercised: all anti-windup modes, D on measurement or error, filter, setpoint weight,
/// feed-forward, slew limit, asymmetric and pinned (`min == max`) limits.
#[derive(Clone, Debug)]
pub struct Spec {
    pub kp: f32,
    pub ki: f32,
    pub kd: f32,
    pub sample_time_s: f32,
    pub output: (f32, f32),
    pub integral: (f32, f32),
    /// 0: none, 1: conditional, 2: back-calculation.
    pub windup: u8,
    pub tracking_time_s: f32,
    pub derivative_on_error: bool,
    pub filter_s: f32,
    pub setpoint_weight: f32,
    pub feed_forward: f32,
    pub rate: Option<f32>,
}

impl Spec {
    pub fn gains<T: Scalar>(&self) -> Gains<T> {
        Gains::new(
            T::from_f32(self.kp),
            T::from_f32(self.ki),
            T::from_f32(self.kd),
        )
    }

    pub fn config<T: Scalar>(&self) -> PidConfig<T> {
        let f = T::from_f32;
        // On fixed point, h/Tt and rate·h of at least 50 LSB of I16F16, which `new` always
        // accepts (within `MAX_COEFFICIENT_ERROR`; the boundary itself is tested in
        // fixed_integrator.rs); floating point takes the drawn values as they are.
        let fixed = T::from_f32(f32::NAN).is_finite();
        let h = self.sample_time_s;
        let tracking_time_s = if fixed {
            self.tracking_time_s.min(1000.0 * h)
        } else {
            self.tracking_time_s
        };
        let rate = if fixed {
            self.rate.map(|r| r.max(1e-3 / h))
        } else {
            self.rate
        };
        PidConfig {
            integral_min: f(self.integral.0),
            integral_max: f(self.integral.1),
            anti_windup: match self.windup {
                0 => AntiWindup::None,
                1 => AntiWindup::Conditional,
                _ => AntiWindup::BackCalculation {
                    tracking_time_s: f(tracking_time_s),
                },
            },
            derivative_on: if self.derivative_on_error {
                DerivativeOn::Error
            } else {
                DerivativeOn::Measurement
            },
            derivative_filter_s: f(self.filter_s),
            setpoint_weight: f(self.setpoint_weight),
            feed_forward: f(self.feed_forward),
            output_rate_limit: rate.map(f),
            ..PidConfig::new(
                self.gains(),
                f(self.sample_time_s),
                f(self.output.0),
                f(self.output.1),
            )
        }
    }
}

/// An ordered pair in `[-range, range]`, now and then with both ends equal.
pub fn limits(range: f32) -> impl Strategy<Value = (f32, f32)> {
    prop_oneof![
        9 => (-range..range, -range..range).prop_map(|(a, b)| (a.min(b), a.max(b))),
        1 => (-range..range).prop_map(|a| (a, a)),
    ]
}

pub fn gains_f32() -> impl Strategy<Value = (f32, f32, f32)> {
    (0.0f32..50.0, 0.0f32..200.0, 0.0f32..5.0)
}

/// Any valid configuration (within `I16F16`'s range; see [`Spec::config`] for its precision).
pub fn spec() -> impl Strategy<Value = Spec> {
    (
        gains_f32(),
        0.001f32..0.1,
        limits(1000.0),
        limits(2000.0),
        (0u8..3, 0.001f32..10.0),
        (any::<bool>(), prop_oneof![Just(0.0f32), 0.0f32..0.5]),
        (0.0f32..1.5, -2.0f32..2.0),
        prop::option::of(0.01f32..1000.0),
    )
        .prop_map(
            |((kp, ki, kd), h, output, integral, (windup, tt), (on_error, tf), (b, ff), rate)| {
                Spec {
                    kp,
                    ki,
                    kd,
                    sample_time_s: h,
                    output,
                    integral,
                    windup,
                    tracking_time_s: tt,
                    derivative_on_error: on_error,
                    filter_s: tf,
                    setpoint_weight: b,
                    feed_forward: ff,
                    rate,
                }
            },
        )
}

/// A configuration for the bumpless-transfer properties: moderate gains and a wide
/// integrator, so the integral that absorbs a transfer is never at its limit (the one case
/// where a transfer must bump, by the excess).
pub fn bumpless_spec() -> impl Strategy<Value = Spec> {
    (
        spec(),
        0.0f32..10.0,
        0.0f32..20.0,
        0.0f32..0.5,
        0.005f32..0.05,
    )
        .prop_map(|(spec, kp, ki, kd, h)| Spec {
            kp,
            ki,
            kd,
            sample_time_s: h,
            integral: (-10_000.0, 10_000.0),
            ..spec
        })
}

/// What a firmware does to a controller.
#[derive(Clone, Debug)]
pub enum Op<T> {
    Update(T, T),
    Manual(T, T, T),
    SetGains(Gains<T>),
    Reset,
}

pub fn ops<T: Scalar>(
    input: impl Strategy<Value = T> + Clone,
    len: usize,
) -> impl Strategy<Value = Vec<Op<T>>> {
    let op = prop_oneof![
        20 => (input.clone(), input.clone()).prop_map(|(r, y)| Op::Update(r, y)),
        2 => (input.clone(), input.clone(), input).prop_map(|(r, y, m)| Op::Manual(r, y, m)),
        1 => gains_f32().prop_map(|(p, i, d)| Op::SetGains(Gains::new(
            T::from_f32(p),
            T::from_f32(i),
            T::from_f32(d)
        ))),
        1 => Just(Op::Reset),
    ];
    prop::collection::vec(op, 1..len)
}

/// What rounding may account for when terms are added in another order: a few ulps of
/// f32 at the terms' magnitude, a few LSBs of fixed point.
fn rounding<T: Scalar>(pid: &Pid<T>) -> f32 {
    let t = pid.terms();
    let magnitude = [t.p, t.i, t.d, t.ff, t.output]
        .iter()
        .map(|v| v.to_f32().abs())
        .sum::<f32>();
    1e-6 * magnitude + 1e-4
}

fn within<T: Scalar>(value: T, lo: T, hi: T) -> bool {
    lo <= value && value <= hi
}

/// The output never leaves `[output_min, output_max]`, the integral never leaves
/// `[integral_min, integral_max]`, and the slew limit holds between automatic samples,
/// whatever the firmware does.
pub fn stays_within_limits<T: Scalar>(config: PidConfig<T>, ops: &[Op<T>]) -> TestCaseResult {
    let mut pid = Pid::new(config).expect("valid configuration");
    let (lo, hi) = (config.output_min, config.output_max);
    let (ilo, ihi) = (config.integral_min, config.integral_max);
    prop_assert!(within(pid.last_output(), lo, hi));
    for op in ops {
        let before = pid.last_output();
        match *op {
            Op::Update(r, y) => {
                let u = pid.update(r, y);
                prop_assert!(within(u, lo, hi), "output {u:?} outside [{lo:?}, {hi:?}]");
                prop_assert_eq!(pid.terms().output, u);
                if let Some(rate) = config.output_rate_limit {
                    let step = rate.to_f32() * config.sample_time_s.to_f32();
                    let moved = (u.to_f32() - before.to_f32()).abs();
                    // f32 rounding of `last ± step` and of `to_f32` itself.
                    let slack = 1e-5 * (step + hi.to_f32().abs() + lo.to_f32().abs()) + 1e-4;
                    prop_assert!(moved <= step + slack, "moved {moved} > {step}");
                }
            }
            Op::Manual(r, y, m) => {
                let u = pid.track_manual(r, y, m);
                prop_assert!(within(u, lo, hi));
            }
            Op::SetGains(g) => {
                // Valid gains; fixed point may refuse a kd whose coefficient overflows.
                let _ = pid.set_gains(g);
                prop_assert_eq!(pid.last_output(), before);
            }
            Op::Reset => pid.reset(),
        }
        let i = pid.integral();
        prop_assert!(
            within(i, ilo, ihi),
            "integral {i:?} outside [{ilo:?}, {ihi:?}]"
        );
    }
    Ok(())
}

/// With `ki = kd = 0` and no feed-forward the output is exactly `kp·(b·r − y)`, limited
/// (given an integrator range that holds 0, i.e. no configured bias; any anti-windup).
pub fn p_only_is_exact<T: Scalar>(spec: &Spec, inputs: &[(T, T)]) -> TestCaseResult {
    let spec = Spec {
        ki: 0.0,
        kd: 0.0,
        feed_forward: 0.0,
        rate: None,
        integral: (spec.integral.0.min(0.0), spec.integral.1.max(0.0)),
        ..spec.clone()
    };
    let config = spec.config::<T>();
    let mut pid = Pid::new(config).expect("valid configuration");
    let (kp, b) = (config.gains.kp, config.setpoint_weight);
    for &(r, y) in inputs {
        let expected = kp
            .mul_sat(b.mul_sat(r).sub_sat(y))
            .clamp_to(config.output_min, config.output_max);
        prop_assert_eq!(pid.update(r, y), expected);
    }
    Ok(())
}

/// With D on measurement the derivative never sees the setpoint: a controller whose
/// setpoint steps has, sample for sample, the same D term as one whose setpoint does not.
pub fn no_derivative_kick<T: Scalar>(
    spec: &Spec,
    measurements: &[T],
    setpoints: (T, T),
    step_at: usize,
) -> TestCaseResult {
    let spec = Spec {
        derivative_on_error: false,
        ..spec.clone()
    };
    let config = spec.config::<T>();
    let mut stepped = Pid::new(config).expect("valid configuration");
    let mut steady = Pid::new(config).expect("valid configuration");
    for (k, &y) in measurements.iter().enumerate() {
        let r = if k < step_at {
            setpoints.0
        } else {
            setpoints.1
        };
        stepped.update(r, y);
        steady.update(setpoints.0, y);
        prop_assert_eq!(stepped.terms().d, steady.terms().d, "sample {}", k);
    }
    Ok(())
}

/// How many samples after the error reverses the output is still at its upper limit,
/// after at least `SATURATED` samples (five seconds at 50 Hz) of saturation.
pub const SATURATED: usize = 250;

pub fn samples_to_leave_saturation<T: Scalar>(
    config: PidConfig<T>,
    high_setpoint: T,
    reversed_setpoint: T,
    max_wait: usize,
) -> usize {
    let mut pid = Pid::new(config).expect("valid configuration");
    // The plant is stuck at 0 (a robot against a wall): the error holds its sign.
    let y = T::ZERO;
    let mut saturated_for = 0;
    for _ in 0..10 * SATURATED {
        let u = pid.update(high_setpoint, y);
        saturated_for = if u == config.output_max {
            saturated_for + 1
        } else {
            0
        };
        if saturated_for >= SATURATED {
            break;
        }
    }
    assert!(saturated_for >= SATURATED, "never saturated");
    (0..max_wait)
        .find(|_| pid.update(reversed_setpoint, y) < config.output_max)
        .map_or(max_wait, |k| k + 1)
}

/// After five seconds at the upper limit (`high` against a plant stuck at 0), a reversed
/// setpoint (`-reversed`) brings the output off the limit within two samples, with either
/// anti-windup scheme, even with an integrator allowed far beyond the output range. The
/// configuration is built in `f32` and converted to `T`.
pub fn anti_windup_leaves_saturation<T: Scalar>(
    (kp, ki, kd): (f32, f32, f32),
    high: f32,
    reversed: f32,
    tracking_fraction: f32,
    back_calculation: bool,
) -> TestCaseResult {
    // Back-calculation with h ≤ Tt ≤ Ti = kp/ki, the textbook range.
    let anti_windup = if back_calculation {
        AntiWindup::BackCalculation {
            tracking_time_s: (tracking_fraction * kp / ki).max(H),
        }
    } else {
        AntiWindup::Conditional
    };
    let config = PidConfig {
        anti_windup,
        integral_min: -1000.0,
        integral_max: 1000.0,
        ..PidConfig::new(Gains::new(kp, ki, kd), H, -1.0, 1.0)
    }
    .map(T::from_f32);
    let waited =
        samples_to_leave_saturation(config, T::from_f32(high), T::from_f32(-reversed), 100);
    prop_assert!(
        waited <= 2,
        "still saturated {} samples after the reversal",
        waited
    );
    Ok(())
}

/// Manual for a second with the plant at rest, then automatic: the first automatic output
/// continues from the manual one (the integral has room, see the spec's limits).
pub fn manual_to_auto_is_bumpless<T: Scalar>(
    config: PidConfig<T>,
    history: &[(T, T)],
    hold: (T, T),
    manual: T,
) -> TestCaseResult {
    let mut pid = Pid::new(config).expect("valid configuration");
    for &(r, y) in history {
        pid.update(r, y);
    }
    let manual = manual.clamp_to(config.output_min, config.output_max);
    for _ in 0..50 {
        prop_assert_eq!(pid.track_manual(hold.0, hold.1, manual), manual);
    }
    let tolerance = rounding(&pid);
    let first_auto = pid.update(hold.0, hold.1);
    let bump = (first_auto.to_f32() - manual.to_f32()).abs();
    prop_assert!(
        bump <= tolerance,
        "bump {bump}: manual {manual:?} -> auto {first_auto:?}"
    );
    Ok(())
}

/// Retuning while the plant is at rest does not move the actuator: right after
/// `set_gains` the output equals that of a twin that kept the old gains.
pub fn gain_change_is_bumpless<T: Scalar>(
    config: PidConfig<T>,
    history: &[(T, T)],
    hold: (T, T),
    new_gains: Gains<T>,
) -> TestCaseResult {
    let mut retuned = Pid::new(config).expect("valid configuration");
    for &(r, y) in history {
        retuned.update(r, y);
    }
    retuned.update(hold.0, hold.1);
    let mut twin = retuned;
    if retuned.set_gains(new_gains).is_err() {
        return Ok(()); // fixed point: a kd whose coefficient does not fit
    }
    let tolerance = rounding(&retuned).max(rounding(&twin));
    let changed = retuned.update(hold.0, hold.1).to_f32();
    let kept = twin.update(hold.0, hold.1).to_f32();
    prop_assert!(
        (changed - kept).abs() <= tolerance,
        "bump: {kept} -> {changed}"
    );
    // And the terms still add up to the output the loop produced.
    let t = retuned.terms();
    if !t.saturated {
        let sum = t.p.add_sat(t.i).add_sat(t.d).add_sat(t.ff).to_f32();
        prop_assert!((sum - changed).abs() <= rounding(&retuned));
    }
    Ok(())
}
