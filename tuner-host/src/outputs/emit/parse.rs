//! Reading a gains file back, strictly.

use super::file::{GainsFile, ParseError, Provenance};
use super::render::{
    literal, render, type_name, HEADER, I16F16_PATH, PLANT_PARAMS_OPEN, ROUTES_OPEN,
};
use crate::evaluation::ScalarKind;
use crate::genome::Fitness;
use pid_nostd::fixed::types::I16F16;
use pid_nostd::{AntiWindup, DerivativeOn, DualPidConfig, Gains, PidConfig};

pub(super) fn bad(msg: impl Into<String>) -> ParseError {
    ParseError(msg.into())
}

/// The value after `prefix` on the line that starts with it.
pub(super) fn after<'a>(text: &'a str, prefix: &str) -> Result<&'a str, ParseError> {
    text.lines()
        .find_map(|l| l.strip_prefix(prefix))
        .ok_or_else(|| bad(format!("no line starting with `{prefix}`")))
}

pub(super) fn number<T: std::str::FromStr>(s: &str, what: &str) -> Result<T, ParseError> {
    s.trim()
        .parse()
        .map_err(|_| bad(format!("{what}: `{}` is not a number", s.trim())))
}

/// A literal of the file's type, as the `f32` it stands for.
fn value(kind: ScalarKind, s: &str, what: &str) -> Result<f32, ParseError> {
    match kind {
        ScalarKind::F32 => number(s, what),
        ScalarKind::I16f16 => {
            let bits = s
                .trim()
                .strip_prefix(I16F16_PATH)
                .and_then(|r| r.strip_prefix("::from_bits("))
                .and_then(|r| r.strip_suffix(')'))
                .ok_or_else(|| {
                    bad(format!(
                        "{what}: expected `{I16F16_PATH}::from_bits(<i32>)`, found `{}`",
                        s.trim()
                    ))
                })?;
            // Exact: a value rounded from an f32 has at most 24 significant bits. Any other
            // is caught by the byte comparison with the rendered file.
            Ok(I16F16::from_bits(number(bits, what)?).to_num::<f32>())
        }
    }
}

/// `linear=<v> angular=<v>`
fn fitness_line(s: &str, what: &str) -> Result<Fitness, ParseError> {
    let (l, a) = s
        .strip_prefix("linear=")
        .and_then(|r| r.split_once(" angular="))
        .ok_or_else(|| bad(format!("{what}: expected `linear=<v> angular=<v>`")))?;
    Ok(Fitness {
        linear: number(l, what)?,
        angular: number(a, what)?,
    })
}

fn gains_of(kind: ScalarKind, s: &str, what: &str) -> Result<Gains<f32>, ParseError> {
    let inner = s
        .strip_prefix("::pid_nostd::Gains::new(")
        .and_then(|r| r.strip_suffix(");"))
        .ok_or_else(|| {
            bad(format!(
                "{what}: expected `::pid_nostd::Gains::new(kp, ki, kd);`"
            ))
        })?;
    let mut parts = inner.split(',');
    let mut next = |name: &str| -> Result<f32, ParseError> {
        value(
            kind,
            parts
                .next()
                .ok_or_else(|| bad(format!("{what}: no {name}")))?,
            what,
        )
    };
    Ok(Gains::new(next("kp")?, next("ki")?, next("kd")?))
}

/// The `field: value` lines of the `name` block of `CONFIG`; `sample_time_s` is the value
/// of `SAMPLE_TIME_S` when the literal is that value in the file's type.
fn pid_block(
    text: &str,
    kind: ScalarKind,
    name: &str,
    gains: Gains<f32>,
    sample_time_s: f32,
) -> Result<PidConfig<f32>, ParseError> {
    let open = format!("    {name}: ::pid_nostd::PidConfig {{");
    let mut lines = text.lines().skip_while(|l| *l != open);
    if lines.next().is_none() {
        return Err(bad(format!("no `{name}` block in CONFIG")));
    }
    let mut c = PidConfig::new(gains, 0.0, 0.0, 0.0);
    for line in lines.take_while(|l| *l != "    },") {
        let (field, value) = line
            .trim()
            .strip_suffix(',')
            .and_then(|l| l.split_once(": "))
            .ok_or_else(|| bad(format!("CONFIG.{name}: unreadable line `{}`", line.trim())))?;
        let what = format!("CONFIG.{name}.{field}");
        let number = |s: &str, what: &str| self::value(kind, s, what);
        match field {
            "gains" => {}
            "sample_time_s" => {
                c.sample_time_s = if value == literal(kind, sample_time_s) {
                    sample_time_s
                } else {
                    number(value, &what)?
                }
            }
            "output_min" => c.output_min = number(value, &what)?,
            "output_max" => c.output_max = number(value, &what)?,
            "integral_min" => c.integral_min = number(value, &what)?,
            "integral_max" => c.integral_max = number(value, &what)?,
            "derivative_filter_s" => c.derivative_filter_s = number(value, &what)?,
            "setpoint_weight" => c.setpoint_weight = number(value, &what)?,
            "feed_forward" => c.feed_forward = number(value, &what)?,
            "derivative_on" => {
                c.derivative_on = match value {
                    "::pid_nostd::DerivativeOn::Measurement" => DerivativeOn::Measurement,
                    "::pid_nostd::DerivativeOn::Error" => DerivativeOn::Error,
                    other => return Err(bad(format!("{what}: unknown `{other}`"))),
                }
            }
            "anti_windup" => {
                c.anti_windup = match value {
                    "::pid_nostd::AntiWindup::None" => AntiWindup::None,
                    "::pid_nostd::AntiWindup::Conditional" => AntiWindup::Conditional,
                    other => {
                        let tt = other
                            .strip_prefix(
                                "::pid_nostd::AntiWindup::BackCalculation { tracking_time_s: ",
                            )
                            .and_then(|r| r.strip_suffix(" }"))
                            .ok_or_else(|| bad(format!("{what}: unknown `{other}`")))?;
                        AntiWindup::BackCalculation {
                            tracking_time_s: number(tt, &what)?,
                        }
                    }
                }
            }
            "output_rate_limit" => {
                c.output_rate_limit = match value {
                    "::core::option::Option::None" => None,
                    other => Some(number(
                        other
                            .strip_prefix("::core::option::Option::Some(")
                            .and_then(|r| r.strip_suffix(')'))
                            .ok_or_else(|| bad(format!("{what}: unknown `{other}`")))?,
                        &what,
                    )?),
                }
            }
            other => return Err(bad(format!("CONFIG.{name}: unknown field `{other}`"))),
        }
    }
    Ok(c)
}

