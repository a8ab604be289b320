//! `tuner-host identify`: from a log of a robot to a plant model the tuner tunes against
//! (SPEC §7).
//!
//! - [`log`]: the log on the 50 Hz grid, read by [`csv_log`] or [`mcap_log`] (ROS 2 bags,
//!   messages in [`messages`]) and put on the grid by [`resample`];
//! - [`linear_model`], [`linear_fit`]: the `fopdt`/`sopdt` channel models, ARX start and
//!   output-error refinement; [`husky_fit`]: the `husky` grey box;
//! - [`solve`]: Levenberg–Marquardt, Nelder–Mead and a small linear solve;
//! - this module: [`identify`], the held-out `fit_percent`, the printed lines and the
//!   `PLANT.toml` text.

pub mod controller_section;
pub mod csv_log;
pub mod husky_fit;
pub mod linear_fit;
pub mod linear_model;
pub mod log;
pub mod mcap_log;
pub mod messages;
pub mod resample;
pub mod solve;

use linear_model::LinearModel;
use log::{Log, SAMPLE_TIME_S};
use pid_nostd::Twist;
use plant_model::{AnyPlant, Fopdt, FopdtParams, HuskyParams, Plant, Sopdt, SopdtParams};
use std::fmt::Write as _;
use std::path::Path;

/// A log that cannot be identified, or an identification that failed: one line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IdentifyError {
    /// What is wrong, naming the value (and the file, once known).
    pub message: String,
}

impl IdentifyError {
    /// An error with `message`, on one line: a control character in it (a newline in a
    /// quoted CSV header field, say, which the message quotes) is written escaped (`\n`).
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: one_line(message.into()),
        }
    }

    /// The same error, prefixed with the file it is about.
    #[must_use]
    pub fn in_file(self, path: &Path) -> Self {
        Self {
            message: one_line(format!("--log {}: {}", path.display(), self.message)),
        }
    }
}

/// `text` with every control character escaped (`\n`, `\t`, `\u{1b}`), so an error that
/// quotes a log's bytes stays one line (found by the `log_file` fuzz target: a CSV
/// header field holding a newline made "no column `t`" two lines).
pub(crate) fn one_line(text: String) -> String {
    if !text.chars().any(char::is_control) {
        return text;
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

impl std::fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for IdentifyError {}

/// The model structure to fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelKind {
    /// First order plus dead time per channel (the `fopdt` preset).
    Fopdt,
    /// Two lags plus dead time per channel (the `sopdt` preset).
    Sopdt,
    /// The `husky` preset's physics with motor, mass, friction and delay fitted.
    Husky,
}

impl ModelKind {
    /// The name, as on the command line and in the printed lines; also the preset's.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fopdt => "fopdt",
            Self::Sopdt => "sopdt",
            Self::Husky => "husky",
        }
    }
}

/// What [`identify`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The model structure.
    pub model: ModelKind,
    /// The identified plant, as the preset `model.name()` with the parameters of
    /// [`Identification::toml`].
    pub plant: AnyPlant,
    /// The linear models per channel in f64 (`fopdt`/`sopdt` only), input offset 0 as
    /// the presets have.
    pub channels: Option<Twist<LinearModel>>,
    /// `fit_percent` of the plant's simulation on the held-out part, per channel.
    pub fit_percent: Twist<f64>,
    /// First held-out sample.
    pub split: usize,
    /// The plant's simulated output over the whole log (for the plot).
    pub simulated: Vec<Twist<f32>>,
    /// The `PLANT.toml` text that `--plant <model> --plant-config` reads back.
    pub toml: String,
    /// What a user should doubt, each one line (printed as `warning: ...`).
    pub warnings: Vec<String>,
}

