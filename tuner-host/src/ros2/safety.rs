//! The rules that keep a tuner from leaving a robot moving (SPEC §8): the command is the
//! accumulated controller output within velocity and acceleration limits, an episode
//! whose error stays large is aborted, and an episode starts only from rest.
//!
//! Zero on every way out is the caller's part: [`super::live`] publishes a zero command
//! whenever an episode ends, however it ends.

use pid_nostd::Twist;
use plant_model::SAMPLE_TIME_S;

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

/// The velocity command of a ROS robot built from the controller's output: accumulated,
/// as the paper's MORSE state machine did (`command += PID(e)`, the `morse-like` reading
/// of SPEC §1), then limited. The accumulator itself holds the limited value, so it
/// never winds up past what the robot was told.
///
/// While no limit binds, the command is `c_k = c_{k−1} + u_k` in `f32`, the operation the
/// `morse-like` plant does: the live loop and the offline model stay bit-equal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandShaper {
    limits: CommandLimits,
    command: Twist<f32>,
    /// Commands changed by a limit in this episode.
    limited: usize,
}

impl CommandShaper {
    /// A shaper starting from a zero command.
    pub fn new(limits: CommandLimits) -> Self {
        Self {
            limits,
            command: Twist::new(0.0, 0.0),
            limited: 0,
        }
    }

    /// The command after the controller output `output`.
    pub fn next(&mut self, output: Twist<f32>) -> Twist<f32> {
        let l = &self.limits;
        let linear = limit(
            self.command.linear,
            output.linear,
            l.max_linear_m_s,
            l.max_linear_accel_m_s2 * SAMPLE_TIME_S,
        );
        let angular = limit(
            self.command.angular,
            output.angular,
            l.max_angular_rad_s,
            l.max_angular_accel_rad_s2 * SAMPLE_TIME_S,
        );
        if linear.1 || angular.1 {
            self.limited += 1;
        }
        self.command = Twist::new(linear.0, angular.0);
        self.command
    }

    /// How many commands a limit changed.
    pub fn limited(&self) -> usize {
        self.limited
    }
}

/// `previous + increment` within `±max_step` of `previous` and `±max_abs` of 0, and
/// whether a limit changed it. A non-finite result is replaced by 0 (stop).
fn limit(previous: f32, increment: f32, max_abs: f32, max_step: f32) -> (f32, bool) {
    let wanted = previous + increment;
    if !wanted.is_finite() {
        return (0.0, true);
    }
    let mut v = wanted;
    if v - previous > max_step {
        v = previous + max_step;
    } else if previous - v > max_step {
        v = previous - max_step;
    }
    if v > max_abs {
        v = max_abs;
    } else if v < -max_abs {
        v = -max_abs;
    }
    (v, v != wanted)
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
    use proptest::prelude::*;

    const LIMITS: CommandLimits = CommandLimits {
        max_linear_m_s: 1.0,
        max_angular_rad_s: 1.0,
        max_linear_accel_m_s2: 3.0,
        max_angular_accel_rad_s2: 6.0,
    };

    proptest! {
        #[test]
        fn the_command_never_leaves_its_limits(
            outputs in proptest::collection::vec((-5.0f32..5.0, -5.0f32..5.0), 1..200)
        ) {
            let mut shaper = CommandShaper::new(LIMITS);
            let mut previous = Twist::new(0.0f32, 0.0);
            for (l, a) in outputs {
                let c = shaper.next(Twist::new(l, a));
                prop_assert!(c.linear.abs() <= 1.0 && c.angular.abs() <= 1.0);
                prop_assert!((c.linear - previous.linear).abs() <= 3.0 * 0.02 + 1e-6);
                prop_assert!((c.angular - previous.angular).abs() <= 6.0 * 0.02 + 1e-6);
                previous = c;
            }
        }

        #[test]
        fn within_the_limits_the_command_is_the_plain_f32_sum(
            outputs in proptest::collection::vec((-0.05f32..0.05, -0.1f32..0.1), 1..20)
        ) {
            let mut shaper = CommandShaper::new(LIMITS);
            let mut sum = Twist::new(0.0f32, 0.0);
            for (l, a) in outputs {
                sum.linear += l;
                sum.angular += a;
                prop_assert_eq!(shaper.next(Twist::new(l, a)), sum);
            }
            prop_assert_eq!(shaper.limited(), 0);
        }
    }

    #[test]
    fn a_non_finite_output_stops_the_channel() {
        let mut shaper = CommandShaper::new(LIMITS);
        shaper.next(Twist::new(0.05, 0.05));
        let c = shaper.next(Twist::new(f32::NAN, 0.0));
        assert_eq!(c.linear, 0.0);
        assert_eq!(c.angular, 0.05);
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
