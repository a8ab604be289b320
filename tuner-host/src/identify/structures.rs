//! The two kinds of model structure `identify` fits: `fopdt`/`sopdt` at the log's own
//! times with each channel's gates, and the `husky` grey box on the grid.

use super::linear_model::LinearModel;
use super::log::{Log, SAMPLE_TIME_S};
use super::{
    fit_percent, gates, husky_fit, linear_fit, pair_toml, simulate, timeline, to_toml,
    IdentifyError, ModelKind,
};
use pid_nostd::Twist;
use plant_model::{AnyPlant, Fopdt, FopdtParams, HuskyParams, SensorNoise, Sopdt, SopdtParams};
use std::fmt::Write as _;

/// What one model structure's fit gives [`identify_with`].
pub(super) struct Found {
    pub(super) plant: AnyPlant,
    pub(super) channels: Option<Twist<LinearModel>>,
    pub(super) std: Option<Twist<LinearModel>>,
    pub(super) noise_std: Twist<f64>,
    pub(super) fit_percent: Twist<f64>,
    pub(super) simulated: Vec<Twist<f32>>,
    pub(super) toml: String,
    pub(super) warnings: Vec<String>,
    pub(super) refusals: Vec<String>,
}

/// `fopdt` or `sopdt` on the log at its own times, with the gates of each channel.
pub(super) fn linear(
    log: &Log,
    line: &timeline::Timeline,
    split: usize,
    model: ModelKind,
) -> Result<Found, IdentifyError> {
    let t_split = log.t_s.get(split).copied().unwrap_or(0.0);
    let second = model == ModelKind::Sopdt;
    let segments = &line.segments;
    let fits = Twist::new(
        linear_fit::fit_channel(&log.linear, split, &segments.linear, t_split, second),
        linear_fit::fit_channel(&log.angular, split, &segments.angular, t_split, second),
    );
    let (mut warnings, mut refusals) = (Vec::new(), Vec::new());
    let mut fit_percent = Twist::new(0.0, 0.0);
    let mut simulated = Twist::new(Vec::new(), Vec::new());
    for (linear, name, fit, segs) in [
        (true, "linear", &fits.linear, &segments.linear),
        (false, "angular", &fits.angular, &segments.angular),
    ] {
        let noise = gates::noise_level(fit, segs);
        let percent = linear_fit::held_out_fit(&fit.model, segs, t_split).ok_or_else(|| {
            IdentifyError::new(format!(
                "measured_{name} does not vary in the held-out part: fit_percent (normalised by its variation) is undefined; hold out a part where the robot moves (--validation)"
            ))
        })?;
        refusals.extend(gates::excitation(
            name,
            &gates::changes(segs),
            Some(fit.model.gain),
            noise,
            t_split,
        ));
        refusals.extend(
            fit.at_bound
                .iter()
                .map(|b| format!("channel={name}: {b}: the log does not pin it")),
        );
        refusals.extend(gates::negative_gain(name, fit.model.gain));
        warnings.extend(gates::rest(name, segs, noise));
        warnings.extend(offset_warning(
            name,
            fit.model.input_offset,
            &log.raw_channel(linear),
        ));
        warnings.extend(gates::saturation(name, fit, segs, noise));
        let grid = timeline::grid_series(log, linear);
        let (mut sim, mut scratch) = (Vec::new(), Vec::new());
        fit.model
            .response_from_best_level(&grid, &mut sim, &mut scratch);
        let residual: Vec<f64> = sim.iter().zip(&grid.y).map(|(s, y)| y - s).collect();
        let command = if linear {
            &log.linear.command
        } else {
            &log.angular.command
        };
        warnings.extend(gates::closed_loop(name, &residual, command));
        if linear {
            fit_percent.linear = percent;
            simulated.linear = sim;
        } else {
            fit_percent.angular = percent;
            simulated.angular = sim;
        }
    }
    let refused = |e: plant_model::PlantError| {
        IdentifyError::new(format!(
            "the fitted {} model is not a valid preset: {e}",
            model.name()
        ))
    };
    let fit = Twist::new(fits.linear.model, fits.angular.model);
    let std = Twist::new(fits.linear.std, fits.angular.std);
    let noise_std = Twist::new(fits.linear.noise_std, fits.angular.noise_std);
    let written = Twist::new(
        gates::measurement_noise(&fits.linear, &segments.linear),
        gates::measurement_noise(&fits.angular, &segments.angular),
    );
    let noise = SensorNoise::new(written.linear as f32, written.angular as f32, 0);
    let (plant, toml) = if second {
        let p = Twist::new(sopdt_params(&fit.linear), sopdt_params(&fit.angular));
        let plant = Sopdt::new(p.linear, p.angular)
            .and_then(|p| p.with_noise(noise))
            .map_err(refused)?;
        (AnyPlant::Sopdt(plant), pair_toml(&p)?)
    } else {
        let p = Twist::new(fopdt_params(&fit.linear), fopdt_params(&fit.angular));
        let plant = Fopdt::new(p.linear, p.angular)
            .and_then(|p| p.with_noise(noise))
            .map_err(refused)?;
        (AnyPlant::Fopdt(plant), pair_toml(&p)?)
    };
    let toml = format!("{toml}{}", noise_toml(&noise));
    let toml = match interval_toml(&std, second) {
        Some(table) => format!("{toml}{table}"),
        None => {
            warnings.push(
                "the covariance of a parameter is singular: no [interval] written, so --robust cannot sample this plant".to_string(),
            );
            toml
        }
    };
    Ok(Found {
        plant,
        channels: Some(fit),
        std: Some(std),
        noise_std,
        fit_percent,
        simulated: simulated
            .linear
            .iter()
            .zip(&simulated.angular)
            .map(|(&l, &a)| Twist::new(l as f32, a as f32))
            .collect(),
        toml: format!("{}{toml}", interval_comment(&fit, &std, &noise_std)),
        warnings,
        refusals,
    })
}

