//! `tuner-host plant show <preset>`: a preset's default parameters as the TOML file
//! `--plant-config` reads, each key with a comment giving its unit and where its default
//! comes from. The values come from plant-model's own defaults (serialized, not copied),
//! and every key must have a comment here: a parameter added to plant-model without one
//! is an error, not a silently undocumented key.

use super::plants::{FopdtConfig, PlantName, SopdtConfig};
use plant_model::{HuskyParams, MorseLikeParams, MAX_EXTRA_DELAY_SAMPLES};
use std::fmt::Write as _;
use toml::{Table, Value};

/// A key of a parameter file and its comment (unit, range, source).
type Key = (&'static str, &'static str);

const HUSKY: &[Key] = &[
    ("mass_kg", "Total mass, kg (> 0). Husky URDF: body 46.034 kg plus four wheels of 2.637 kg."),
    ("yaw_inertia_kg_m2", "Yaw moment of inertia about the vertical axis, kg·m² (> 0). Husky URDF: base izz."),
    ("wheel_radius_m", "Wheel radius, m (> 0). Husky URDF."),
    ("track_m", "Effective track of the skid-steer kinematics, m (> 0). Husky A200 user manual."),
    ("wheelbase_m", "Front-to-rear axle distance, m (>= 0); sets the turning resistance. Husky URDF."),
    ("battery_voltage_v", "Battery voltage at effort 1, V (> 0). Husky A200 user manual: a 24 V system."),
    ("gear_ratio", "Motor revolutions per wheel revolution (> 0). Assumed: no public figure."),
    ("torque_constant_nm_per_a", "Motor torque constant, N·m/A, equal to the back-EMF constant in V·s/rad (> 0). Calibrated: full forward effort settles at 1.0 m/s (husky_control's top speed)."),
    ("winding_resistance_ohm", "Winding, driver and wiring resistance of one side's motor, ohm (> 0). Assumed: no public figure."),
    ("rolling_resistance_coeff", "Rolling-resistance coefficient, force per weight (>= 0). Assumed: no public figure."),
    ("drivetrain_friction_nm", "Coulomb friction torque of one side's motor and gearbox at the motor shaft, N·m (>= 0). Assumed: no public figure."),
    ("lateral_friction_coeff", "Sliding lateral friction coefficient of the tyres (>= 0). Calibrated: full differential effort spins at 2.0 rad/s (husky_control's top yaw rate)."),
    ("lateral_slip_angle_ref_rad", "Reference slip angle of the lateral friction law, rad (in (0, pi/2)). Chosen: 45 degrees (no public tyre data)."),
    ("encoder_counts_per_m", "Encoder resolution, counts per metre of wheel travel (> 0). Assumed: no public figure."),
    ("extra_delay_samples", "Measurement delay beyond the one sample every Husky measurement has, samples of 0.02 s (integer, 0 to MAX)."),
    ("substeps", "Integration steps per 50 Hz sample (integer >= 1; 20 is 1 kHz). Model setting."),
];

const MORSE_LIKE: &[Key] = &[
    ("lag_time_constant_s", "Time constant of the first-order lag from command to velocity, s (>= 0; 0 is none). One MORSE frame."),
    ("extra_delay_samples", "Samples between the accumulated command and the velocity target beyond MORSE's own frame (integer, 0 to 63). Calibrated: puts the paper's experiment 2 on its AE train."),
    ("max_linear_accel_m_s2", "Largest change of linear velocity, m/s² (> 0; inf is no limit). husky_control/config/control.yaml."),
    ("max_angular_accel_rad_s2", "Largest change of yaw rate, rad/s² (> 0; inf is no limit). husky_control/config/control.yaml."),
];

const NOISE: &[Key] = &[
    (
        "linear_std",
        "Standard deviation of the noise on the measured linear velocity, m/s (>= 0; 0 is off).",
    ),
    (
        "angular_std",
        "Standard deviation of the noise on the measured angular velocity, rad/s (>= 0; 0 is off).",
    ),
    (
        "seed",
        "Seed of the noise stream (integer); every episode restarts the stream from it.",
    ),
];

