//! The controller setup each plant is tuned with (a PLANT.toml's `[controller]` section):
//! gains come from the tuner, everything else from here, so that tuner, emitted file,
//! firmware and the live loop build one and the same loop.

use crate::command::{ChannelLimits, CommandForm, CommandLimits, CommandShaper};
use crate::error::PlantError;
use crate::AnyPlant;
use pid_nostd::{AntiWindup, DerivativeOn, DualPidConfig, Gains, PidConfig, Twist};

/// Output limit of the textbook controller used on `morse-like`, `fopdt` and `sopdt`: wide enough
/// never to bind in a sane run (the morse-like output is a velocity *increment* per
/// sample; 10 m/s per sample is no limit at all), finite so validation passes.
pub const TEXTBOOK_OUTPUT_LIMIT: f32 = 10.0;

/// Low-pass time constant on the Husky's D term, s: two samples, which tames the
/// encoder's quantization steps without delaying the D term past the plant's 0.08 s.
pub const HUSKY_DERIVATIVE_FILTER_S: f32 = 0.04;

/// The longest automatic back-calculation tracking time, s.
pub const MAX_AUTOMATIC_TRACKING_S: f32 = 60.0;

/// How the integrator is kept from winding up (the `anti_windup` key).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum AntiWindupKind {
    /// None beyond the integrator limits (the paper's textbook PID).
    None,
    /// Direction-aware conditional integration.
    Conditional,
    /// Back-calculation with tracking time `tracking_time_s` (0: automatic).
    BackCalculation,
}

/// What the D term differentiates (the `derivative_on` key).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum DerivativeSource {
    /// `−dy/dt`: no kick at a setpoint step.
    Measurement,
    /// `de/dt`, the textbook form.
    Error,
}

/// How the controller meets the plant: a PLANT.toml's `[controller]` section, documented
/// key by key in `docs/controller-section.md`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSetup {
    /// What the PID output is to the plant.
    pub command: CommandForm,
    /// Controller period, s. The models run at [`crate::SAMPLE_TIME_S`] only.
    pub sample_time_s: f32,
    /// Anti-windup scheme of the PID.
    pub anti_windup: AntiWindupKind,
    /// Back-calculation's tracking time `Tt`, s; 0 = automatic (`sqrt(Ti·Td)`, `Ti` for
    /// a PI controller, at least one sample), computed for each candidate's gains.
    pub tracking_time_s: f32,
    /// What the D term differentiates.
    pub derivative_on: DerivativeSource,
    /// Low-pass time constant on the D term, s (0 = none).
    pub derivative_filter_s: f32,
    /// Linear channel's command range and rate.
    pub linear: ChannelLimits,
    /// Angular channel's command range and rate.
    pub angular: ChannelLimits,
}

impl ControllerSetup {
    /// The Husky's firmware-grade controller: effort in `[-1, 1]`, D on measurement
    /// filtered with [`HUSKY_DERIVATIVE_FILTER_S`], conditional anti-windup.
    pub const HUSKY: Self = Self {
        command: CommandForm::Effort,
        sample_time_s: crate::SAMPLE_TIME_S,
        anti_windup: AntiWindupKind::Conditional,
        tracking_time_s: 0.0,
        derivative_on: DerivativeSource::Measurement,
        derivative_filter_s: HUSKY_DERIVATIVE_FILTER_S,
        linear: ChannelLimits::symmetric(1.0),
        angular: ChannelLimits::symmetric(1.0),
    };

    /// The paper's textbook PID (`u = kp·e + ki·∫e + kd·de/dt`) on an effort plant: D on
    /// error, no filter, no anti-windup (the paper has none), output limited to
    /// ±[`TEXTBOOK_OUTPUT_LIMIT`] only so that a diverging candidate stays finite: the
    /// `fopdt` and `sopdt` presets' setup.
    pub const TEXTBOOK: Self = Self {
        command: CommandForm::Effort,
        sample_time_s: crate::SAMPLE_TIME_S,
        anti_windup: AntiWindupKind::None,
        tracking_time_s: 0.0,
        derivative_on: DerivativeSource::Error,
        derivative_filter_s: 0.0,
        linear: ChannelLimits::symmetric(TEXTBOOK_OUTPUT_LIMIT),
        angular: ChannelLimits::symmetric(TEXTBOOK_OUTPUT_LIMIT),
    };

