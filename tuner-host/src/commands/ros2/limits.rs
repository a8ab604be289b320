//! Which acceleration limits a live command runs with, and the line that says so.
//!
//! Precedence, per channel: the command line (`--max-linear-accel`,
//! `--max-angular-accel`), then the robot's own limits (`--robot`), then the plant's
//! `[controller]` section (its `rate_limit`s in velocity form), then the live loop's
//! defaults. The defaults stay above what gains tuned offline on `morse-like` ask (5.5 m/s²,
//! 11.9 rad/s²), so without `--robot` a good controller runs as it would offline and the
//! lockstep bit-equality holds.

use super::options::RobotProfile;
use crate::ros2::abort::AbortRules;
use crate::ros2::live::LoopSettings;

/// Acceleration limits of the velocity command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelLimits {
    /// Largest change of the linear command, m/s².
    pub linear_m_s2: f32,
    /// Largest change of the angular command, rad/s².
    pub angular_rad_s2: f32,
}

impl AccelLimits {
    /// The acceleration limits of a plant's `[controller]` section: its rate limits in
    /// velocity form, where they are finite (none otherwise: an effort plant's rates are
    /// effort per second, and morse-like's accumulator is unlimited).
    pub fn of_setup(setup: &plant_model::ControllerSetup) -> Option<Self> {
        let (linear, angular) = (setup.linear.rate_limit, setup.angular.rate_limit);
        (setup.command == plant_model::CommandForm::Velocity
            && linear.is_finite()
            && angular.is_finite())
        .then_some(Self {
            linear_m_s2: linear,
            angular_rad_s2: angular,
        })
    }
}

/// The live loop's defaults: above what gains tuned offline on `morse-like` ask on the
/// paper's routes (5.5 m/s²; 11.9 rad/s² angular, from the D-on-error kick at the
/// steps), so a good controller runs exactly as it would offline, while a wild candidate
/// is held to them.
pub const DEFAULT_ACCEL: AccelLimits = AccelLimits {
    linear_m_s2: 10.0,
    angular_rad_s2: 20.0,
};

/// The Clearpath A200 Husky's limits (its `platform` velocity controller: 3 m/s²,
/// 6 rad/s²).
pub const A200_ACCEL: AccelLimits = AccelLimits {
    linear_m_s2: 3.0,
    angular_rad_s2: 6.0,
};

/// Where a limit in force came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// `--max-linear-accel` / `--max-angular-accel`.
    CommandLine,
    /// `--robot`.
    Robot(RobotProfile),
    /// The plant's `[controller]` section.
    Plant,
    /// The live loop's default.
    Default,
}

impl Source {
    /// Where the limit came from, as the limits line says it.
    pub fn label(self) -> &'static str {
        match self {
            Source::CommandLine => "command line",
            Source::Robot(RobotProfile::ClearpathA200) => "--robot clearpath-a200",
            Source::Plant => "the plant's [controller]",
            Source::Default => "default",
        }
    }
}

impl RobotProfile {
    /// The robot's own acceleration limits.
    pub fn acceleration_limits(self) -> AccelLimits {
        match self {
            RobotProfile::ClearpathA200 => A200_ACCEL,
        }
    }
}

/// The acceleration limits in force and where each came from (linear, angular):
/// `command_line` (each `None` when not given), then `robot`'s, then `plant`'s (the
/// `[controller]` section's, `None` until the plant carries one), then [`DEFAULT_ACCEL`].
pub fn acceleration_limits(
    command_line: (Option<f32>, Option<f32>),
    robot: Option<RobotProfile>,
    plant: Option<AccelLimits>,
) -> (AccelLimits, [Source; 2]) {
    let pick = |given: Option<f32>, of: fn(AccelLimits) -> f32| -> (f32, Source) {
        if let Some(v) = given {
            (v, Source::CommandLine)
        } else if let Some(r) = robot {
            (of(r.acceleration_limits()), Source::Robot(r))
        } else if let Some(p) = plant {
            (of(p), Source::Plant)
        } else {
            (of(DEFAULT_ACCEL), Source::Default)
        }
    };
    let linear = pick(command_line.0, |a| a.linear_m_s2);
    let angular = pick(command_line.1, |a| a.angular_rad_s2);
    (
        AccelLimits {
            linear_m_s2: linear.0,
            angular_rad_s2: angular.0,
        },
        [linear.1, angular.1],
    )
}

/// The one stderr line that starts a live run: every limit and abort rule in force.
pub fn limits_line(settings: &LoopSettings, sources: [Source; 2]) -> String {
    let l = &settings.limits;
    let AbortRules {
        rms,
        oscillation,
        max_distance_m,
    } = settings.abort;
    let distance = max_distance_m.map_or_else(|| "none".to_string(), |m| format!("{m} m"));
    format!(
        "limits: linear {} m/s, {} m/s² ({}); angular {} rad/s, {} rad/s² ({}); abort: error over {} for 1 s, RMS error over {rms} or oscillation over {oscillation} peak to peak in the last second; max distance {distance}",
        l.max_linear_m_s,
        l.max_linear_accel_m_s2,
        sources[0].label(),
        l.max_angular_rad_s,
        l.max_angular_accel_rad_s2,
        sources[1].label(),
        settings.abort_error,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const A200: Option<RobotProfile> = Some(RobotProfile::ClearpathA200);
    const PLANT: Option<AccelLimits> = Some(AccelLimits {
        linear_m_s2: 4.0,
        angular_rad_s2: 8.0,
    });

    #[test]
    fn the_command_line_then_the_robot_then_the_plant_then_the_default() {
        let none = (None, None);
        assert_eq!(
            acceleration_limits(none, None, None),
            (DEFAULT_ACCEL, [Source::Default; 2])
        );
        assert_eq!(acceleration_limits(none, A200, PLANT).0, A200_ACCEL);
        assert_eq!(
            acceleration_limits(none, None, PLANT).0,
            PLANT.unwrap_or(DEFAULT_ACCEL)
        );
        // Each channel on its own: the linear one given, the angular one the A200's.
        let (limits, sources) = acceleration_limits((Some(1.5), None), A200, PLANT);
        assert_eq!(limits.linear_m_s2, 1.5);
        assert_eq!(limits.angular_rad_s2, 6.0);
        assert_eq!(
            sources,
            [
                Source::CommandLine,
                Source::Robot(RobotProfile::ClearpathA200)
            ]
        );
    }
}
