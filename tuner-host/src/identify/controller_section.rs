//! The `[controller]` section `identify` writes into the `PLANT.toml`
//! (docs/controller-section.md): how the controller meets this robot, read from its log.
//!
//! Written as text, not through the `ControllerSetup` struct the `[controller]` parser
//! defines, so this file is the one place to switch over when that lands.

use pid_nostd::Twist;

/// What the log's command column is: the actuator's input, or a velocity command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CommandForm {
    /// Motor effort, PWM duty, torque or voltage: the PID output is the command.
    Effort,
    /// A velocity command in m/s and rad/s (`cmd_vel`): the PID output is added to it.
    Velocity,
}

impl CommandForm {
    /// The name, as in the section's `command` key.
    pub fn name(self) -> &'static str {
        match self {
            Self::Effort => "effort",
            Self::Velocity => "velocity",
        }
    }
}

/// The live loop's acceleration limits in velocity form (m/s², rad/s²).
const VELOCITY_RATE_LIMITS: Twist<f64> = Twist {
    linear: 10.0,
    angular: 20.0,
};

/// The section for `form`, with output limits `±limits` per channel (the largest
/// |command| the log holds: the range the robot was seen to take), back-calculation with
/// automatic tracking, D on measurement through a 0.04 s filter, at 50 Hz.
pub fn controller_section(form: CommandForm, limits: Twist<f64>) -> String {
    // `{:?}` writes every f64 with a point or an exponent, so TOML reads a float back.
    let rate = |r: f64| match form {
        CommandForm::Effort => "inf".to_string(),
        CommandForm::Velocity => format!("{r:?}"),
    };
    let channel = |name: &str, limit: f64, r: f64| {
        format!(
            "\n[controller.{name}]\noutput_min = {:?}\noutput_max = {:?}\nrate_limit = {}\n",
            -limit,
            limit,
            rate(r)
        )
    };
    format!(
        "\n# How the controller meets this robot (docs/controller-section.md): the limits are\n\
         # the largest |command| the log holds.\n\
         [controller]\n\
         command = \"{}\"\n\
         sample_time_s = 0.02\n\
         anti_windup = \"back-calculation\"\n\
         tracking_time_s = 0.0\n\
         derivative_on = \"measurement\"\n\
         derivative_filter_s = 0.04\n{}{}",
        form.name(),
        channel("linear", limits.linear, VELOCITY_RATE_LIMITS.linear),
        channel("angular", limits.angular, VELOCITY_RATE_LIMITS.angular),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_section_reads_as_toml_with_the_contract_keys() {
        let text = controller_section(CommandForm::Velocity, Twist::new(1.0, 0.5));
        let v: toml::Value = toml::from_str(&text).expect("TOML");
        let c = &v["controller"];
        assert_eq!(c["command"].as_str(), Some("velocity"));
        assert_eq!(c["tracking_time_s"].as_float(), Some(0.0));
        assert_eq!(c["linear"]["output_min"].as_float(), Some(-1.0));
        assert_eq!(c["angular"]["output_max"].as_float(), Some(0.5));
        assert_eq!(c["angular"]["rate_limit"].as_float(), Some(20.0));
        let effort = controller_section(CommandForm::Effort, Twist::new(1.0, 0.5));
        let v: toml::Value = toml::from_str(&effort).expect("TOML");
        let rate = v["controller"]["linear"]["rate_limit"].as_float();
        assert!(rate.is_some_and(f64::is_infinite), "{rate:?}");
    }
}
