//! One PID loop: validation and precomputation in [`Pid::new`], then a division-free
//! [`Pid::update`].
//!
//! The discretisation is the one of Åström & Hägglund, *Advanced PID Control* (2006),
//! §3.6/§13: forward Euler for the integral, backward difference for the filtered
//! derivative, so every coefficient is fixed once the configuration is known:
//!
//! ```text
//! P_k     = kp·(b·r_k − y_k)
//! D_k     = ad·D_{k−1} + bd·(x_k − x_{k−1})   x = −y (on measurement) or e (on error)
//!           ad = Tf/(Tf+h), bd = kd/(Tf+h)
//! v_k     = P_k + I_k + D_k + kff·r_k          (unlimited output)
//! u_k     = v_k limited to [min, max] and, optionally, to u_{k−1} ± rate·h
//! I_{k+1} = I_k + ki·h·e_k  (+ h/Tt·(u_k − v_k) with back-calculation), then limited
//!           (h/Tt is capped at 1, and the tracking term needs ki > 0)
//! ```
//!
//! The integral is stored as the I *term* (already multiplied by `ki`), so changing `ki`
//! never makes the output jump. On fixed point it is accumulated in a type twice as wide
//! with twice the fractional bits ([`Scalar::Accumulator`], `I32F32` for `I16F16`), with
//! `ki·h` exact in it: a step `ki·h·e` under one LSB of the scalar is neither lost nor
//! rounded to a whole LSB, so a slow integral settles without a one-sided offset. The
//! output reads the integral rounded to the nearest scalar.

use crate::coefficients::{gain_coefficients, Coefficients};
use crate::update::{clamp_acc, State};
use crate::{ConfigError, Gains, PidConfig, Scalar};

/// The contributions to the last output, for telemetry and tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Terms<T> {
    /// Proportional term `kp·(b·r − y)`.
    pub p: T,
    /// Integral term that entered the last output.
    pub i: T,
    /// Derivative term (after its filter).
    pub d: T,
    /// Feed-forward term `feed_forward · r`.
    pub ff: T,
    /// The output actually returned (after limits and slew limit).
    pub output: T,
    /// `true` when the output was limited (by the output limits or the slew limit), i.e.
    /// `output != p + i + d + ff`.
    pub saturated: bool,
}

/// A PID controller. Create it with [`Pid::new`], call [`Pid::update`] once per sample.
///
/// Behaviour worth knowing:
/// - The first sample after [`new`](Pid::new) or [`reset`](Pid::reset) has no previous
///   measurement, so its D term is 0 (no kick from the jump from "nothing" to `y_0`).
/// - The integral starts at 0 (limited into `[integral_min, integral_max]`).
/// - A NaN or infinite setpoint or measurement returns the previous output and leaves
///   every internal state untouched, so the next finite sample continues as if the bad one
///   never came. The same holds if an intermediate result overflows to a non-finite value
///   (floating point near `1e38`; fixed point saturates instead).
/// - Before the first update the "previous output" is 0 limited into the output range.
/// - After `n` held samples in a row the next D difference spans `n + 1` periods but is
///   still divided by one: for that one sample the D term is what an `(n + 1)`-times-faster
///   change would give (a ramp's D term is `(n + 1)`× once, then right again). Deliberately
///   not corrected: the correction would need a division or a table in `update`. With the
///   derivative filter the kick is spread over `Tf`; for long dropouts (a sensor lost for
///   many frames) call [`reset`](Pid::reset) or [`track_manual`](Pid::track_manual) instead of
///   holding.
/// - Fixed point has no NaN: convert sensor data with [`Scalar::checked_from_f32`] and
///   call [`update_or_hold`](Pid::update_or_hold), so a missing frame holds as NaN does
///   in floating point (`from_f32(NaN)` is 0, which would be taken as a real measurement).
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct Pid<T: Scalar> {
    /// Coefficients and state; the update itself is [`State::update`], shared with
    /// [`PidLanes`](crate::PidLanes).
    pub(crate) state: State<T>,
}

