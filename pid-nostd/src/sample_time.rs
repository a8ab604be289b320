//! Choosing a sample time a scalar type can represent.
//!
//! A fixed-point `sample_time_s` is rounded to the type's LSB, and every coefficient
//! (`ki·h`, `kd/(Tf+h)`, `h/Tt`, `rate·h`) inherits the error: `I16F16` holds 50 Hz
//! within 0.02 %, but 1 kHz 0.71 % off and 10 kHz 6.8 % off. [`sample_time`] converts
//! and refuses a period that moves by more than [`MAX_SAMPLE_TIME_ERROR`].

use crate::Scalar;
use core::fmt;

/// Largest relative error [`sample_time`] accepts: 0.1 %.
pub const MAX_SAMPLE_TIME_ERROR: f32 = 1e-3;

/// `sample_time_s` in `T`, or an error naming the nearest representable period and rate
/// when `T` would be more than [`MAX_SAMPLE_TIME_ERROR`] off. Values that are not a
/// positive finite period are converted as [`Scalar::from_f32`] does, for
/// [`Pid::new`](crate::Pid::new) to refuse by name.
///
/// ```
/// # #[cfg(feature = "fixed")] {
/// use pid_nostd::fixed::types::{I16F16, I32F32};
/// use pid_nostd::sample_time;
///
/// assert!(sample_time::<I16F16>(0.02).is_ok()); // 50 Hz: 0.02 % off
/// let err = sample_time::<I16F16>(0.001).unwrap_err(); // 1 kHz
/// assert!((err.nearest_rate_hz() - 992.97).abs() < 0.01);
/// assert!(sample_time::<I32F32>(0.0001).is_ok()); // 10 kHz in I32F32
/// # }
/// ```
///
/// # Errors
/// [`InexactSampleTime`] with the representable period closest to `sample_time_s`.
pub fn sample_time<T: Scalar>(sample_time_s: f32) -> Result<T, InexactSampleTime> {
    let converted = T::from_f32(sample_time_s);
    let representable_s = converted.to_f32();
    let error = (representable_s - sample_time_s) / sample_time_s;
    if sample_time_s > 0.0 && sample_time_s.is_finite() && error.abs() > MAX_SAMPLE_TIME_ERROR {
        Err(InexactSampleTime {
            requested_s: sample_time_s,
            representable_s,
        })
    } else {
        Ok(converted)
    }
}

/// A sample time the scalar type cannot hold within [`MAX_SAMPLE_TIME_ERROR`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InexactSampleTime {
    /// The period asked for, s.
    pub requested_s: f32,
    /// The closest period the type holds, s (0 when it rounds to nothing).
    pub representable_s: f32,
}

impl InexactSampleTime {
    /// The rate of the closest representable period, Hz (infinite for a period of 0).
    pub fn nearest_rate_hz(&self) -> f32 {
        1.0 / self.representable_s
    }

    /// `(representable − requested) / requested`.
    pub fn relative_error(&self) -> f32 {
        (self.representable_s - self.requested_s) / self.requested_s
    }
}

impl fmt::Display for InexactSampleTime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "sample_time_s = {} is {:+.2} % off in this scalar type ",
            self.requested_s,
            100.0 * self.relative_error(),
        )?;
        if self.representable_s > 0.0 {
            write!(
                f,
                "(nearest representable period {} s, a rate of {:.3} Hz); run at that rate, \
                 or use a type with more fractional bits",
                self.representable_s,
                self.nearest_rate_hz()
            )
        } else {
            f.write_str("(it rounds to 0); use a type with more fractional bits")
        }
    }
}

impl core::error::Error for InexactSampleTime {}
