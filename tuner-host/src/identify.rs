//! `tuner-host identify`: from a log of a robot to a plant model the tuner tunes against
//! (SPEC §7).
//!
//! - [`log`]: the log on the 50 Hz grid, read by [`csv_log`] or [`mcap_log`] (ROS 2 bags,
//!   messages in [`messages`]) and put on the grid by [`resample`];
//! - [`linear_model`], [`linear_fit`]: the `fopdt`/`sopdt` channel models, ARX start and
//!   output-error refinement; [`husky_fit`]: the `husky` grey box;
//! - [`closed_loop`]: `--closed-loop`'s first stage (setpoint to command);
//! - [`solve`]: Levenberg–Marquardt, Nelder–Mead and a small linear solve;
//! - [`timeline`]: the log at its own times, cut at its gaps; [`gates`]: the refusals and
//!   warnings; [`controller_section`]: the `[controller]` section written;
//!   [`routes_out`]: the routes file `--routes-out` writes;
//! - this module: [`identify`], the held-out `fit_percent`, the printed lines and the
//!   `PLANT.toml` text.

pub mod closed_loop;
pub mod controller_section;
pub mod csv_log;
pub mod gates;
pub mod husky_fit;
pub mod linear_fit;
pub mod linear_model;
pub mod log;
pub mod mcap_log;
pub mod messages;
pub mod resample;
pub mod routes_out;
pub mod solve;
mod structures;
pub mod timeline;

use linear_model::LinearModel;
use log::{Log, SAMPLE_TIME_S};
use pid_nostd::Twist;
use plant_model::{AnyPlant, Plant};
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

/// How [`identify_with`] identifies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The model structure.
    pub model: ModelKind,
    /// Fraction of the log held out at its end.
    pub validation: f64,
    /// The held-out `fit_percent` under which a channel is refused.
    pub min_fit: f64,
}

/// What [`identify`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The model structure.
    pub model: ModelKind,
    /// The identified plant, as the preset `model.name()` with the parameters of
    /// [`Identification::toml`].
    pub plant: AnyPlant,
    /// The linear models per channel in f64 (`fopdt`/`sopdt` only), with the log's input
    /// offset (which the presets do not hold).
    pub channels: Option<Twist<LinearModel>>,
    /// One standard deviation of each parameter of [`Identification::channels`].
    pub std: Option<Twist<LinearModel>>,
    /// The measurement noise's std, from the residual, per channel.
    pub noise_std: Twist<f64>,
    /// `fit_percent` of the model's simulation on the held-out part, per channel.
    pub fit_percent: Twist<f64>,
    /// First held-out sample.
    pub split: usize,
    /// The model's simulated output over the whole log on the grid (for the plot).
    pub simulated: Vec<Twist<f32>>,
    /// The `PLANT.toml` text that `--plant <model> --plant-config` reads back.
    pub toml: String,
    /// What a user should doubt, each one line (printed as `warning: ...`).
    pub warnings: Vec<String>,
    /// Why the result should not be used, each one line: `identify` exits 1 and writes
    /// nothing unless `--force`.
    pub refusals: Vec<String>,
    /// The median spacing of the measurements, s.
    pub period_s: f64,
    /// The stretches without gaps the log was fit as.
    pub segments: usize,
}

/// Fits `model` to the first `1 − validation` of `log` and scores it on the rest, with
/// the default `--min-fit`.
///
/// # Errors
/// As [`identify_with`].
pub fn identify(
    log: &Log,
    model: ModelKind,
    validation: f64,
) -> Result<Identification, IdentifyError> {
    identify_with(
        log,
        &Options {
            model,
            validation,
            min_fit: gates::DEFAULT_MIN_FIT,
        },
    )
}

