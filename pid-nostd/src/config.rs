//! What a controller is told: gains, sample time, limits and options, and the errors a
//! configuration can have.

use crate::Scalar;
use core::fmt;

/// The three PID gains, in the parallel (independent) form
/// `u = kp·e + ki·∫e dt + kd·de/dt`.
///
/// Gains must be finite and non-negative (checked by [`Pid::new`](crate::Pid::new)).
/// A reverse-acting loop is written by negating the measurement and setpoint, not the gains:
/// this keeps the direction-aware anti-windup unambiguous.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Gains<T> {
    /// Proportional gain (output units per error unit).
    pub kp: T,
    /// Integral gain (output units per error unit per second).
    pub ki: T,
    /// Derivative gain (output units per error unit per second⁻¹, i.e. times seconds).
    pub kd: T,
}

impl<T> Gains<T> {
    /// Gains from their three values.
    pub const fn new(kp: T, ki: T, kd: T) -> Self {
        Self { kp, ki, kd }
    }

    /// The same gains with every value converted by `f`.
    pub fn map<U>(self, f: impl Fn(T) -> U) -> Gains<U> {
        Gains::new(f(self.kp), f(self.ki), f(self.kd))
    }
}

/// How the integrator is kept from winding up while the output is limited.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum AntiWindup<T> {
    /// No protection beyond the integrator limits. Only for comparison and tests.
    None,
    /// Direction-aware conditional integration (the default): while the output is limited,
    /// the integrator only takes steps that move the output back inside its limits.
    Conditional,
    /// Back-calculation (Åström–Hägglund): the integrator is driven back by
    /// `(u_limited − u_unlimited) · sample_time_s / tracking_time_s` every sample.
    /// A common choice is `tracking_time_s = sqrt(Ti·Td)`, or `Ti` for a PI controller.
    /// A tracking time below `sample_time_s` acts as `sample_time_s` (the integral is
    /// brought back to the limit in one step; more would overshoot it and chatter).
    /// Only acts with integral action (`ki > 0`): a P or PD controller has nothing to wind
    /// up, and tracking would leave it with a lasting bias.
    BackCalculation {
        /// Tracking time constant `Tt` in seconds (> 0).
        tracking_time_s: T,
    },
}

/// Which signal the derivative term differentiates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum DerivativeOn {
    /// `−dy/dt` (the default): a setpoint step gives no derivative kick.
    Measurement,
    /// `de/dt`, the textbook form (the paper's controller).
    Error,
}

/// The whole setup of one PID loop: a plain data struct with `pub` fields, so that a
/// generated file can write it as a `const` struct literal.
///
/// [`PidConfig::new`] fills every option with its default; [`Pid::new`](crate::Pid::new)
/// validates the result.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PidConfig<T> {
    /// The gains.
    pub gains: Gains<T>,
    /// Time between two calls of `update`, in seconds (> 0). 0.02 for 50 Hz.
    pub sample_time_s: T,
    /// Lowest output (inclusive).
    pub output_min: T,
    /// Highest output (inclusive). `output_min == output_max` is allowed and pins the output.
    pub output_max: T,
    /// Lowest value of the integral term (in output units). Default: `output_min`.
    ///
    /// The integral starts at 0 limited into `[integral_min, integral_max]`, so a range
    /// that excludes 0 (e.g. the default with `output_min > 0`) starts with that bias, also
    /// for a P-only controller: then the integral is the bias `u0` of `u = kp·e + u0`.
    pub integral_min: T,
    /// Highest value of the integral term (in output units). Default: `output_max`.
    pub integral_max: T,
    /// Anti-windup scheme. Default: [`AntiWindup::Conditional`].
    pub anti_windup: AntiWindup<T>,
    /// What the D term differentiates. Default: [`DerivativeOn::Measurement`].
    pub derivative_on: DerivativeOn,
    /// Time constant of the first-order low-pass filter on the D term, in seconds (≥ 0).
    /// Default: 0, no filter. `kd / (kp · N)` with N = 5…20 is the textbook choice.
    pub derivative_filter_s: T,
    /// Setpoint weight `b` on the P term: `P = kp·(b·r − y)`. Default: 1 (error feedback).
    pub setpoint_weight: T,
    /// Feed-forward gain on the setpoint: adds `feed_forward · r` to the output.
    /// Default: 0.
    pub feed_forward: T,
    /// Largest change of the output per second (> 0), or `None` (the default) for no
    /// slew-rate limit. After a reset the output ramps from 0 (clamped into the limits).
    pub output_rate_limit: Option<T>,
}