/// The values of the header's comment lines that start with `prefix`, in order (the header
/// ends at the first line that is not a `//` comment).
pub(super) fn header_lines(text: &str, prefix: &str) -> Vec<String> {
    text.lines()
        .take_while(|l| l.starts_with("//"))
        .filter_map(|l| l.strip_prefix(prefix))
        .map(str::to_string)
        .collect()
}

/// The header's `// margins ...`, `// saturation ...` and `// verdict: ...` lines, without
/// the `// `.
pub(super) fn robustness_lines(text: &str) -> Vec<String> {
    header_lines(text, "// ")
        .into_iter()
        .filter(|l| {
            l.starts_with("margins channel=")
                || l.starts_with("saturation channel=")
                || l.starts_with("verdict: ")
        })
        .collect()
}

/// What the comment header (`render::comment_header`) says: provenance, AE train, AE
/// test (the warning and note lines are [`header_lines`]). The byte comparison with the
/// rendered file checks the rest.
pub(super) fn comment_header(text: &str) -> Result<(Provenance, Fitness, Fitness), ParseError> {
    if !text.starts_with(HEADER) {
        return Err(bad(format!(
            "not a gains file emitted by tuner-host (it must start with `{HEADER}`)"
        )));
    }
    let provenance = Provenance {
        command: after(text, "// command: ")?.to_string(),
        experiment: number(after(text, "// experiment: ")?, "experiment")?,
        algorithm: after(text, "// algorithm: ")?.to_string(),
        seed: number(after(text, "// seed: ")?, "seed")?,
        generations: number(after(text, "// generations: ")?, "generations")?,
        population: number(after(text, "// population: ")?, "population")?,
    };
    let ae_train = fitness_line(after(text, "// AE train: ")?, "AE train")?;
    let ae_test = fitness_line(after(text, "// AE test: ")?, "AE test")?;
    Ok((provenance, ae_train, ae_test))
}

/// The live AE lines of a live-tuned file (`// AE train live:`, `// AE test live:`).
pub(super) fn live_lines(text: &str) -> Result<Option<(Fitness, Fitness)>, ParseError> {
    let line = |prefix: &str| text.lines().find_map(|l| l.strip_prefix(prefix));
    match (line("// AE train live: "), line("// AE test live: ")) {
        (None, None) => Ok(None),
        (Some(train), Some(test)) => Ok(Some((
            fitness_line(train, "AE train live")?,
            fitness_line(test, "AE test live")?,
        ))),
        _ => Err(bad("one live AE line without the other")),
    }
}

/// Each robot's live AE lines (`// AE train live robot=<ns>: ...` then `// AE test live
/// robot=<ns>: ...`, robot by robot), as [`super::GainsFile::ae_live_robots`].
pub(super) fn live_robot_lines(text: &str) -> Result<Vec<(String, Fitness, Fitness)>, ParseError> {
    let mut out = Vec::new();
    let mut train: Option<(String, Fitness)> = None;
    for l in text.lines() {
        let Some(rest) = l.strip_prefix("// AE ") else {
            continue;
        };
        let (route, rest) = match (
            rest.strip_prefix("train live robot="),
            rest.strip_prefix("test live robot="),
        ) {
            (Some(r), _) => ("train", r),
            (None, Some(r)) => ("test", r),
            (None, None) => continue,
        };
        let Some((robot, values)) = rest.split_once(": ") else {
            return Err(bad(format!("a robot's live AE line without `: `: {l:?}")));
        };
        let ae = fitness_line(values, "AE live robot")?;
        match (route, train.take()) {
            ("train", None) => train = Some((robot.to_string(), ae)),
            ("test", Some((name, t))) if name == robot => out.push((name, t, ae)),
            _ => {
                return Err(bad(format!(
                    "robot {robot}: its train and test live AE lines must come in pairs"
                )))
            }
        }
    }
    if let Some((name, _)) = train {
        return Err(bad(format!(
            "robot {name}: its train and test live AE lines must come in pairs"
        )));
    }
    Ok(out)
}

