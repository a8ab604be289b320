//! The rules that keep a tuner from leaving a robot moving (SPEC §8): the command is the
//! accumulated controller output within velocity and acceleration limits, an episode
//! whose error stays large is aborted, and an episode starts only from rest.
//!
//! Zero on every way out is the caller's part: [`super::live`] publishes a zero command
//! whenever an episode ends, however it ends.

use pid_nostd::Twist;
use plant_model::{ChannelLimits, ControllerSetup, SAMPLE_TIME_S};

/// Speeds below which the robot is at rest, m/s and rad/s (SPEC §8).
pub const REST_SPEED: f32 = 0.02;

/// How long the error must stay above `--abort-error` for an episode to be aborted, s.
pub const ABORT_AFTER_S: f32 = 1.0;

/// Limits on the velocity command sent to the robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandLimits {
    /// Largest |linear velocity command|, m/s.
    pub max_linear_m_s: f32,
    /// Largest |angular velocity command|, rad/s.
    pub max_angular_rad_s: f32,
    /// Largest change of the linear command, m/s².
    pub max_linear_accel_m_s2: f32,
    /// Largest change of the angular command, rad/s².
    pub max_angular_accel_rad_s2: f32,
}

impl CommandLimits {
    /// Checks that every limit is positive (`inf` allowed for the accelerations).
    ///
    /// # Errors
    /// The flag and value of the first bad limit.
    pub fn validate(&self) -> Result<(), String> {
        for (flag, v, inf_ok) in [
            ("--max-linear", self.max_linear_m_s, false),
            ("--max-angular", self.max_angular_rad_s, false),
            ("--max-linear-accel", self.max_linear_accel_m_s2, true),
            ("--max-angular-accel", self.max_angular_accel_rad_s2, true),
        ] {
            let ok = v > 0.0 && (v.is_finite() || (inf_ok && v == f32::INFINITY));
            if !ok {
                return Err(format!("{flag} {v}: must be a positive number"));
            }
        }
        Ok(())
    }
}

impl CommandLimits {
    /// The limits the live loop shapes its commands with for a plant whose
    /// `[controller]` section is `setup`: the intersection of these (the command line's,
    /// a safety bound) with the setup's, so that a loop tuned offline within the plant's
    /// limits runs live exactly as offline, and no command exceeds either. In effort form
    /// the command is the actuator's (effort, not m/s): the setup's range and rate alone
    /// bound it.
    pub fn for_setup(&self, setup: &ControllerSetup) -> plant_model::CommandLimits {
        if setup.command == plant_model::CommandForm::Effort {
            return setup.command_limits();
        }
        let channel = |c: ChannelLimits, max_abs: f32, accel: f32| ChannelLimits {
            output_min: c.output_min.max(-max_abs),
            output_max: c.output_max.min(max_abs),
            rate_limit: c.rate_limit.min(accel),
        };
        plant_model::CommandLimits {
            linear: channel(
                setup.linear,
                self.max_linear_m_s,
                self.max_linear_accel_m_s2,
            ),
            angular: channel(
                setup.angular,
                self.max_angular_rad_s,
                self.max_angular_accel_rad_s2,
            ),
        }
    }
}

/// Watches the tracking error: an episode whose error on either channel stays above
/// `threshold` for [`ABORT_AFTER_S`] is to be aborted (and scored unfit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AbortWatch {
    threshold: f32,
    samples_needed: usize,
    run: Twist<usize>,
}

impl AbortWatch {
    /// A watch with `--abort-error threshold`.
    pub fn new(threshold: f32) -> Self {
        Self {
            threshold,
            // 1 s at 50 Hz: 50 samples; rounded so 0.999.. gives 50, not 49.
            samples_needed: (ABORT_AFTER_S / SAMPLE_TIME_S).round() as usize,
            run: Twist::new(0, 0),
        }
    }

    /// Takes one sample; `true` once the error has stayed above the threshold long enough.
    /// A non-finite error counts as above it.
    pub fn push(&mut self, setpoint: Twist<f32>, measurement: Twist<f32>) -> bool {
        let above = |r: f32, y: f32| {
            let e = (r - y).abs();
            e > self.threshold || e.is_nan()
        };
        let bump = |run: usize, is_above: bool| if is_above { run + 1 } else { 0 };
        self.run = Twist::new(
            bump(self.run.linear, above(setpoint.linear, measurement.linear)),
            bump(
                self.run.angular,
                above(setpoint.angular, measurement.angular),
            ),
        );
        self.run.linear >= self.samples_needed || self.run.angular >= self.samples_needed
    }
}

/// Both speeds of `measurement` are under [`REST_SPEED`].
pub fn at_rest(measurement: Twist<f32>) -> bool {
    measurement.linear.abs() < REST_SPEED && measurement.angular.abs() < REST_SPEED
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: CommandLimits = CommandLimits {
        max_linear_m_s: 1.0,
        max_angular_rad_s: 1.0,
        max_linear_accel_m_s2: 3.0,
        max_angular_accel_rad_s2: 6.0,
    };

    #[test]
    fn the_live_limits_are_the_tighter_of_the_command_lines_and_the_plants() {
        let setup = ControllerSetup::identified(plant_model::CommandForm::Velocity, 0.8, 2.0);
        let l = LIMITS.for_setup(&setup);
        assert_eq!((l.linear.output_min, l.linear.output_max), (-0.8, 0.8));
        assert_eq!((l.angular.output_min, l.angular.output_max), (-1.0, 1.0));
        assert_eq!((l.linear.rate_limit, l.angular.rate_limit), (3.0, 6.0));
        // morse-like's unlimited accumulator: the command line's limits alone.
        let l = LIMITS.for_setup(&ControllerSetup::MORSE);
        assert_eq!((l.linear.output_max, l.linear.rate_limit), (1.0, 3.0));
    }

    #[test]
    fn the_watch_fires_after_one_second_above_the_threshold_not_before() {
        let mut watch = AbortWatch::new(0.5);
        let r = Twist::new(0.6, 0.0);
        let y = Twist::new(0.0, 0.0);
        for _ in 0..49 {
            assert!(!watch.push(r, y));
        }
        assert!(watch.push(r, y));
        // Back under the threshold: the count starts again.
        let mut watch = AbortWatch::new(0.5);
        for _ in 0..49 {
            watch.push(r, y);
        }
        assert!(!watch.push(r, Twist::new(0.2, 0.0)));
        assert!(!watch.push(r, y));
        assert!(!watch.push(Twist::new(f32::NAN, 0.0), y));
    }

    #[test]
    fn rest_means_both_speeds_under_two_centimetres_per_second() {
        assert!(at_rest(Twist::new(0.019, -0.019)));
        assert!(!at_rest(Twist::new(0.0, 0.021)));
        assert!(!at_rest(Twist::new(f32::NAN, 0.0)));
    }
}
