//! The `fopdt` preset: first order plus dead time on each channel, discretised exactly for
//! a zero-order-hold input at 50 Hz.
//!
//! `G(s) = K·e^{−θs}/(τs + 1)` with `θ = d·T` a whole number of samples gives
//! `y_{k+1} = a·y_k + K·(1 − a)·u_{k−d}`, `a = exp(−T/τ)`: from rest under a unit command
//! from sample 0, `y_k = K·(1 − exp(−(k·T − θ)/τ))` for `k·T >= θ`, else 0.

use crate::delay::{ScalarDelay, MAX_DELAY_SAMPLES};
use crate::error::{finite, non_negative, positive, PlantError};
use crate::noise::{NoiseSource, SensorNoise};
use crate::{Plant, SAMPLE_TIME_S};
use pid_nostd::Twist;

/// How far a dead time may be from a whole number of samples (f32 division is inexact).
const WHOLE_SAMPLE_TOLERANCE: f32 = 1e-4;

/// One FOPDT channel.
///
/// Default: gain 1, time constant 0.25 s, dead time 0.04 s (two samples): a plant a
/// textbook PID handles, slow enough that the route's steps show rise and overshoot.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct FopdtParams {
    /// Static gain K, output units per command unit (finite; may be negative or 0).
    pub gain: f32,
    /// Time constant τ, s (> 0).
    pub time_constant_s: f32,
    /// Dead time θ, s: a whole number of 0.02 s samples (within 1e-4 sample), at most 63.
    pub dead_time_s: f32,
}

impl Default for FopdtParams {
    fn default() -> Self {
        Self {
            gain: 1.0,
            time_constant_s: 0.25,
            dead_time_s: 0.04,
        }
    }
}

impl FopdtParams {
    /// The dead time in samples, validated.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming `gain`, `time_constant_s` or `dead_time_s`.
    pub fn dead_time_samples(&self) -> Result<usize, PlantError> {
        finite(self.gain, "gain")?;
        positive(self.time_constant_s, "time_constant_s")?;
        let theta = non_negative(self.dead_time_s, "dead_time_s")?;
        let samples = theta / SAMPLE_TIME_S;
        let whole = libm::roundf(samples);
        if libm::fabsf(samples - whole) > WHOLE_SAMPLE_TOLERANCE {
            return Err(PlantError::Invalid {
                name: "dead_time_s",
                reason: "must be a whole number of 0.02 s samples",
            });
        }
        if whole > (MAX_DELAY_SAMPLES - 1) as f32 {
            return Err(PlantError::Invalid {
                name: "dead_time_s",
                reason: "must be at most 63 samples (1.26 s)",
            });
        }
        // `whole` is a whole number in 0..=63 here, so the conversion is exact.
        Ok(whole as usize)
    }
}

/// One channel's running state.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Channel {
    a: f32,
    b: f32,
    y: f32,
    delay: ScalarDelay,
}

impl Channel {
    fn new(p: &FopdtParams) -> Result<Self, PlantError> {
        let d = p.dead_time_samples()?;
        let a = libm::expf(-SAMPLE_TIME_S / p.time_constant_s);
        Ok(Self {
            a,
            b: p.gain * (1.0 - a),
            y: 0.0,
            delay: ScalarDelay::new(d),
        })
    }

    #[inline]
    fn step(&mut self, u: f32) -> f32 {
        let delayed = self.delay.push(u);
        self.y = self.a * self.y + self.b * delayed;
        self.y
    }

    fn reset(&mut self) {
        self.y = 0.0;
        self.delay.reset();
    }
}

/// Two independent FOPDT channels (linear, angular). Starts at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fopdt {
    params: Twist<FopdtParams>,
    linear: Channel,
    angular: Channel,
    noise: NoiseSource,
}

impl Fopdt {
    /// Validates both channels and returns the plant at rest, without noise.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the bad field (of the linear channel first): a
    /// non-finite gain, a time constant that is not > 0, a dead time that is negative,
    /// longer than 63 samples or not a whole number of samples.
    pub fn new(linear: FopdtParams, angular: FopdtParams) -> Result<Self, PlantError> {
        Ok(Self {
            params: Twist::new(linear, angular),
            linear: Channel::new(&linear)?,
            angular: Channel::new(&angular)?,
            noise: NoiseSource::new(SensorNoise::new(0.0, 0.0, 0)),
        })
    }

    /// The same plant with sensor noise on its measurement.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] for a negative or non-finite standard deviation.
    pub fn with_noise(mut self, noise: SensorNoise) -> Result<Self, PlantError> {
        noise.validate()?;
        self.noise = NoiseSource::new(noise);
        Ok(self)
    }

    /// The parameters of both channels.
    pub fn params(&self) -> Twist<FopdtParams> {
        self.params
    }
}

impl Plant for Fopdt {
    fn reset(&mut self) {
        self.linear.reset();
        self.angular.reset();
        self.noise.reset();
    }

    #[inline]
    fn step(&mut self, command: Twist<f32>) -> Twist<f32> {
        let y = Twist::new(
            self.linear.step(command.linear),
            self.angular.step(command.angular),
        );
        self.noise.apply(y)
    }
}