impl<T: Scalar> Pid<T> {
    /// Validates `config`, precomputes the update coefficients and returns a controller at
    /// rest.
    ///
    /// # Errors
    /// [`ConfigError`] naming the first bad field: non-finite values, a non-positive
    /// `sample_time_s`, `tracking_time_s` or `output_rate_limit`, negative gains or
    /// `derivative_filter_s`, inverted output or integral limits, or (fixed point) a
    /// coefficient that does not fit the type ([`ConfigError::Overflow`]), rounds to 0
    /// ([`ConfigError::Vanishes`]: `kd/(Tf+h)`, `h/Tt`, `rate·h`) or is more than
    /// [`MAX_COEFFICIENT_ERROR`](crate::MAX_COEFFICIENT_ERROR) off
    /// ([`ConfigError::Imprecise`]: `h/Tt`, `rate·h`).
    ///
    /// ```
    /// use pid_nostd::{ConfigError, Gains, Pid, PidConfig};
    ///
    /// let config = PidConfig::new(Gains::new(2.0_f32, 1.0, 0.0), 0.02, -1.0, 1.0);
    /// assert!(Pid::new(config).is_ok());
    ///
    /// let inverted = PidConfig { output_min: 1.0, output_max: -1.0, ..config };
    /// assert_eq!(
    ///     Pid::new(inverted).err(),
    ///     Some(ConfigError::InvertedLimits("output_min > output_max"))
    /// );
    /// let no_time = PidConfig { sample_time_s: 0.0, ..config };
    /// assert_eq!(Pid::new(no_time).err(), Some(ConfigError::NotPositive("sample_time_s")));
    /// ```
    pub fn new(config: PidConfig<T>) -> Result<Self, ConfigError> {
        Ok(Self {
            state: State::new(Coefficients::from_config(&config)?),
        })
    }

    /// One control step: the output for `setpoint` and `measurement`, within the limits.
    /// Call it every `sample_time_s`. No division, no panic, for any input.
    ///
    /// ```
    /// use pid_nostd::{Gains, Pid, PidConfig};
    ///
    /// // PI at 50 Hz, output in [-1, 2] (asymmetric limits are fine).
    /// let mut pid = Pid::new(PidConfig::new(Gains::new(0.5_f32, 10.0, 0.0), 0.02, -1.0, 2.0))?;
    /// // P acts at once; the integral starts at 0 and enters from the next sample on.
    /// assert_eq!(pid.update(1.0, 0.0), 0.5);
    /// assert_eq!(pid.update(1.0, 0.0), 0.5 + 10.0 * 0.02 * 1.0);
    /// // A stuck measurement winds the output up to its limit and no further.
    /// for _ in 0..100 {
    ///     assert!(pid.update(1.0, 0.0) <= 2.0);
    /// }
    /// assert_eq!(pid.update(1.0, 0.0), 2.0);
    /// // A NaN measurement (a dropped sensor frame) holds the last output.
    /// assert_eq!(pid.update(1.0, f32::NAN), 2.0);
    /// # Ok::<(), pid_nostd::ConfigError>(())
    /// ```
    pub fn update(&mut self, setpoint: T, measurement: T) -> T {
        self.state.update(setpoint, measurement)
    }

    /// [`update`](Pid::update) for a measurement that may be missing: `None` (a dropped
    /// sensor frame, a value [`Scalar::checked_from_f32`] refused) returns the last output
    /// and leaves every internal state untouched, as a NaN measurement does in floating
    /// point. This is how fixed-point users keep "no measurement" apart from 0.
    ///
    /// ```
    /// # #[cfg(feature = "fixed")] {
    /// use pid_nostd::fixed::types::I16F16;
    /// use pid_nostd::{Gains, Pid, PidConfig, Scalar};
    ///
    /// let config = PidConfig::new(Gains::new(1.0_f32, 2.0, 0.0), 0.02, -1.0, 1.0);
    /// let mut pid = Pid::new(config.map(I16F16::from_f32)).unwrap();
    /// let r = I16F16::from_f32(0.5);
    /// let before = pid.update_or_hold(r, I16F16::checked_from_f32(0.4));
    /// // A NaN frame is held, not read as a measurement of 0.
    /// assert_eq!(pid.update_or_hold(r, I16F16::checked_from_f32(f32::NAN)), before);
    /// # }
    /// ```
    pub fn update_or_hold(&mut self, setpoint: T, measurement: Option<T>) -> T {
        match measurement {
            Some(measurement) => self.update(setpoint, measurement),
            None => self.state.last_output,
        }
    }

