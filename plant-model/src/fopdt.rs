//! The `fopdt` preset: first order plus dead time on each channel, discretised exactly for
//! a zero-order-hold input at 50 Hz, fractions of a sample of dead time included.
//!
//! `G(s) = K·e^{−θs}/(τs + 1)`, `θ = (d + f)·T` with `d` whole and `0 <= f < 1`: over
//! the period `[kT, (k+1)T]` the delayed input is `u_{k−d−1}` for the first `f·T` and
//! `u_{k−d}` for the rest, so integrating exactly
//! `y_{k+1} = a·y_k + K·(1 − α)·u_{k−d} + K·(α − a)·u_{k−d−1}`, `a = exp(−T/τ)`,
//! `α = exp(−(1 − f)·T/τ)` (for a whole `θ`, `α = a`: the usual
//! `y_{k+1} = a·y_k + K·(1 − a)·u_{k−d}`). From rest under a unit command from sample 0,
//! `y_k = K·(1 − exp(−(k·T − θ)/τ))` for `k·T >= θ`, else 0, for any `θ`.

use crate::controller_setup::{Actuator, ControllerSetup};
use crate::dead_time::{DeadTime, InputHistory};
use crate::error::{finite, positive, PlantError};
use crate::noise::{NoiseSource, SensorNoise};
use crate::{Plant, SAMPLE_TIME_S};
use pid_nostd::Twist;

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
    /// Dead time θ, s: from 0 to 63 samples (1.26 s), fractions of a 0.02 s sample
    /// included (within 1e-4 sample of a whole number counts as whole).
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
    /// Checks every field.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming `gain`, `time_constant_s` or `dead_time_s`.
    pub fn validate(&self) -> Result<(), PlantError> {
        finite(self.gain, "gain")?;
        positive(self.time_constant_s, "time_constant_s")?;
        DeadTime::new(self.dead_time_s).map(|_| ())
    }
}

/// One channel's running state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Channel {
    pub(crate) a: f32,
    /// Weight of `u_{k−d}`.
    pub(crate) b_whole: f32,
    /// Weight of `u_{k−d−1}` (0 for a whole dead time).
    pub(crate) b_fraction: f32,
    pub(crate) dead_time: DeadTime,
    y: f32,
    history: InputHistory,
}

impl Channel {
    fn new(p: &FopdtParams) -> Result<Self, PlantError> {
        p.validate()?;
        let dead_time = DeadTime::new(p.dead_time_s)?;
        let a = libm::expf(-SAMPLE_TIME_S / p.time_constant_s);
        let (b_whole, b_fraction) = if dead_time.fraction > 0.0 {
            let alpha = libm::expf(-(1.0 - dead_time.fraction) * SAMPLE_TIME_S / p.time_constant_s);
            (p.gain * (1.0 - alpha), p.gain * (alpha - a))
        } else {
            (p.gain * (1.0 - a), 0.0)
        };
        Ok(Self {
            a,
            b_whole,
            b_fraction,
            dead_time,
            y: 0.0,
            history: InputHistory::new(),
        })
    }

    #[inline(always)]
    fn step(&mut self, u: f32) -> f32 {
        self.history.push(u);
        let whole = self.history.back(self.dead_time.whole);
        self.y = self.a * self.y + self.b_whole * whole;
        // A whole dead time keeps the two-term recursion (and its bits) exactly.
        if self.b_fraction != 0.0 {
            self.y += self.b_fraction * self.history.back(self.dead_time.whole + 1);
        }
        self.y
    }

    fn reset(&mut self) {
        self.y = 0.0;
        self.history.reset();
    }
}

/// Two independent FOPDT channels (linear, angular). Starts at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fopdt {
    params: Twist<FopdtParams>,
    pub(crate) linear: Channel,
    pub(crate) angular: Channel,
    pub(crate) noise: NoiseSource,
    pub(crate) actuator: Actuator,
}

impl Fopdt {
    /// Validates both channels and returns the plant at rest, without noise.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the bad field (of the linear channel first): a
    /// non-finite gain, a time constant that is not > 0, a dead time that is negative
    /// or longer than 63 samples.
    pub fn new(linear: FopdtParams, angular: FopdtParams) -> Result<Self, PlantError> {
        Ok(Self {
            params: Twist::new(linear, angular),
            linear: Channel::new(&linear)?,
            angular: Channel::new(&angular)?,
            noise: NoiseSource::new(SensorNoise::new(0.0, 0.0, 0)),
            actuator: Actuator::unchecked(ControllerSetup::TEXTBOOK),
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

    /// The sensor noise on its measurement (both standard deviations 0: none).
    pub fn noise(&self) -> SensorNoise {
        self.noise.setting()
    }

    /// The parameters of both channels.
    pub fn params(&self) -> Twist<FopdtParams> {
        self.params
    }

    /// The same plant with the controller setup `setup` (its `[controller]` section).
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad key.
    pub fn with_controller(mut self, setup: ControllerSetup) -> Result<Self, PlantError> {
        self.actuator = Actuator::new(setup)?;
        Ok(self)
    }

    /// The controller setup the plant is tuned with.
    pub fn controller_setup(&self) -> &ControllerSetup {
        self.actuator.setup()
    }
}

impl Plant for Fopdt {
    fn reset(&mut self) {
        self.linear.reset();
        self.angular.reset();
        self.noise.reset();
        self.actuator.reset();
    }

    fn step(&mut self, command: Twist<f32>) -> Twist<f32> {
        self.step_inline(command)
    }

    /// The lanes one after the other, each step inlined into the loop so that the lanes'
    /// short recursions overlap (a call per lane and channel cost more than the step).
    #[inline(always)]
    fn step_lanes<const L: usize>(
        plants: &mut [Self; L],
        commands: &[Twist<f32>; L],
        active: &[bool; L],
        out: &mut [Twist<f32>; L],
    ) {
        for (((plant, &command), &on), y) in plants.iter_mut().zip(commands).zip(active).zip(out) {
            if on {
                *y = plant.step_inline(command);
            }
        }
    }
}

impl Fopdt {
    #[inline(always)]
    fn step_inline(&mut self, output: Twist<f32>) -> Twist<f32> {
        let command = self.actuator.command(output);
        self.step_input(command)
    }

    /// One period with `command` as the plant's own input, past the controller setup's
    /// command shaping (a live robot's `cmd_vel` as `tuner-host ros2 robot` receives it).
    #[inline(always)]
    pub fn step_input(&mut self, command: Twist<f32>) -> Twist<f32> {
        let y = Twist::new(
            self.linear.step(command.linear),
            self.angular.step(command.angular),
        );
        self.noise.apply(y)
    }
}