/// Fits `model` to the first `1 − validation` of `log` and scores it on the rest.
///
/// # Errors
/// `validation` outside `(0, 1)`, or parameters the preset refuses (a fit that ran off).
pub fn identify(
    log: &Log,
    model: ModelKind,
    validation: f64,
) -> Result<Identification, IdentifyError> {
    if !(validation > 0.0 && validation < 1.0) {
        return Err(IdentifyError::new(format!(
            "--validation {validation}: must be between 0 and 1 (exclusive)"
        )));
    }
    let split = log.split(validation);
    log.check_parts(split, validation)?;
    let refused = |e: plant_model::PlantError| {
        IdentifyError::new(format!(
            "the fitted {} model is not a valid preset: {e}",
            model.name()
        ))
    };
    let mut warnings = Vec::new();
    let (plant, channels, toml) = match model {
        ModelKind::Fopdt | ModelKind::Sopdt => {
            let second = model == ModelKind::Sopdt;
            let found = Twist::new(
                linear_fit::fit_channel(&log.linear, split, second),
                linear_fit::fit_channel(&log.angular, split, second),
            );
            for (name, f, channel) in [
                ("linear", &found.linear, &log.linear),
                ("angular", &found.angular, &log.angular),
            ] {
                if let Some(w) = offset_warning(name, model, f.free_offset, &channel.command) {
                    warnings.push(w);
                }
            }
            let fit = Twist::new(found.linear.model, found.angular.model);
            let (plant, toml) = if second {
                let p = Twist::new(sopdt_params(&fit.linear), sopdt_params(&fit.angular));
                let plant = Sopdt::new(p.linear, p.angular).map_err(refused)?;
                (AnyPlant::Sopdt(plant), pair_toml(&p)?)
            } else {
                let p = Twist::new(fopdt_params(&fit.linear), fopdt_params(&fit.angular));
                let plant = Fopdt::new(p.linear, p.angular).map_err(refused)?;
                (AnyPlant::Fopdt(plant), pair_toml(&p)?)
            };
            (plant, Some(fit), toml)
        }
        ModelKind::Husky => {
            let fit = husky_fit::fit_husky(log, split, &HuskyParams::default());
            let plant = plant_model::Husky::new(fit.params).map_err(refused)?;
            (AnyPlant::Husky(plant), None, to_toml(&fit.params)?)
        }
    };
    warnings.extend(rest_warning(log));
    let mut simulated_plant = plant;
    let simulated = simulate(&mut simulated_plant, log);
    let fit_percent = fit_percent(&simulated, log, split)?;
    Ok(Identification {
        model,
        plant,
        channels,
        fit_percent,
        split,
        simulated,
        toml,
        warnings,
    })
}

fn fopdt_params(m: &LinearModel) -> FopdtParams {
    FopdtParams {
        gain: m.gain as f32,
        time_constant_s: m.time_constant_s as f32,
        dead_time_s: (m.dead_time_samples * SAMPLE_TIME_S) as f32,
    }
}

fn sopdt_params(m: &LinearModel) -> SopdtParams {
    SopdtParams {
        gain: m.gain as f32,
        time_constant_s: m.time_constant_s as f32,
        time_constant2_s: m.time_constant2_s as f32,
        dead_time_s: (m.dead_time_samples * SAMPLE_TIME_S) as f32,
    }
}

/// The presets have no input offset, so the written model is refit without one; a free
/// fit's offset over 2 % of the command range is said (the robot has a bias the preset
/// cannot hold).
fn offset_warning(channel: &str, model: ModelKind, offset: f64, command: &[f64]) -> Option<String> {
    let (lo, hi) = command
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let range = hi - lo;
    (offset.abs() > 0.02 * range).then(|| {
        format!(
            "channel={channel}: a fit with an input offset finds {offset:.4} (the output rests at command {:.4}); the {} preset has none, so the parameters printed and written are refit without it",
            -offset,
            model.name()
        )
    })
}

/// The presets start at rest; a log that starts moving (a first measurement over 2 % of
/// the channel's measured range from 0) is fit with a start-up transient that the robot
/// did not have.
fn rest_warning(log: &Log) -> Vec<String> {
    [("linear", &log.linear), ("angular", &log.angular)]
        .into_iter()
        .filter_map(|(name, c)| {
            let first = c.measured.first().copied().unwrap_or(0.0);
            let range = c.measured.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            (first.abs() > 0.02 * range).then(|| {
                format!(
                    "channel={name}: the log does not start at rest (measured_{name} = {first} at its first sample); the model starts at rest, so its first samples are a transient the robot did not have: start the log at rest"
                )
            })
        })
        .collect()
}

/// `plant` from rest under the log's commands: `out[k]` as the log's `measured[k]`.
pub fn simulate(plant: &mut AnyPlant, log: &Log) -> Vec<Twist<f32>> {
    plant.reset();
    let commands = log.commands_f32();
    let mut out = Vec::with_capacity(commands.len());
    out.push(Twist::new(0.0, 0.0));
    for &u in commands.iter().take(commands.len().saturating_sub(1)) {
        out.push(plant.step(u));
    }
    out
}