    /// Manual mode: the output is `manual_output` (limited to the output range), chosen by
    /// an operator or another controller, while this controller tracks the inputs so that
    /// the next [`update`](Pid::update) (back in automatic) continues from that output
    /// without a bump. The integral is set so that, for unchanged inputs, the next
    /// automatic `P + I + D + FF` equals the manual output; if that needs an integral
    /// outside the integrator limits, the transfer bumps by the excess. Non-finite inputs
    /// are ignored as in `update`. While in manual, [`terms`](Pid::terms) shows the terms
    /// automatic mode would start from, with `output` the manual output.
    ///
    /// ```
    /// use pid_nostd::{Gains, Pid, PidConfig};
    ///
    /// let mut pid = Pid::new(PidConfig::new(Gains::new(1.0_f32, 2.0, 0.0), 0.02, -1.0, 1.0))?;
    /// // The operator holds the actuator at 0.3 while the plant sits at 0.2 (setpoint 0.5).
    /// for _ in 0..10 {
    ///     assert_eq!(pid.track_manual(0.5, 0.2, 0.3), 0.3);
    /// }
    /// // Back to automatic: the first output continues from the manual one.
    /// let first = pid.update(0.5, 0.2);
    /// assert!((first - 0.3).abs() < 1e-6);
    /// # Ok::<(), pid_nostd::ConfigError>(())
    /// ```
    pub fn track_manual(&mut self, setpoint: T, measurement: T, manual_output: T) -> T {
        if !(setpoint.is_finite() && measurement.is_finite() && manual_output.is_finite()) {
            return self.state.last_output;
        }
        let c = &self.state.c;
        let output = manual_output.clamp_to(c.output_min, c.output_max);
        let proportional_input = c.setpoint_weight.mul_sat(setpoint).sub_sat(measurement);
        let p = c.kp.mul_sat(proportional_input);
        let (derivative, d_input) = self.state.derivative_step(setpoint, measurement);
        let ff = c.feed_forward.mul_sat(setpoint);
        // The next automatic sample starts from the D term decayed by one filter step
        // (`ad·D`, the same inputs giving no new difference), so that is what the integral
        // absorbs: with steady inputs the transfer is then exact, whatever the filter.
        let integral = output
            .sub_sat(p)
            .sub_sat(c.ad.mul_sat(derivative))
            .sub_sat(ff)
            .clamp_to(c.integral_min, c.integral_max);
        if !(derivative.is_finite() && integral.is_finite()) {
            return self.state.last_output;
        }
        self.state.integral_used = integral;
        self.state.integral = integral.to_accumulator();
        self.state.derivative = derivative;
        self.state.previous_d_input = d_input;
        self.state.has_previous = true;
        self.state.proportional_input = proportional_input;
        self.state.feed_forward_term = ff;
        self.state.saturated = false;
        self.state.last_output = output;
        output
    }

    /// Back to rest: integral 0 (within its limits), no previous sample, previous output 0
    /// (within the output limits). Gains and options are kept.
    ///
    /// ```
    /// use pid_nostd::{Gains, Pid, PidConfig};
    ///
    /// let mut pid = Pid::new(PidConfig::new(Gains::new(1.0_f32, 5.0, 0.1), 0.02, -1.0, 1.0))?;
    /// let first = pid.update(0.4, 0.0);
    /// for _ in 0..50 {
    ///     pid.update(0.4, 0.1);
    /// }
    /// pid.reset();
    /// assert_eq!(pid.integral(), 0.0);
    /// // As good as new: same first output, no derivative kick from the old measurement.
    /// assert_eq!(pid.update(0.4, 0.0), first);
    /// # Ok::<(), pid_nostd::ConfigError>(())
    /// ```
    pub fn reset(&mut self) {
        self.state.reset();
    }

