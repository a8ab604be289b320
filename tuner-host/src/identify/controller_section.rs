//! The `[controller]` section `identify` writes into the `PLANT.toml`
//! (docs/controller-section.md): how the controller meets this robot, read from its log.
//!
//! Rendered from `plant_model::ControllerSetup::identified`, so the file reads back as
//! the very setup (`evaluation::controller_toml`).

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

/// The section for `form`, with output limits `±limits` per channel (the largest
/// |command| the log holds: the range the robot was seen to take), back-calculation with
/// automatic tracking, D on measurement through a 0.04 s filter, at 50 Hz, and in velocity
/// form the live loop's acceleration limits: `plant_model::ControllerSetup::identified`.
pub fn controller_section(form: CommandForm, limits: Twist<f64>) -> String {
    let form = match form {
        CommandForm::Effort => plant_model::CommandForm::Effort,
        CommandForm::Velocity => plant_model::CommandForm::Velocity,
    };
    // f32, as every PLANT.toml value: the range the plant-model reads back.
    let setup =
        plant_model::ControllerSetup::identified(form, limits.linear as f32, limits.angular as f32);
    format!(
        "\n# How the controller meets this robot (docs/controller-section.md): the limits are\n\
         # the largest |command| the log holds; edit them to your actuator's range.\n{}",
        crate::evaluation::controller_toml::render(&setup)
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