/// The `husky` grey box on the grid, from rest; its factors at their bounds refused.
pub(super) fn husky(
    log: &Log,
    line: &timeline::Timeline,
    split: usize,
) -> Result<Found, IdentifyError> {
    let t_split = log.t_s.get(split).copied().unwrap_or(0.0);
    let base = HuskyParams::default();
    let fit = husky_fit::fit_husky(log, split, &base);
    let plant = plant_model::Husky::new(fit.params).map_err(|e| {
        IdentifyError::new(format!("the fitted husky model is not a valid preset: {e}"))
    })?;
    let mut simulated_plant = AnyPlant::Husky(plant);
    let simulated = simulate(&mut simulated_plant, log);
    let fit_percent = fit_percent(&simulated, log, split)?;
    let mut refusals: Vec<String> = [
        ("linear", &line.segments.linear),
        ("angular", &line.segments.angular),
    ]
    .into_iter()
    .filter_map(|(name, segs)| gates::excitation(name, &gates::changes(segs), None, 0.0, t_split))
    .collect();
    refusals.extend(husky_fit::at_bound(&fit.params, &base));
    let residual_std = |measured: &[f64], pick: fn(&Twist<f32>) -> f32| {
        let n = split.max(1) as f64;
        (measured
            .iter()
            .zip(&simulated)
            .take(split)
            .map(|(y, s)| (y - f64::from(pick(s))).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    };
    let noise_std = Twist::new(
        residual_std(&log.linear.measured, |s| s.linear),
        residual_std(&log.angular.measured, |s| s.angular),
    );
    let mut warnings = Vec::new();
    for (name, segs, noise) in [
        ("linear", &line.segments.linear, noise_std.linear),
        ("angular", &line.segments.angular, noise_std.angular),
    ] {
        let floor = segs
            .iter()
            .flat_map(|s| &s.y)
            .fold(0.0_f64, |m, v| m.max(v.abs()))
            * 1e-4;
        warnings.extend(gates::rest(name, segs, noise.max(floor)));
    }
    Ok(Found {
        plant: AnyPlant::Husky(plant),
        channels: None,
        std: None,
        noise_std,
        fit_percent,
        simulated,
        toml: to_toml(&fit.params)?,
        warnings,
        refusals,
    })
}

/// The ±2σ intervals and the noise as `PLANT.toml` comments.
fn interval_comment(
    fit: &Twist<LinearModel>,
    std: &Twist<LinearModel>,
    noise: &Twist<f64>,
) -> String {
    let mut out =
        String::from("# ±2σ intervals (Jacobian and residual variance, for white noise):\n");
    for (name, m, s, n) in [
        ("linear", &fit.linear, &std.linear, noise.linear),
        ("angular", &fit.angular, &std.angular, noise.angular),
    ] {
        let _ = write!(
            out,
            "#   {name}: gain {:.5} ± {:.5}, time_constant_s {:.5} ± {:.5}",
            m.gain,
            2.0 * s.gain,
            m.time_constant_s,
            2.0 * s.time_constant_s
        );
        if m.time_constant2_s > 0.0 {
            let _ = write!(
                out,
                ", time_constant2_s {:.5} ± {:.5}",
                m.time_constant2_s,
                2.0 * s.time_constant2_s
            );
        }
        let _ = writeln!(
            out,
            ", dead_time_s {:.5} ± {:.5}; noise std {n:.3e}; the log's input offset {:.5}",
            m.dead_time_samples * SAMPLE_TIME_S,
            2.0 * s.dead_time_samples * SAMPLE_TIME_S,
            m.input_offset
        );
    }
    out
}

/// The `[noise]` table: the measurement noise per channel, in the measurement's units.
fn noise_toml(noise: &SensorNoise) -> String {
    format!(
        "\n# Measurement noise from the residual (std, the measured columns' units: m/s and\n\
         # rad/s for velocities); the tuner adds it to the simulated measurement.\n\
         [noise]\nlinear_std = {}\nangular_std = {}\nseed = 0\n",
        short(f64::from(noise.linear_std)),
        short(f64::from(noise.angular_std))
    )
}

/// The `[interval]` tables (half widths of the ±2σ intervals, which `tune --robust N`
/// samples within), or `None` when a std is not finite.
fn interval_toml(std: &Twist<LinearModel>, second: bool) -> Option<String> {
    let mut out = String::from(
        "\n# Half widths of the ±2σ intervals above; `tune --robust N` draws N plants within them.\n",
    );
    for (name, s) in [("linear", &std.linear), ("angular", &std.angular)] {
        let mut keys = vec![("gain", s.gain), ("time_constant_s", s.time_constant_s)];
        if second {
            keys.push(("time_constant2_s", s.time_constant2_s));
        }
        keys.push(("dead_time_s", s.dead_time_samples * SAMPLE_TIME_S));
        let _ = writeln!(out, "[interval.{name}]");
        for (key, v) in keys {
            let half = 2.0 * v;
            if !half.is_finite() {
                return None;
            }
            let _ = writeln!(out, "{key} = {}", short(half.abs()));
        }
    }
    Some(out)
}

/// `v` in the shortest form that reads back as the same `f32`, always with a point.
fn short(v: f64) -> String {
    format!("{:?}", v as f32)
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

/// The log's input offset, said when over 2 % of the command range: the robot rests at
/// a command other than 0 (a driver's bias); the preset has none, and the tuner's
/// integrator removes one.
fn offset_warning(channel: &str, offset: f64, command: &[f64]) -> Option<String> {
    let (lo, hi) = command
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let range = hi - lo;
    (offset.abs() > 0.02 * range).then(|| {
        format!(
            "channel={channel}: the log has an input offset of {offset:.4} (the output rests at command {:.4}); it is the log's, not written: the preset has none and the controller's integrator removes one",
            -offset
        )
    })
}