/// The noise keys of `fopdt` and `sopdt`, whose output is whatever the robot measures.
const NOISE_LINEAR: &[Key] = &[
    (
        "linear_std",
        "Standard deviation of the noise on the linear channel's measurement, its unit (m/s for a velocity; >= 0; 0 is off).",
    ),
    (
        "angular_std",
        "Standard deviation of the noise on the angular channel's measurement, its unit (rad/s for a yaw rate; >= 0; 0 is off).",
    ),
    (
        "seed",
        "Seed of the noise stream (integer); every episode restarts the stream from it.",
    ),
];

const FOPDT: &[Key] = &[
    ("gain", "Static gain K, output unit per command unit (finite; may be negative or 0). Textbook default."),
    ("time_constant_s", "Time constant, s (> 0). Textbook default."),
    ("dead_time_s", "Dead time, s: 0 to 63 samples of 0.02 s (1.26 s), fractions of a sample included (exact for the held command). Textbook default (two samples)."),
];

const SOPDT: &[Key] = &[
    ("gain", "Static gain K, output unit per command unit (finite; may be negative or 0). Textbook default."),
    ("time_constant_s", "First time constant, s (> 0). The fopdt default."),
    ("time_constant2_s", "Second time constant, s (>= 0; 0 makes the channel first order). Default: a faster lag, an actuator's or a filter's."),
    ("dead_time_s", "Dead time, s: 0 to 63 samples of 0.02 s (1.26 s), fractions of a sample included (exact for the held command). Textbook default (two samples)."),
];

/// A value as TOML, floats in their shortest round-trip `f32` form (every parameter is an
/// `f32`, so this is the exact value).
fn literal(value: &Value) -> Result<String, String> {
    Ok(match value {
        Value::Float(f) => {
            let single = *f as f32;
            if f.is_infinite() {
                if *f > 0.0 { "inf" } else { "-inf" }.to_string()
            } else if f64::from(single) == *f {
                format!("{single:?}")
            } else {
                format!("{f:?}")
            }
        }
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => format!("{s:?}"),
        other => return Err(format!("unexpected value {other:?}")),
    })
}

/// The keys of `table` in the order of `keys`, each after its comment; an error for a key
/// of `table` that `keys` does not document.
fn write_keys(
    out: &mut String,
    table: &Table,
    keys: &[Key],
    nested: &[&str],
) -> Result<(), String> {
    if let Some(extra) = table
        .keys()
        .find(|k| !keys.iter().any(|(name, _)| name == k) && !nested.contains(&k.as_str()))
    {
        return Err(format!(
            "parameter `{extra}` has no comment in plant_file.rs"
        ));
    }
    for (name, doc) in keys {
        let value = table
            .get(*name)
            .ok_or_else(|| format!("parameter `{name}` is not in the preset's parameters"))?;
        let doc = doc.replace("MAX", &MAX_EXTRA_DELAY_SAMPLES.to_string());
        let _ = writeln!(out, "# {doc}\n{name} = {}\n", literal(value)?);
    }
    Ok(())
}

fn table_of(value: Value, what: &str) -> Result<Table, String> {
    match value {
        Value::Table(t) => Ok(t),
        _ => Err(format!("{what} did not serialize to a table")),
    }
}

fn sub_table(table: &Table, name: &str) -> Result<Table, String> {
    table
        .get(name)
        .cloned()
        .ok_or_else(|| format!("no `{name}` table"))
        .and_then(|v| table_of(v, name))
}