/// Fits `options.model` to the first `1 − validation` of `log` and scores it on the
/// rest; what makes the result untrustworthy is in `refusals`, what makes it doubtful in
/// `warnings`.
///
/// # Errors
/// `validation` outside `(0, 1)`, a part of the log without any command change, a
/// held-out measurement that does not vary, or parameters the preset refuses.
pub fn identify_with(log: &Log, options: &Options) -> Result<Identification, IdentifyError> {
    let validation = options.validation;
    if !(validation > 0.0 && validation < 1.0) {
        return Err(IdentifyError::new(format!(
            "--validation {validation}: must be between 0 and 1 (exclusive)"
        )));
    }
    let split = log.split(validation);
    log.check_parts(split, validation)?;
    let line = timeline::timeline(&log.raw);
    let mut found = match options.model {
        ModelKind::Fopdt | ModelKind::Sopdt => {
            structures::linear(log, &line, split, options.model)?
        }
        ModelKind::Husky => structures::husky(log, &line, split)?,
    };
    for (name, fit) in [
        ("linear", found.fit_percent.linear),
        ("angular", found.fit_percent.angular),
    ] {
        if fit < options.min_fit {
            found.refusals.push(format!(
                "channel={name}: fit_percent {fit:.2} on the held-out part is below --min-fit {}: the model does not reproduce the log",
                options.min_fit
            ));
        }
    }
    found.warnings.extend(timing_warnings(&line));
    Ok(Identification {
        model: options.model,
        plant: found.plant,
        channels: found.channels,
        std: found.std,
        noise_std: found.noise_std,
        fit_percent: found.fit_percent,
        split,
        simulated: found.simulated,
        toml: found.toml,
        warnings: found.warnings,
        refusals: found.refusals,
        period_s: line.period_s,
        segments: line.segments.linear.len(),
    })
}

/// Gaps (fit as separate segments) and a log slower than the controller.
fn timing_warnings(line: &timeline::Timeline) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(&(from, to)) = line.gaps.first() {
        out.push(format!(
            "{} gap(s) in the log (rows missing, the first from t = {from} to {to} s): fit as {} separate segments, each from its own level, not interpolated across",
            line.gaps.len(),
            line.segments.linear.len()
        ));
    }
    if line.period_s > 1.05 * SAMPLE_TIME_S {
        out.push(format!(
            "the measurements are {:.1} ms apart ({:.1} Hz), slower than the controller's {:.0} Hz: resampling cannot invent what was not measured; log at {:.0} Hz or faster",
            1e3 * line.period_s,
            1.0 / line.period_s,
            1.0 / SAMPLE_TIME_S,
            1.0 / SAMPLE_TIME_S
        ));
    }
    out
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

/// The lines `identify` prints after `plant=... config=...`: the ±2σ intervals and the
/// noise per channel (`fopdt`/`sopdt`), then the measurement rate seen.
pub fn details(id: &Identification) -> String {
    let mut out = String::new();
    if let (Some(fit), Some(std)) = (&id.channels, &id.std) {
        for (name, m, s, n) in [
            ("linear", &fit.linear, &std.linear, id.noise_std.linear),
            ("angular", &fit.angular, &std.angular, id.noise_std.angular),
        ] {
            let _ = write!(
                out,
                "interval channel={name} gain_2sigma={:.6} time_constant_s_2sigma={:.6}",
                2.0 * s.gain,
                2.0 * s.time_constant_s
            );
            if id.model == ModelKind::Sopdt {
                let _ = write!(
                    out,
                    " time_constant2_s_2sigma={:.6}",
                    2.0 * s.time_constant2_s
                );
            }
            let _ = writeln!(
                out,
                " dead_time_s_2sigma={:.6} noise_std={n:.6} input_offset={:.6}",
                2.0 * s.dead_time_samples * SAMPLE_TIME_S,
                m.input_offset
            );
        }
    }
    let rate = if id.period_s > 0.0 {
        1.0 / id.period_s
    } else {
        0.0
    };
    let _ = writeln!(
        out,
        "log measurement_period_s={:.6} rate_hz={rate:.2} segments={}",
        id.period_s, id.segments
    );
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
