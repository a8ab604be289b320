//! The `sopdt` preset: second order (two real lags) plus dead time on each channel,
//! discretised exactly for a zero-order-hold input at 50 Hz, fractional dead time included.
//!
//! `G(s) = K·e^{−θs}/((τ₁s + 1)(τ₂s + 1))` is run as two first-order lags in series,
//! `x' = (K·u − x)/τ₁`, `y' = (x − y)/τ₂`. Over a stretch `h` with the input held at `u`
//! the exact solution is `x ← α₁·x + (1 − α₁)·K·u` and
//! `y ← α₂·y + (1 − α₂)·K·u + c·(x − K·u)`, `αᵢ = exp(−h/τᵢ)`,
//! `c = τ₁·(α₁ − α₂)/(τ₁ − τ₂)` (`(h/τ)·α` when `τ₁ = τ₂`). A dead time of `d + f`
//! samples holds `u_{k−d−1}` over the first `f·T` of the period and `u_{k−d}` over the
//! rest, so one period is one or two such stretches: exact for any dead time.
//! `time_constant2_s = 0` is the FOPDT of the other two parameters.
//!
//! A separate preset rather than an option of `fopdt`: `FopdtParams` keeps its three
//! fields (SPEC §4), and a `PLANT = "sopdt"` file says what it was tuned on.

use crate::controller_setup::{Actuator, ControllerSetup};
use crate::dead_time::{DeadTime, InputHistory};
use crate::error::{finite, non_negative, positive, PlantError};
use crate::noise::{NoiseSource, SensorNoise};
use crate::{Plant, SAMPLE_TIME_S};
use pid_nostd::Twist;

/// One SOPDT channel.
///
/// Default: gain 1, time constants 0.25 s and 0.1 s, dead time 0.04 s: the `fopdt`
/// default with a second, faster lag (an actuator's or a filter's).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct SopdtParams {
    /// Static gain K, output units per command unit (finite; may be negative or 0).
    pub gain: f32,
    /// The first time constant τ₁, s (> 0).
    pub time_constant_s: f32,
    /// The second time constant τ₂, s (>= 0; 0 makes the channel first order).
    pub time_constant2_s: f32,
    /// Dead time θ, s: from 0 to 63 samples (1.26 s), fractions of a sample included.
    pub dead_time_s: f32,
}

impl Default for SopdtParams {
    fn default() -> Self {
        Self {
            gain: 1.0,
            time_constant_s: 0.25,
            time_constant2_s: 0.1,
            dead_time_s: 0.04,
        }
    }
}

impl SopdtParams {
    /// Checks every field.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad field.
    pub fn validate(&self) -> Result<(), PlantError> {
        finite(self.gain, "gain")?;
        positive(self.time_constant_s, "time_constant_s")?;
        non_negative(self.time_constant2_s, "time_constant2_s")?;
        DeadTime::new(self.dead_time_s).map(|_| ())
    }
}

/// The exact update over a stretch of `h` seconds with a held input (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stretch {
    alpha1: f32,
    alpha2: f32,
    c: f32,
}

impl Stretch {
    /// Computed in f64 (through `libm`, so host and firmware get the same bits): `c` is
    /// a difference quotient that loses digits when the time constants are close.
    fn new(h_s: f64, tau1_s: f64, tau2_s: f64) -> Self {
        let alpha1 = libm::exp(-h_s / tau1_s);
        let alpha2 = if tau2_s > 0.0 {
            libm::exp(-h_s / tau2_s)
        } else {
            0.0
        };
        let c = if libm::fabs(tau1_s - tau2_s) <= 1e-9 * tau1_s {
            h_s / tau1_s * alpha1
        } else {
            tau1_s * (alpha1 - alpha2) / (tau1_s - tau2_s)
        };
        Self {
            alpha1: alpha1 as f32,
            alpha2: alpha2 as f32,
            c: c as f32,
        }
    }

    fn apply(&self, x: &mut f32, y: &mut f32, target: f32) {
        *y = self.alpha2 * *y + (1.0 - self.alpha2) * target + self.c * (*x - target);
        *x = self.alpha1 * *x + (1.0 - self.alpha1) * target;
    }
}

/// One channel's running state.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Channel {
    gain: f32,
    dead_time: DeadTime,
    /// The first `f·T` of a period (unused for a whole dead time).
    early: Stretch,
    /// The rest of the period (all of it for a whole dead time).
    late: Stretch,
    x: f32,
    y: f32,
    history: InputHistory,
}

impl Channel {
    fn new(p: &SopdtParams) -> Result<Self, PlantError> {
        p.validate()?;
        let dead_time = DeadTime::new(p.dead_time_s)?;
        let period = f64::from(SAMPLE_TIME_S);
        let f = f64::from(dead_time.fraction);
        let (tau1, tau2) = (f64::from(p.time_constant_s), f64::from(p.time_constant2_s));
        Ok(Self {
            gain: p.gain,
            dead_time,
            early: Stretch::new(f * period, tau1, tau2),
            late: Stretch::new((1.0 - f) * period, tau1, tau2),
            x: 0.0,
            y: 0.0,
            history: InputHistory::new(),
        })
    }

    fn step(&mut self, u: f32) -> f32 {
        self.history.push(u);
        if self.dead_time.fraction > 0.0 {
            let earlier = self.gain * self.history.back(self.dead_time.whole + 1);
            self.early.apply(&mut self.x, &mut self.y, earlier);
        }
        let held = self.gain * self.history.back(self.dead_time.whole);
        self.late.apply(&mut self.x, &mut self.y, held);
        self.y
    }

    fn reset(&mut self) {
        self.x = 0.0;
        self.y = 0.0;
        self.history.reset();
    }
}

/// Two independent SOPDT channels (linear, angular). Starts at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sopdt {
    params: Twist<SopdtParams>,
    linear: Channel,
    angular: Channel,
    noise: NoiseSource,
    actuator: Actuator,
}

impl Sopdt {
    /// Validates both channels and returns the plant at rest, without noise.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the bad field (of the linear channel first): a
    /// non-finite gain, a first time constant that is not > 0, a negative second one, a
    /// dead time that is negative or longer than 63 samples.
    pub fn new(linear: SopdtParams, angular: SopdtParams) -> Result<Self, PlantError> {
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
    pub fn params(&self) -> Twist<SopdtParams> {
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

impl Plant for Sopdt {
    fn reset(&mut self) {
        self.linear.reset();
        self.angular.reset();
        self.noise.reset();
        self.actuator.reset();
    }

    fn step(&mut self, output: Twist<f32>) -> Twist<f32> {
        let command = self.actuator.command(output);
        self.step_input(command)
    }
}

impl Sopdt {
    /// One period with `command` as the plant's own input, past the controller setup's
    /// command shaping (a live robot's `cmd_vel` as `tuner-host ros2 robot` receives it).
    pub fn step_input(&mut self, command: Twist<f32>) -> Twist<f32> {
        let y = Twist::new(
            self.linear.step(command.linear),
            self.angular.step(command.angular),
        );
        self.noise.apply(y)
    }
}
