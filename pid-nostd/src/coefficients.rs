//! Validation of a [`PidConfig`] and the coefficients [`Pid::update`](crate::Pid::update)
//! runs on, computed once (the only divisions of the crate are here, all checked).

use crate::arith::Arith;
use crate::{
    AntiWindup, ConfigError, DerivativeOn, Gains, PidConfig, Scalar, MAX_COEFFICIENT_ERROR,
};

/// Anti-windup as the update loop needs it. A field-less tag (1 byte) with the
/// back-calculation gain `h/Tt` stored beside it, rather than `AntiWindup<T>` itself,
/// so that it packs with the other flags: this keeps `Pid<f32>` at 92 bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Windup {
    None,
    Conditional,
    BackCalculation,
}

/// Everything `update` needs that does not change from sample to sample.
///
/// `repr(C)` and this order on purpose: with `ad` next to `bd` (and, in [`Pid`], the D
/// state next to the previous D input), LLVM packs `ad·D` and `bd·Δ` into one vector
/// multiply whose 16-byte load spans fields the previous update stored one by one, and
/// store-to-load forwarding then stalls every update (measured: about 2× slower on x86-64).
///
/// Generic over [`Arith`]: one controller's coefficients (`T: Scalar`) or `L`
/// controllers' side by side ([`PidLanes`](crate::PidLanes)), whose options (`windup`,
/// `derivative_on`, `rate_limited`) are then the same in every lane.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub(crate) struct Coefficients<T: Arith> {
    /// `ki · h`, exact in the accumulator type (see [`Scalar::Accumulator`]). First, as
    /// the accumulator of fixed point is 8-byte aligned: no padding before it.
    pub(crate) bi: T::Acc,
    pub(crate) kp: T,
    /// `Tf / (Tf + h)`
    pub(crate) ad: T,
    pub(crate) setpoint_weight: T,
    pub(crate) feed_forward: T,
    /// `kd / (Tf + h)`
    pub(crate) bd: T,
    pub(crate) output_min: T,
    pub(crate) output_max: T,
    pub(crate) integral_min: T,
    pub(crate) integral_max: T,
    /// `rate · h`, meaningful when `rate_limited`.
    pub(crate) max_step: T,
    pub(crate) sample_time_s: T,
    pub(crate) derivative_filter_s: T,
    /// `h / Tt`, meaningful with back-calculation.
    pub(crate) tracking_gain: T,
    pub(crate) windup: Windup,
    pub(crate) derivative_on: DerivativeOn,
    pub(crate) rate_limited: bool,
}

pub(crate) fn finite<T: Scalar>(value: T, name: &'static str) -> Result<T, ConfigError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ConfigError::NonFinite(name))
    }
}

pub(crate) fn non_negative<T: Scalar>(value: T, name: &'static str) -> Result<T, ConfigError> {
    finite(value, name)?;
    if value < T::ZERO {
        Err(ConfigError::Negative(name))
    } else {
        Ok(value)
    }
}

pub(crate) fn positive<T: Scalar>(value: T, name: &'static str) -> Result<T, ConfigError> {
    finite(value, name)?;
    if value > T::ZERO {
        Ok(value)
    } else {
        Err(ConfigError::NotPositive(name))
    }
}

/// `coefficient`, the scalar type's value of `exact` (computed in `f32`), if it is not 0
/// and, on fixed point, within [`MAX_COEFFICIENT_ERROR`] of it. Floating point is never
/// refused as imprecise (its relative rounding error is 2⁻²⁴ at most; a value that flushes
/// to 0 does vanish, and is refused).
pub(crate) fn accurate<T: Scalar>(
    coefficient: T,
    exact: f32,
    name: &'static str,
) -> Result<T, ConfigError> {
    if coefficient == T::ZERO {
        return Err(ConfigError::Vanishes(name));
    }
    // Floating point has a NaN, fixed point turns it into 0: a constant per type, which
    // the optimizer folds (no method of the sealed `Scalar` needed for it).
    let floating = !T::from_f32(f32::NAN).is_finite();
    if floating || !exact.is_normal() {
        return Ok(coefficient);
    }
    let error = (coefficient.to_f32() - exact) / exact;
    // Written so that a NaN error (cannot happen for finite positive inputs) is refused.
    if error.abs() <= MAX_COEFFICIENT_ERROR {
        Ok(coefficient)
    } else {
        Err(ConfigError::Imprecise(name))
    }
}

pub(crate) fn ordered<T: Scalar>(min: T, max: T, what: &'static str) -> Result<(), ConfigError> {
    if min > max {
        Err(ConfigError::InvertedLimits(what))
    } else {
        Ok(())
    }
}