impl<T> PidConfig<T> {
    /// The same configuration with every value converted by `f`, e.g. a configuration
    /// tuned in `f32` for a fixed-point controller:
    ///
    /// ```
    /// # #[cfg(feature = "fixed")] {
    /// use pid_nostd::fixed::types::I16F16;
    /// use pid_nostd::{Gains, PidConfig, Scalar};
    ///
    /// let tuned = PidConfig::new(Gains::new(1.5, 12.0, 0.01), 0.02, -1.0, 1.0);
    /// let q16: PidConfig<I16F16> = tuned.map(I16F16::from_f32);
    /// assert_eq!(q16.output_max, I16F16::ONE);
    /// # }
    /// ```
    pub fn map<U>(self, f: impl Fn(T) -> U) -> PidConfig<U> {
        PidConfig {
            gains: self.gains.map(&f),
            sample_time_s: f(self.sample_time_s),
            output_min: f(self.output_min),
            output_max: f(self.output_max),
            integral_min: f(self.integral_min),
            integral_max: f(self.integral_max),
            anti_windup: match self.anti_windup {
                AntiWindup::None => AntiWindup::None,
                AntiWindup::Conditional => AntiWindup::Conditional,
                AntiWindup::BackCalculation { tracking_time_s } => AntiWindup::BackCalculation {
                    tracking_time_s: f(tracking_time_s),
                },
            },
            derivative_on: self.derivative_on,
            derivative_filter_s: f(self.derivative_filter_s),
            setpoint_weight: f(self.setpoint_weight),
            feed_forward: f(self.feed_forward),
            output_rate_limit: self.output_rate_limit.map(&f),
        }
    }
}

impl<T: Scalar> PidConfig<T> {
    /// A configuration with the given gains, sample time and output limits and every option
    /// at its default: conditional anti-windup on, integrator limited to the output range,
    /// D on measurement without filter, setpoint weight 1, no feed-forward, no slew limit.
    ///
    /// `const`, so a configuration can live in flash; override options with struct-update
    /// syntax:
    ///
    /// ```
    /// use pid_nostd::{AntiWindup, DerivativeOn, Gains, Pid, PidConfig};
    ///
    /// const BASE: PidConfig<f32> = PidConfig::new(Gains::new(1.0, 2.0, 0.05), 0.02, -1.0, 1.0);
    /// const TUNED: PidConfig<f32> = PidConfig {
    ///     anti_windup: AntiWindup::BackCalculation { tracking_time_s: 0.2 },
    ///     derivative_filter_s: 0.005,
    ///     setpoint_weight: 0.7,
    ///     output_rate_limit: Some(5.0),
    ///     ..BASE
    /// };
    /// assert_eq!(BASE.anti_windup, AntiWindup::Conditional);
    /// assert_eq!(BASE.derivative_on, DerivativeOn::Measurement);
    /// assert_eq!((BASE.integral_min, BASE.integral_max), (-1.0, 1.0));
    /// assert_eq!((BASE.setpoint_weight, BASE.feed_forward), (1.0, 0.0));
    /// assert_eq!(BASE.output_rate_limit, None);
    /// assert!(Pid::new(TUNED).is_ok());
    /// ```
    pub const fn new(gains: Gains<T>, sample_time_s: T, output_min: T, output_max: T) -> Self {
        Self {
            gains,
            sample_time_s,
            output_min,
            output_max,
            integral_min: output_min,
            integral_max: output_max,
            anti_windup: AntiWindup::Conditional,
            derivative_on: DerivativeOn::Measurement,
            derivative_filter_s: T::ZERO,
            setpoint_weight: T::ONE,
            feed_forward: T::ZERO,
            output_rate_limit: None,
        }
    }
}