/// `Ok(file)` when `again`, the file rendered from what was read, is `text` byte for byte.
pub(super) fn exactly(text: &str, again: &str, file: GainsFile) -> Result<GainsFile, ParseError> {
    if again != text {
        // Lines as the file holds them, each with its end (`\n`, `\r\n` or none), so a
        // change of line endings or of the last newline is found on the line it is on.
        let (ours, theirs) = (again.split_inclusive('\n'), text.split_inclusive('\n'));
        let line = ours
            .clone()
            .zip(theirs.clone())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| ours.count().min(theirs.count()))
            + 1;
        let what = if again.lines().eq(text.lines()) {
            ": its line end; tuner-host ends every line with one `\\n`"
        } else {
            ""
        };
        return Err(bad(format!(
            "not exactly what tuner-host emits (first difference at line {line}{what}); regenerate it"
        )));
    }
    Ok(file)
}

/// The words of `PLANT_PARAMS` (empty when the file has none): the block from the line
/// `open` to the line `close`, one word a line, `<lead><hex>` then a comma (the comment
/// after it is checked by the byte comparison with the rendered file).
pub(super) fn plant_params(
    text: &str,
    open: &str,
    lead: &str,
    close: &str,
) -> Result<Vec<u32>, ParseError> {
    let mut lines = text.lines().skip_while(|l| *l != open);
    if lines.next().is_none() {
        return Ok(Vec::new());
    }
    let mut words = Vec::new();
    for line in lines.by_ref() {
        if line == close {
            return Ok(words);
        }
        let hex = line
            .strip_prefix(lead)
            .and_then(|r| r.split_once(','))
            .and_then(|(w, _)| w.strip_prefix("0x"))
            .ok_or_else(|| bad(format!("PLANT_PARAMS: unreadable line `{}`", line.trim())))?;
        let hex = hex.strip_suffix('u').unwrap_or(hex);
        words.push(u32::from_str_radix(hex, 16).map_err(|_| {
            bad(format!(
                "PLANT_PARAMS: `{hex}` is not a 32-bit hexadecimal word"
            ))
        })?);
    }
    Err(bad("PLANT_PARAMS: no closing line"))
}

/// Reads a file that [`render`] wrote.
///
/// # Errors
/// A one-line reason when `text` is anything else (including a hand-edited gains file).
pub fn parse(text: &str) -> Result<GainsFile, ParseError> {
    let (provenance, ae_train, ae_test) = comment_header(text)?;
    let plant = after(text, "pub const PLANT: &str = ")?
        .strip_prefix('"')
        .and_then(|r| r.strip_suffix("\";"))
        .ok_or_else(|| bad("PLANT: expected a string literal"))?
        .to_string();
    let config_type = after(text, "pub const CONFIG: ::pid_nostd::DualPidConfig<")?;
    let kind = [ScalarKind::F32, ScalarKind::I16f16]
        .into_iter()
        .find(|k| config_type.starts_with(&format!("{}> = ", type_name(*k))))
        .ok_or_else(|| bad("CONFIG: expected `DualPidConfig<f32>` or `DualPidConfig<I16F16>`"))?;
    let ty = type_name(kind);
    let sample_time_s = number(
        after(text, "pub const SAMPLE_TIME_S: f32 = ")?
            .strip_suffix(';')
            .ok_or_else(|| bad("SAMPLE_TIME_S: expected `<f32>;`"))?,
        "SAMPLE_TIME_S",
    )?;
    let linear = gains_of(
        kind,
        after(
            text,
            &format!("pub const LINEAR: ::pid_nostd::Gains<{ty}> = "),
        )?,
        "LINEAR",
    )?;
    let angular = gains_of(
        kind,
        after(
            text,
            &format!("pub const ANGULAR: ::pid_nostd::Gains<{ty}> = "),
        )?,
        "ANGULAR",
    )?;
    let file = GainsFile {
        provenance,
        plant_params: plant_params(text, PLANT_PARAMS_OPEN, "    ", "];")?,
        routes: plant_params(text, ROUTES_OPEN, "    ", "];")?,
        plant,
        scalar: kind,
        ae_train,
        ae_test,
        config: DualPidConfig {
            linear: pid_block(text, kind, "linear", linear, sample_time_s)?,
            angular: pid_block(text, kind, "angular", angular, sample_time_s)?,
        },
        ae_live: live_lines(text)?,
        ae_live_robots: live_robot_lines(text)?,
        warnings: header_lines(text, "// warning: "),
        notes: header_lines(text, "// note: "),
        robustness: robustness_lines(text),
    };
    exactly(text, &render(&file), file)
}