    /// The `morse-like` preset's: the textbook PID in velocity form, its command the
    /// preset's own unlimited accumulator (the paper's MORSE state machine).
    pub const MORSE: Self = Self {
        command: CommandForm::Velocity,
        linear: ChannelLimits::symmetric(f32::INFINITY),
        angular: ChannelLimits::symmetric(f32::INFINITY),
        ..Self::TEXTBOOK
    };

    /// What `identify` writes for a robot whose log showed commands up to `max_linear` and
    /// `max_angular` in magnitude: back-calculation with automatic tracking, D on
    /// measurement with a two-sample filter, the range seen; in velocity form the live
    /// loop's default acceleration limits (10 m/s², 20 rad/s²).
    pub fn identified(command: CommandForm, max_linear: f32, max_angular: f32) -> Self {
        let (rate_linear, rate_angular) = match command {
            CommandForm::Effort => (f32::INFINITY, f32::INFINITY),
            CommandForm::Velocity => (10.0, 20.0),
        };
        let channel = |max: f32, rate_limit: f32| ChannelLimits {
            output_min: -max,
            output_max: max,
            rate_limit,
        };
        Self {
            command,
            sample_time_s: crate::SAMPLE_TIME_S,
            anti_windup: AntiWindupKind::BackCalculation,
            tracking_time_s: 0.0,
            derivative_on: DerivativeSource::Measurement,
            derivative_filter_s: HUSKY_DERIVATIVE_FILTER_S,
            linear: channel(max_linear, rate_linear),
            angular: channel(max_angular, rate_angular),
        }
    }

    /// The built-in setup of the preset `name` (`None` for an unknown name).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "husky" => Some(Self::HUSKY),
            "morse-like" => Some(Self::MORSE),
            "fopdt" | "sopdt" => Some(Self::TEXTBOOK),
            _ => None,
        }
    }

    /// Checks every key.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad key.
    pub fn validate(&self) -> Result<(), PlantError> {
        // Exact: the plants' discretisations are computed for this period only.
        if self.sample_time_s != crate::SAMPLE_TIME_S {
            return Err(PlantError::Invalid {
                name: "sample_time_s",
                reason: "must be 0.02 (the models run at 50 Hz only)",
            });
        }
        if !(self.tracking_time_s >= 0.0 && self.tracking_time_s.is_finite()) {
            return Err(PlantError::Invalid {
                name: "tracking_time_s",
                reason: "must be finite and >= 0 (0 = automatic)",
            });
        }
        if !(self.derivative_filter_s >= 0.0 && self.derivative_filter_s.is_finite()) {
            return Err(PlantError::Invalid {
                name: "derivative_filter_s",
                reason: "must be finite and >= 0",
            });
        }
        self.linear.validate()?;
        self.angular.validate()?;
        if self.command == CommandForm::Effort
            && !(self.linear.is_finite() && self.angular.is_finite())
        {
            return Err(PlantError::Invalid {
                name: "output_max",
                reason: "must be finite in effort form (the actuator's range)",
            });
        }
        Ok(())
    }

    /// The command limits of velocity form.
    pub const fn command_limits(&self) -> CommandLimits {
        CommandLimits {
            linear: self.linear,
            angular: self.angular,
        }
    }

    /// Both loops with the given gains.
    pub fn dual_config(&self, linear: Gains<f32>, angular: Gains<f32>) -> DualPidConfig<f32> {
        DualPidConfig {
            linear: self.pid_config(linear, &self.linear),
            angular: self.pid_config(angular, &self.angular),
        }
    }

    /// One loop with `gains` on a channel with `limits`.
    ///
    /// - Effort: the PID output is clamped to the range, its rate limited by the PID's
    ///   slew-rate limit; the anti-windup acts at that clamp.
    /// - Velocity: the output is an increment, bounded by the largest step the shaper
    ///   takes (the range's width, or `rate_limit · T` if smaller;
    ///   ±[`TEXTBOOK_OUTPUT_LIMIT`] when both are unbounded); the range itself is the
    ///   accumulated command's ([`crate::command::CommandShaper`]).
    pub fn pid_config(&self, gains: Gains<f32>, limits: &ChannelLimits) -> PidConfig<f32> {
        let mut config = match self.command {
            CommandForm::Effort => {
                let mut c = PidConfig::new(
                    gains,
                    self.sample_time_s,
                    limits.output_min,
                    limits.output_max,
                );
                if limits.rate_limit.is_finite() {
                    c.output_rate_limit = Some(limits.rate_limit);
                }
                c
            }
            CommandForm::Velocity => {
                // The largest increment the shaper can take in one sample: clamping the
                // PID there changes no command, and lets its anti-windup act whenever
                // the rate limit binds (the range limit binds in the shaper only).
                let width = limits.output_max - limits.output_min;
                let step = limits.rate_limit * self.sample_time_s;
                let w = match (width.is_finite(), step.is_finite()) {
                    (true, true) => width.min(step),
                    (true, false) => width,
                    (false, true) => step,
                    (false, false) => TEXTBOOK_OUTPUT_LIMIT,
                };
                PidConfig::new(gains, self.sample_time_s, -w, w)
            }
        };
        config.derivative_on = match self.derivative_on {
            DerivativeSource::Measurement => DerivativeOn::Measurement,
            DerivativeSource::Error => DerivativeOn::Error,
        };
        config.derivative_filter_s = self.derivative_filter_s;
        config.anti_windup = match self.anti_windup {
            AntiWindupKind::None => AntiWindup::None,
            AntiWindupKind::Conditional => AntiWindup::Conditional,
            AntiWindupKind::BackCalculation => AntiWindup::BackCalculation {
                tracking_time_s: self.tracking_time_for(gains),
            },
        };
        config
    }

    /// Back-calculation's tracking time for `gains`: the key's value, or when it is 0,
    /// `sqrt(Ti·Td)` (Åström–Hägglund), `Ti` without D, at least one sample; 1 s for a
    /// controller without integral action (nothing to wind up).
    pub fn tracking_time_for(&self, gains: Gains<f32>) -> f32 {
        if self.tracking_time_s > 0.0 {
            return self.tracking_time_s;
        }
        if gains.ki.is_nan() || gains.ki <= 0.0 {
            return 1.0;
        }
        let ti = gains.kp / gains.ki;
        let tt = if gains.kd > 0.0 && gains.kp > 0.0 {
            libm::sqrtf(ti * (gains.kd / gains.kp))
        } else {
            ti
        };
        // Capped at a minute: beyond it tracking does nothing a 50 Hz loop would notice,
        // and fixed point cannot hold `sample_time_s / tracking_time_s`.
        if tt.is_finite() && tt > self.sample_time_s {
            tt.min(MAX_AUTOMATIC_TRACKING_S)
        } else {
            self.sample_time_s
        }
    }
}