/// `ki·h` and `kd/(Tf+h)`: the gain-dependent coefficients, shared by `new` and `set_gains`.
pub(crate) fn gain_coefficients<T: Scalar>(
    gains: &Gains<T>,
    sample_time_s: T,
    derivative_filter_s: T,
) -> Result<(T, T::Accumulator, T), ConfigError> {
    let kp = non_negative(gains.kp, "kp")?;
    let ki = non_negative(gains.ki, "ki")?;
    let kd = non_negative(gains.kd, "kd")?;
    // Exact on fixed point (so it never quantises to 0 for ki > 0); on floating point
    // it can overflow, and an infinite step would only ever be held as non-finite.
    let bi = ki.mul_accumulate(sample_time_s);
    if !T::from_accumulator(bi).is_finite() {
        return Err(ConfigError::Overflow("ki * sample_time_s"));
    }
    let bd = kd
        .checked_div(derivative_filter_s.add_sat(sample_time_s))
        .ok_or(ConfigError::Overflow(
            "kd / (derivative_filter_s + sample_time_s)",
        ))?;
    if bd == T::ZERO && kd > T::ZERO {
        // Fixed point: kd = 1e-4 with Tf = 10 s in I16F16 is under one LSB; the D term
        // would silently do nothing.
        return Err(ConfigError::Vanishes(
            "kd / (derivative_filter_s + sample_time_s)",
        ));
    }
    Ok((kp, bi, bd))
}

impl<T: Scalar> Coefficients<T> {
    pub(crate) fn from_config(config: &PidConfig<T>) -> Result<Self, ConfigError> {
        let h = positive(config.sample_time_s, "sample_time_s")?;
        let tf = non_negative(config.derivative_filter_s, "derivative_filter_s")?;
        let (kp, bi, bd) = gain_coefficients(&config.gains, h, tf)?;
        let output_min = finite(config.output_min, "output_min")?;
        let output_max = finite(config.output_max, "output_max")?;
        ordered(output_min, output_max, "output_min > output_max")?;
        let integral_min = finite(config.integral_min, "integral_min")?;
        let integral_max = finite(config.integral_max, "integral_max")?;
        ordered(integral_min, integral_max, "integral_min > integral_max")?;
        let setpoint_weight = finite(config.setpoint_weight, "setpoint_weight")?;
        let feed_forward = finite(config.feed_forward, "feed_forward")?;
        let ad = tf
            .checked_div(tf.add_sat(h))
            .ok_or(ConfigError::Overflow("derivative_filter_s"))?;
        let (windup, tracking_gain) = match config.anti_windup {
            AntiWindup::None => (Windup::None, T::ZERO),
            AntiWindup::Conditional => (Windup::Conditional, T::ZERO),
            AntiWindup::BackCalculation { tracking_time_s } => {
                let tt = positive(tracking_time_s, "tracking_time_s")?;
                // Past h/Tt = 1 the correction overshoots the limit and the output chatters
                // around it; Tt < h therefore acts as Tt = h (back to the limit in one step).
                // Rounded to nearest: truncated, a few-LSB h/Tt was up to 1 LSB short.
                let gain = h
                    .checked_div_nearest(tt)
                    .map_or(T::ONE, |gain| gain.min_of(T::ONE));
                // Fixed point: a Tt so long that h/Tt is a few LSB tracks at the wrong
                // speed, under half an LSB not at all.
                let exact = (h.to_f32() / tt.to_f32()).min(1.0);
                let gain = accurate(gain, exact, "sample_time_s / tracking_time_s")?;
                (Windup::BackCalculation, gain)
            }
        };
        let (max_step, rate_limited) = match config.output_rate_limit {
            Some(rate) => {
                let rate = positive(rate, "output_rate_limit")?;
                // A step under one LSB: the output could never move; a few LSB: it would
                // slew up to one LSB per sample slower than asked.
                let exact = rate.to_f32() * h.to_f32();
                // Truncated (fixed point rounds the product down): the slew limit may
                // be a hardware bound, so the step is never larger than asked.
                let max_step =
                    accurate(rate.mul_sat(h), exact, "output_rate_limit * sample_time_s")?;
                (max_step, true)
            }
            None => (T::ZERO, false),
        };
        Ok(Self {
            kp,
            setpoint_weight,
            bi,
            ad,
            bd,
            feed_forward,
            output_min,
            output_max,
            integral_min,
            integral_max,
            max_step,
            sample_time_s: h,
            derivative_filter_s: tf,
            tracking_gain,
            windup,
            derivative_on: config.derivative_on,
            rate_limited,
        })
    }
}