    /// Changes the gains without a bump in the output: the integral is kept as a term (so
    /// a new `ki` does not rescale the past) and absorbs the change of the P term for the
    /// last inputs. The D filter keeps its state and follows the new `kd` from the next
    /// sample on. [`terms`](Pid::terms) shows the last output split under the new gains.
    ///
    /// ```
    /// use pid_nostd::{Gains, Pid, PidConfig};
    ///
    /// let config = PidConfig::new(Gains::new(1.0_f32, 1.0, 0.0), 0.02, -10.0, 10.0);
    /// let mut pid = Pid::new(config)?;
    /// let mut twin = Pid::new(config)?;
    /// for _ in 0..20 {
    ///     pid.update(1.0, 0.5);
    ///     twin.update(1.0, 0.5);
    /// }
    /// // Retuning with the plant at rest does not move the actuator.
    /// pid.set_gains(Gains::new(3.0, 0.5, 0.0))?;
    /// assert!((pid.update(1.0, 0.5) - twin.update(1.0, 0.5)).abs() < 1e-6);
    /// // A bad gain is refused and changes nothing.
    /// assert!(pid.set_gains(Gains::new(-1.0, 0.0, 0.0)).is_err());
    /// # Ok::<(), pid_nostd::ConfigError>(())
    /// ```
    ///
    /// # Errors
    /// [`ConfigError`] for negative or non-finite gains, a non-finite `ki·h` (float), or on
    /// fixed point a `kd/(Tf+h)` that overflows or rounds to 0; the controller is unchanged
    /// then.
    pub fn set_gains(&mut self, gains: Gains<T>) -> Result<(), ConfigError> {
        let (kp, bi, bd) = gain_coefficients(
            &gains,
            self.state.c.sample_time_s,
            self.state.c.derivative_filter_s,
        )?;
        if self.state.has_previous {
            let old_p = self.state.c.kp.mul_sat(self.state.proportional_input);
            let new_p = kp.mul_sat(self.state.proportional_input);
            let shift = old_p.sub_sat(new_p);
            let integral = clamp_acc::<T>(
                T::accumulator_add(self.state.integral, shift.to_accumulator()),
                self.state.c.integral_min,
                self.state.c.integral_max,
            );
            // Telemetry: the last output re-split under the new kp, so the terms still add up.
            let integral_used = self.state.integral_used.add_sat(shift);
            if !(T::from_accumulator(integral).is_finite() && integral_used.is_finite()) {
                return Err(ConfigError::NonFinite("integral after the gain change"));
            }
            self.state.integral = integral;
            self.state.integral_used = integral_used;
        }
        self.state.c.kp = kp;
        self.state.c.bi = bi;
        self.state.c.bd = bd;
        Ok(())
    }

    /// The terms behind the last output.
    ///
    /// ```
    /// use pid_nostd::{Gains, Pid, PidConfig};
    ///
    /// let config = PidConfig {
    ///     feed_forward: 0.5,
    ///     ..PidConfig::new(Gains::new(2.0_f32, 0.0, 0.0), 0.02, -1.0, 1.0)
    /// };
    /// let mut pid = Pid::new(config)?;
    /// pid.update(0.2, 0.1);
    /// let t = pid.terms();
    /// assert_eq!((t.p, t.i, t.d, t.ff), (2.0 * (0.2 - 0.1), 0.0, 0.0, 0.5 * 0.2));
    /// assert!(!t.saturated);
    /// assert_eq!(t.output, t.p + t.i + t.d + t.ff);
    ///
    /// pid.update(5.0, 0.0); // P = 10 is far beyond the limit
    /// assert!(pid.terms().saturated);
    /// assert_eq!(pid.terms().output, 1.0);
    /// # Ok::<(), pid_nostd::ConfigError>(())
    /// ```
    pub fn terms(&self) -> Terms<T> {
        Terms {
            p: self.state.c.kp.mul_sat(self.state.proportional_input),
            i: self.state.integral_used,
            d: self.state.derivative,
            ff: self.state.feed_forward_term,
            output: self.state.last_output,
            saturated: self.state.saturated,
        }
    }

    /// The integral term the next update starts from (in output units).
    pub fn integral(&self) -> T {
        T::from_accumulator(self.state.integral)
    }

    /// The last output returned (0 limited into the output range before the first update).
    pub fn last_output(&self) -> T {
        self.state.last_output
    }
}