/// The default parameters of `preset` as a commented TOML file.
///
/// # Errors
/// A parameter without a comment here, or one that does not serialize (a bug, not input).
pub fn default_toml(preset: PlantName) -> Result<String, String> {
    let name = preset.name();
    let mut out = format!(
        "# The `{name}` preset's default parameters, written by `tuner-host plant show {name}`.\n\
         # Edit and pass as `--plant {name} --plant-config FILE.toml`; a key left out keeps the\n\
         # default shown here, an unknown key is an error.\n\n"
    );
    let serialize = |v: Result<Value, toml::ser::Error>| {
        v.map_err(|e| e.to_string()).and_then(|v| table_of(v, name))
    };
    match preset {
        PlantName::Husky | PlantName::MorseLike => {
            let (table, keys) = if preset == PlantName::Husky {
                (serialize(Value::try_from(HuskyParams::default()))?, HUSKY)
            } else {
                (
                    serialize(Value::try_from(MorseLikeParams::default()))?,
                    MORSE_LIKE,
                )
            };
            write_keys(&mut out, &table, keys, &["noise"])?;
            out.push_str("# Additive white Gaussian noise on the measured velocities (off by default).\n[noise]\n");
            write_keys(&mut out, &sub_table(&table, "noise")?, NOISE, &[])?;
        }
        PlantName::Fopdt | PlantName::Sopdt => {
            let (table, keys, order) = if preset == PlantName::Fopdt {
                (
                    serialize(Value::try_from(FopdtConfig::default()))?,
                    FOPDT,
                    "first order plus dead time",
                )
            } else {
                (
                    serialize(Value::try_from(SopdtConfig::default()))?,
                    SOPDT,
                    "two lags plus dead time",
                )
            };
            write_keys(&mut out, &table, &[], &["linear", "angular", "noise"])?;
            for (channel, what) in [
                ("linear", "command to linear velocity"),
                ("angular", "command to angular velocity"),
            ] {
                let _ = writeln!(
                    out,
                    "# The {channel} channel's {order}, {what}.\n[{channel}]"
                );
                write_keys(&mut out, &sub_table(&table, channel)?, keys, &[])?;
            }
            out.push_str("# Additive white Gaussian noise on the measurement, in its units (off by default;\n# `identify` writes the residual's).\n[noise]\n");
            write_keys(&mut out, &sub_table(&table, "noise")?, NOISE_LINEAR, &[])?;
        }
    }
    let setup = plant_model::ControllerSetup::preset(name)
        .ok_or_else(|| format!("no controller setup for `{name}`"))?;
    out.push_str(&commented_controller(&setup));
    Ok(out.trim_end().to_string() + "\n")
}

/// Each key of the `[controller]` section and its comment (docs/controller-section.md).
const CONTROLLER_KEYS: [Key; 6] = [
    ("command", "\"effort\": the PID output is the actuator command; \"velocity\": it is added to a velocity command (a ROS robot's cmd_vel)."),
    ("sample_time_s", "Controller period, s: 0.02 (the models run at 50 Hz only)."),
    ("anti_windup", "\"none\" | \"conditional\" | \"back-calculation\"."),
    ("tracking_time_s", "Back-calculation's tracking time, s (0: automatic, sqrt(Ti*Td) or Ti)."),
    ("derivative_on", "\"measurement\" (no kick at a setpoint step) | \"error\"."),
    ("derivative_filter_s", "Low-pass time constant on the D term, s (0 is none)."),
];

/// The keys of a channel's table in the `[controller]` section.
const CHANNEL_KEYS: [Key; 3] = [
    ("output_min", "Lowest command: effort units, or m/s and rad/s in velocity form."),
    ("output_max", "Highest command (>= output_min)."),
    ("rate_limit", "Largest change of the command per second (effort/s, or m/s² and rad/s² in velocity form; inf is none)."),
];

/// `setup` as the `[controller]` section, each key after its comment.
fn commented_controller(setup: &plant_model::ControllerSetup) -> String {
    let text = super::controller_toml::render(setup);
    let docs: Vec<Key> = CONTROLLER_KEYS.into_iter().chain(CHANNEL_KEYS).collect();
    let mut out =
        String::from("\n# How the controller meets the plant (docs/controller-section.md).\n");
    for line in text.lines() {
        let key = line.split(" = ").next().unwrap_or("");
        if let Some((_, doc)) = docs.iter().find(|(name, _)| *name == key) {
            let _ = writeln!(out, "# {doc}");
        } else if line.starts_with("[controller.") {
            let _ = writeln!(
                out,
                "# The {} channel's command range and rate.",
                &line[12..line.len() - 1]
            );
        }
        let _ = writeln!(out, "{line}");
    }
    out
}