/// MATLAB `compare`'s NRMSE fit, `100·(1 − ‖y − ŷ‖/‖y − ȳ‖)`, over samples `split..`.
///
/// # Errors
/// A held-out measurement that is constant (the fit is undefined: 0/0 or −∞), or a
/// simulation that is not finite.
pub fn fit_percent(
    simulated: &[Twist<f32>],
    log: &Log,
    split: usize,
) -> Result<Twist<f64>, IdentifyError> {
    let one = |name: &str, measured: &[f64], pick: fn(&Twist<f32>) -> f32| {
        let held_out: Vec<(f64, f64)> = measured
            .iter()
            .zip(simulated)
            .skip(split)
            .map(|(&y, s)| (y, f64::from(pick(s))))
            .collect();
        let n = held_out.len().max(1) as f64;
        let mean = held_out.iter().map(|(y, _)| y).sum::<f64>() / n;
        let error: f64 = held_out.iter().map(|(y, s)| (y - s).powi(2)).sum();
        let spread: f64 = held_out.iter().map(|(y, _)| (y - mean).powi(2)).sum();
        if spread.is_nan() || spread <= 0.0 {
            return Err(IdentifyError::new(format!(
                "measured_{name} is {mean} throughout the held-out part: fit_percent (normalised by its variation) is undefined; hold out a part where the robot moves (--validation)"
            )));
        }
        let fit = 100.0 * (1.0 - (error / spread).sqrt());
        if fit.is_finite() {
            Ok(fit)
        } else {
            Err(IdentifyError::new(format!(
                "the fitted model's simulation of the {name} channel is not finite"
            )))
        }
    };
    Ok(Twist::new(
        one("linear", &log.linear.measured, |s| s.linear)?,
        one("angular", &log.angular.measured, |s| s.angular)?,
    ))
}

/// The lines `identify` prints before the `plant=... config=...` line.
pub fn lines(id: &Identification) -> String {
    let mut out = String::new();
    let fit = [id.fit_percent.linear, id.fit_percent.angular];
    match id.plant {
        AnyPlant::Fopdt(p) => {
            let params = p.params();
            for ((name, c), f) in [("linear", params.linear), ("angular", params.angular)]
                .into_iter()
                .zip(fit)
            {
                let _ = writeln!(
                    out,
                    "channel={name} model=fopdt gain={} time_constant_s={} dead_time_s={} fit_percent={f:.2}",
                    c.gain, c.time_constant_s, c.dead_time_s
                );
            }
        }
        AnyPlant::Sopdt(p) => {
            let params = p.params();
            for ((name, c), f) in [("linear", params.linear), ("angular", params.angular)]
                .into_iter()
                .zip(fit)
            {
                let _ = writeln!(
                    out,
                    "channel={name} model=sopdt gain={} time_constant_s={} time_constant2_s={} dead_time_s={} fit_percent={f:.2}",
                    c.gain, c.time_constant_s, c.time_constant2_s, c.dead_time_s
                );
            }
        }
        AnyPlant::Husky(h) => {
            for (name, f) in ["linear", "angular"].into_iter().zip(fit) {
                let _ = writeln!(out, "channel={name} model=husky fit_percent={f:.2}");
            }
            let p = h.params();
            let _ = writeln!(
                out,
                "husky torque_constant_nm_per_a={} mass_kg={} yaw_inertia_kg_m2={} rolling_resistance_coeff={} drivetrain_friction_nm={} lateral_friction_coeff={} extra_delay_samples={}",
                p.torque_constant_nm_per_a,
                p.mass_kg,
                p.yaw_inertia_kg_m2,
                p.rolling_resistance_coeff,
                p.drivetrain_friction_nm,
                p.lateral_friction_coeff,
                p.extra_delay_samples
            );
        }
        AnyPlant::MorseLike(_) => {}
    }
    out
}

#[derive(serde::Serialize)]
struct Pair<'a, P> {
    linear: &'a P,
    angular: &'a P,
}

fn pair_toml<P: serde::Serialize>(p: &Twist<P>) -> Result<String, IdentifyError> {
    to_toml(&Pair {
        linear: &p.linear,
        angular: &p.angular,
    })
}

/// `value` as TOML, every float in the shortest form that reads back as the same `f32`
/// (the parameters are `f32`; serde would widen them to long f64 decimals).
fn to_toml<T: serde::Serialize>(value: &T) -> Result<String, IdentifyError> {
    fn shorten(v: &mut toml::Value) {
        match v {
            toml::Value::Float(f) => {
                let short = format!("{}", *f as f32);
                if let Ok(g) = short.parse::<f64>() {
                    *f = g;
                }
            }
            toml::Value::Table(t) => t.iter_mut().for_each(|(_, v)| shorten(v)),
            toml::Value::Array(a) => a.iter_mut().for_each(shorten),
            _ => {}
        }
    }
    let mut v = toml::Value::try_from(value)
        .map_err(|e| IdentifyError::new(format!("cannot write the parameters as TOML: {e}")))?;
    shorten(&mut v);
    toml::to_string(&v)
        .map_err(|e| IdentifyError::new(format!("cannot write the parameters as TOML: {e}")))
}