/// Why a configuration was refused. Each variant names the offending field.
///
/// `#[non_exhaustive]`: a later release may refuse a configuration for a new reason, so a
/// `match` needs a wildcard arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum ConfigError {
    /// The named value is NaN or infinite.
    NonFinite(&'static str),
    /// The named value must be strictly positive (e.g. `sample_time_s`).
    NotPositive(&'static str),
    /// The named gain or time constant must not be negative.
    Negative(&'static str),
    /// The named limit pair has its minimum above its maximum
    /// (`"output_min > output_max"`, `"integral_min > integral_max"`).
    InvertedLimits(&'static str),
    /// A precomputed coefficient does not fit the scalar type (fixed point only), e.g. a
    /// derivative gain too large for `kd / sample_time_s` in `I16F16`.
    Overflow(&'static str),
    /// The named coefficient is positive but rounds to zero in the scalar type (fixed
    /// point), so the feature it drives would silently do nothing: e.g. `h / Tt` of
    /// back-calculation for `Tt` = 2000 s at 50 Hz in `I16F16`.
    Vanishes(&'static str),
    /// The named coefficient is representable but more than [`MAX_COEFFICIENT_ERROR`]
    /// off its exact value in the scalar type (fixed point), e.g. `h / Tt` a few LSB wide:
    /// `Tt` = 200 s at 50 Hz in `I16F16` gives 7 LSB for 6.555, tracking 6.8 % faster
    /// than asked.
    Imprecise(&'static str),
}

/// Largest relative quantisation error [`Pid::new`](crate::Pid::new) accepts, on fixed
/// point, in the coefficients that set a time scale of their own: `h / Tt` of
/// back-calculation (rounded to nearest) and `rate · h` of the slew limit (truncated, so
/// the output never slews faster than asked): 5 %, so that tracking and slewing run within
/// 5 % of the asked speed. A coefficient of at least 10 LSB (`h / Tt`) or 20 LSB
/// (`rate · h`) is always within it: in `I16F16` at 50 Hz, `Tt` up to 131 s and rate
/// limits from 0.015 units/s; beyond, it depends on where the value falls between two
/// LSB. The sample time itself has the tighter
/// [`MAX_SAMPLE_TIME_ERROR`](crate::MAX_SAMPLE_TIME_ERROR), as every coefficient inherits
/// its error.
pub const MAX_COEFFICIENT_ERROR: f32 = 0.05;

impl ConfigError {
    /// The field (or, for [`InvertedLimits`](ConfigError::InvertedLimits), the pair of
    /// limits) the error names: for callers that map errors to their own codes.
    pub fn field(&self) -> &'static str {
        match *self {
            Self::NonFinite(name)
            | Self::NotPositive(name)
            | Self::Negative(name)
            | Self::InvertedLimits(name)
            | Self::Overflow(name)
            | Self::Vanishes(name)
            | Self::Imprecise(name) => name,
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // `write_str`, not `write!`: no padding machinery, so no panic path in firmware.
        let (before, name, after) = match self {
            Self::NonFinite(name) => ("", name, " is not finite"),
            Self::NotPositive(name) => ("", name, " must be greater than zero"),
            Self::Negative(name) => ("", name, " must not be negative"),
            Self::InvertedLimits(what) => ("inverted limits: ", what, ""),
            Self::Overflow(name) => ("", name, " does not fit the scalar type"),
            Self::Vanishes(name) => ("", name, " rounds to zero in the scalar type"),
            Self::Imprecise(name) => ("", name, " is more than 5 % off in the scalar type"),
        };
        f.write_str(before)?;
        f.write_str(name)?;
        f.write_str(after)
    }
}

impl core::error::Error for ConfigError {}
