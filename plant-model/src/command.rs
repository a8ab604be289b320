//! How the controller's output becomes the plant's command: the one code path the offline
//! models and the live ROS 2 loop share.
//!
//! A robot takes either an **effort** (the PID output is the actuator command: motor
//! effort, duty, torque) or a **velocity** command (the PID output is *added* to the
//! velocity command, `c_k = c_{k−1} + u_k`, the form every ROS base takes under `cmd_vel`
//! and the paper's MORSE loop used, SPEC §8). In velocity form [`CommandShaper`] keeps the
//! running command within its range and rate; the tuner's `fopdt`/`sopdt` plants in
//! velocity form run it before the model, `morse-like` runs it as its own accumulator,
//! and `tuner-host ros2` runs it before publishing.

use crate::error::PlantError;
use crate::SAMPLE_TIME_S;
use pid_nostd::Twist;

/// What the controller's output is to the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum CommandForm {
    /// The output is the actuator command (motor effort, duty, torque).
    Effort,
    /// The output is added to a velocity command (`c_k = c_{k−1} + u_k`), which is
    /// then limited: a ROS robot's `cmd_vel`, the paper's MORSE loop.
    Velocity,
}

impl CommandForm {
    /// The name in a `[controller]` section: `effort` or `velocity`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Effort => "effort",
            Self::Velocity => "velocity",
        }
    }
}

/// The range and rate of one channel's command.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ChannelLimits {
    /// Lowest command (effort units, or m/s and rad/s in velocity form).
    pub output_min: f32,
    /// Highest command (`>= output_min`).
    pub output_max: f32,
    /// Largest change of the command per second (> 0; `inf` for none): effort per
    /// second, or m/s² and rad/s² in velocity form.
    pub rate_limit: f32,
}

impl ChannelLimits {
    /// `[-max, max]` with no rate limit.
    pub const fn symmetric(max: f32) -> Self {
        Self {
            output_min: -max,
            output_max: max,
            rate_limit: f32::INFINITY,
        }
    }

    /// Checks the range (ordered, not NaN; infinite ends allowed) and the rate (> 0).
    ///
    /// # Errors
    /// [`PlantError::Invalid`] naming the first bad field.
    pub fn validate(&self) -> Result<(), PlantError> {
        if self.output_min.is_nan() || self.output_max.is_nan() {
            return Err(PlantError::Invalid {
                name: "output_min",
                reason: "must be a number (output_max too)",
            });
        }
        if self.output_min > self.output_max {
            return Err(PlantError::Invalid {
                name: "output_min",
                reason: "must be <= output_max",
            });
        }
        if self.output_min == f32::INFINITY || self.output_max == f32::NEG_INFINITY {
            return Err(PlantError::Invalid {
                name: "output_max",
                reason: "the range must hold a finite command",
            });
        }
        if self.rate_limit.is_nan() || self.rate_limit <= 0.0 {
            return Err(PlantError::Invalid {
                name: "rate_limit",
                reason: "must be > 0 (inf for none)",
            });
        }
        Ok(())
    }

    /// Both ends finite.
    pub fn is_finite(&self) -> bool {
        self.output_min.is_finite() && self.output_max.is_finite()
    }
}

/// The limits of both channels' commands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandLimits {
    /// Linear velocity (or effort) command.
    pub linear: ChannelLimits,
    /// Angular velocity (or effort) command.
    pub angular: ChannelLimits,
}

impl CommandLimits {
    /// No limit at all: the plain running sum.
    pub const NONE: Self = Self {
        linear: ChannelLimits::symmetric(f32::INFINITY),
        angular: ChannelLimits::symmetric(f32::INFINITY),
    };
}

/// The velocity command built from the controller's output: accumulated
/// (`c_k = c_{k−1} + u_k` in `f32`), then limited to `rate_limit · T` per sample and to
/// `[output_min, output_max]`. The accumulator holds the limited value, so it never winds
/// up past what the robot was told: that is this form's anti-windup. A non-finite sum is
/// replaced by 0 (stop).
///
/// While no limit binds, the command is exactly the `f32` running sum of the outputs, the
/// operation `morse-like` does: the live loop and the offline models stay bit-equal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandShaper {
    limits: CommandLimits,
    max_step: Twist<f32>,
    command: Twist<f32>,
    /// Commands changed by a limit since the last reset.
    limited: usize,
}

impl CommandShaper {
    /// A shaper starting from a zero command.
    pub const fn new(limits: CommandLimits) -> Self {
        Self {
            limits,
            max_step: Twist::new(
                limits.linear.rate_limit * SAMPLE_TIME_S,
                limits.angular.rate_limit * SAMPLE_TIME_S,
            ),
            command: Twist::new(0.0, 0.0),
            limited: 0,
        }
    }

    /// The limits it applies.
    pub fn limits(&self) -> &CommandLimits {
        &self.limits
    }

    /// The command after the controller output `output`.
    #[inline]
    pub fn next(&mut self, output: Twist<f32>) -> Twist<f32> {
        self.shape(output, |previous, u| previous + u)
    }

    /// The command `output` itself, within the rate and range (effort form on a live
    /// robot: the output is the command, the limits a safety bound). Exactly `output`
    /// while no limit binds.
    #[inline]
    pub fn hold(&mut self, output: Twist<f32>) -> Twist<f32> {
        self.shape(output, |_, u| u)
    }

    /// Both channels' `wanted(previous, output)` within their limits (see [`limit_to`]).
    #[inline]
    fn shape(&mut self, output: Twist<f32>, wanted: impl Fn(f32, f32) -> f32) -> Twist<f32> {
        let (c, l, step) = (self.command, &self.limits, self.max_step);
        let linear = limit_to(
            c.linear,
            wanted(c.linear, output.linear),
            &l.linear,
            step.linear,
        );
        let angular = limit_to(
            c.angular,
            wanted(c.angular, output.angular),
            &l.angular,
            step.angular,
        );
        if linear.1 || angular.1 {
            self.limited = self.limited.saturating_add(1);
        }
        self.command = Twist::new(linear.0, angular.0);
        self.command
    }

    /// The present command.
    pub fn command(&self) -> Twist<f32> {
        self.command
    }

    /// How many commands a limit changed since the last reset.
    pub fn limited(&self) -> usize {
        self.limited
    }

    /// Back to a zero command.
    pub fn reset(&mut self) {
        self.command = Twist::new(0.0, 0.0);
        self.limited = 0;
    }
}

/// `wanted` within `±max_step` of `previous` and within the range, and whether a limit
/// changed it. A non-finite `wanted` is replaced by 0 (stop).
#[inline]
fn limit_to(previous: f32, wanted: f32, limits: &ChannelLimits, max_step: f32) -> (f32, bool) {
    if !wanted.is_finite() {
        return (0.0, true);
    }
    // Comparisons, not `clamp`: the limits may be infinite.
    let mut v = wanted;
    if v - previous > max_step {
        v = previous + max_step;
    } else if previous - v > max_step {
        v = previous - max_step;
    }
    if v > limits.output_max {
        v = limits.output_max;
    } else if v < limits.output_min {
        v = limits.output_min;
    }
    (v, v != wanted)
}
