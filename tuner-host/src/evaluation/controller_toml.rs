//! A PLANT.toml's `[controller]` section (docs/controller-section.md): read apart from the
//! preset's parameters, each key laid over the preset's own setup.

use crate::failure::Failure;
use plant_model::{AntiWindupKind, ChannelLimits, CommandForm, ControllerSetup, DerivativeSource};
use std::path::Path;

/// The keys of `[controller]`, each optional (the preset's value where absent).
#[derive(Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Section {
    command: Option<CommandForm>,
    sample_time_s: Option<f32>,
    anti_windup: Option<AntiWindupKind>,
    tracking_time_s: Option<f32>,
    derivative_on: Option<DerivativeSource>,
    derivative_filter_s: Option<f32>,
    linear: Option<Channel>,
    angular: Option<Channel>,
}

/// `[controller.linear]` and `[controller.angular]`.
#[derive(Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Channel {
    output_min: Option<f32>,
    output_max: Option<f32>,
    rate_limit: Option<f32>,
}

#[derive(Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Document {
    #[serde(default)]
    controller: Section,
}

/// `text` as two texts of the same lines: the preset's parameters with the
/// `[controller]` tables' lines blank, and those tables with every other line blank, so
/// each parses alone and an error's line number is the file's.
pub(super) fn split(text: &str) -> (String, String) {
    let (mut params, mut controller) = (String::new(), String::new());
    let mut inside = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') && !t.starts_with("[[") {
            let name = t
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim();
            inside = name == "controller" || name.starts_with("controller.");
        }
        let (mine, other) = if inside {
            (&mut controller, &mut params)
        } else {
            (&mut params, &mut controller)
        };
        mine.push_str(line);
        mine.push('\n');
        other.push('\n');
    }
    (params, controller)
}

/// The setup `text` (the controller half of [`split`]) gives over `base`.
///
/// # Errors
/// An unknown key or a value of the wrong type (named, with its line).
pub(super) fn read(
    text: &str,
    base: ControllerSetup,
    path: &Path,
) -> Result<ControllerSetup, Failure> {
    let doc: Document = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .and_then(|s| text.get(..s.start))
            .map_or_else(String::new, |t| {
                format!(" (line {})", t.matches('\n').count() + 1)
            });
        Failure::new(format!(
            "--plant-config {}: [controller]: {}{line}",
            path.display(),
            e.message().trim().replace('\n', " ")
        ))
    })?;
    let s = doc.controller;
    let channel = |c: Option<Channel>, base: ChannelLimits| {
        let c = c.unwrap_or_default();
        ChannelLimits {
            output_min: c.output_min.unwrap_or(base.output_min),
            output_max: c.output_max.unwrap_or(base.output_max),
            rate_limit: c.rate_limit.unwrap_or(base.rate_limit),
        }
    };
    Ok(ControllerSetup {
        command: s.command.unwrap_or(base.command),
        sample_time_s: s.sample_time_s.unwrap_or(base.sample_time_s),
        anti_windup: s.anti_windup.unwrap_or(base.anti_windup),
        tracking_time_s: s.tracking_time_s.unwrap_or(base.tracking_time_s),
        derivative_on: s.derivative_on.unwrap_or(base.derivative_on),
        derivative_filter_s: s.derivative_filter_s.unwrap_or(base.derivative_filter_s),
        linear: channel(s.linear, base.linear),
        angular: channel(s.angular, base.angular),
    })
}

/// `setup` as a `[controller]` section, the form docs/controller-section.md documents.
pub fn render(setup: &ControllerSetup) -> String {
    let f = |v: f32| {
        if v == f32::INFINITY {
            "inf".to_string()
        } else if v == f32::NEG_INFINITY {
            "-inf".to_string()
        } else {
            format!("{v:?}")
        }
    };
    let anti_windup = match setup.anti_windup {
        AntiWindupKind::None => "none",
        AntiWindupKind::Conditional => "conditional",
        AntiWindupKind::BackCalculation => "back-calculation",
    };
    let derivative_on = match setup.derivative_on {
        DerivativeSource::Measurement => "measurement",
        DerivativeSource::Error => "error",
    };
    let mut out = format!(
        "[controller]\ncommand = \"{}\"\nsample_time_s = {}\nanti_windup = \"{anti_windup}\"\n\
         tracking_time_s = {}\nderivative_on = \"{derivative_on}\"\nderivative_filter_s = {}\n",
        setup.command.name(),
        f(setup.sample_time_s),
        f(setup.tracking_time_s),
        f(setup.derivative_filter_s),
    );
    for (name, c) in [("linear", setup.linear), ("angular", setup.angular)] {
        out.push_str(&format!(
            "\n[controller.{name}]\noutput_min = {}\noutput_max = {}\nrate_limit = {}\n",
            f(c.output_min),
            f(c.output_max),
            f(c.rate_limit)
        ));
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_rendered_section_reads_back_as_the_same_setup() {
        let setup = ControllerSetup::identified(CommandForm::Velocity, 0.75, 1.5);
        let text = render(&setup);
        let (params, controller) = split(&format!("[linear]\ngain = 1.0\n\n{text}"));
        assert!(!params.contains("command"));
        assert!(params.contains("gain = 1.0"));
        let back = read(&controller, ControllerSetup::TEXTBOOK, Path::new("x.toml")).unwrap();
        assert_eq!(back, setup);
    }

    #[test]
    fn an_absent_key_keeps_the_presets_value_and_an_unknown_one_is_named() {
        let (_, c) = split("[controller]\ncommand = \"velocity\"\n");
        let s = read(&c, ControllerSetup::TEXTBOOK, Path::new("x.toml")).unwrap();
        assert_eq!(s.command, CommandForm::Velocity);
        assert_eq!(s.linear, ControllerSetup::TEXTBOOK.linear);
        let (_, c) = split("# a comment\n[controller]\nlimits = 3\n");
        let e = read(&c, ControllerSetup::TEXTBOOK, Path::new("x.toml")).unwrap_err();
        assert!(
            e.message.contains("limits") && e.message.contains("line 3"),
            "{}",
            e.message
        );
    }
}