/// The setup of both loops for `preset`, with the given gains, at 50 Hz: the plant's own
/// [`ControllerSetup`] ([`AnyPlant::controller_setup`]).
pub fn default_controller(
    preset: &AnyPlant,
    gains_linear: Gains<f32>,
    gains_angular: Gains<f32>,
) -> DualPidConfig<f32> {
    preset
        .controller_setup()
        .dual_config(gains_linear, gains_angular)
}

/// One loop of the Husky's firmware-grade controller ([`ControllerSetup::HUSKY`]).
pub fn husky_loop(gains: Gains<f32>) -> PidConfig<f32> {
    ControllerSetup::HUSKY.pid_config(gains, &ControllerSetup::HUSKY.linear)
}

/// One loop of the paper's textbook PID ([`ControllerSetup::TEXTBOOK`]).
pub fn textbook_loop(gains: Gains<f32>) -> PidConfig<f32> {
    ControllerSetup::TEXTBOOK.pid_config(gains, &ControllerSetup::TEXTBOOK.linear)
}

/// A plant's side of the loop: its [`ControllerSetup`] and, in velocity form, the running
/// command ([`CommandShaper`]) between the controller's output and the plant's input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    setup: ControllerSetup,
    shaper: CommandShaper,
}

impl Actuator {
    /// The actuator of `setup`, validated.
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad key.
    pub fn new(setup: ControllerSetup) -> Result<Self, PlantError> {
        setup.validate()?;
        Ok(Self::unchecked(setup))
    }

    /// For the built-in setups, which are valid.
    pub(crate) const fn unchecked(setup: ControllerSetup) -> Self {
        Self {
            setup,
            shaper: CommandShaper::new(setup.command_limits()),
        }
    }

    /// The setup.
    pub fn setup(&self) -> &ControllerSetup {
        &self.setup
    }

    /// The plant's input for the controller output `output`: the output itself in effort
    /// form, the shaped running command in velocity form.
    #[inline]
    pub fn command(&mut self, output: Twist<f32>) -> Twist<f32> {
        match self.setup.command {
            CommandForm::Effort => output,
            CommandForm::Velocity => self.shaper.next(output),
        }
    }

    /// The running command back to 0.
    pub fn reset(&mut self) {
        self.shaper.reset();
    }
}
