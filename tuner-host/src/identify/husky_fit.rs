//! The `husky` grey box: the preset's physics with the parameters that differ between
//! Husky-like robots fitted to a log by simulated-output error.
//!
//! Fitted, as factors on the base parameters (the preset's A200 values unless a base is
//! given): the motor constant (`torque_constant_nm_per_a`: sets the top speed and, with
//! the mass, the speed's time constant), the mass (`mass_kg` and `yaw_inertia_kg_m2`
//! together, as a payload moves both), the friction (`rolling_resistance_coeff`,
//! `drivetrain_friction_nm` and `lateral_friction_coeff` together: floor and tyres change
//! them together, and the angular channel's turning resistance is the one the linear
//! channel cannot see) and the extra measurement delay (whole samples). These are the
//! dimensions `HuskyParams::variant` moves; geometry (wheel radius, track, wheelbase) is
//! measured with a tape, not fitted, and battery voltage, gearing and winding resistance
//! only act through the ratios the motor and friction factors already set.
//!
//! The measured speeds are encoder-quantized, so the simulated cost is piecewise flat in
//! the parameters: Nelder–Mead (which compares costs, not slopes) minimises it, from the
//! base parameters, for each extra delay from 0 to 4 (and on while the cost falls); the
//! best is polished by a second, smaller simplex. The sensor noise is the base's (off in
//! the A200 preset), not fitted.

use super::log::Log;
use super::solve::{nelder_mead, Bound};
use pid_nostd::Twist;
use plant_model::{Husky, HuskyParams, Plant, SensorNoise, MAX_EXTRA_DELAY_SAMPLES};

/// The longest stretch the fit simulates, samples (60 s): a Husky's lags are a tenth of a
/// second, so a minute of steps pins them; a longer log costs time, not accuracy.
pub const MAX_FIT_SAMPLES: usize = 3000;

/// Extra delays always tried (0 to this); longer ones while the cost falls.
const SCAN_DELAYS: u8 = 4;

/// Costs per Nelder–Mead run (one extra delay).
const MAX_EVALUATIONS: usize = 160;

/// The fitted parameters and the fit's cost (a mean of squared errors over the two
/// channels, each divided by its measured variance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HuskyFit {
    /// The base parameters with the fitted factors and delay applied.
    pub params: HuskyParams,
    /// Normalised output-error cost on the estimation part.
    pub cost: f64,
}

/// `base` with the factors `exp(p)` (motor, mass, friction) and `extra_delay`, without
/// sensor noise (the fit compares noise-free simulations with the log).
fn apply(base: &HuskyParams, p: &[f64], extra_delay: u8) -> HuskyParams {
    let factor = |i: usize| p.get(i).copied().unwrap_or(0.0).exp() as f32;
    let mut out = *base;
    out.torque_constant_nm_per_a *= factor(0);
    out.mass_kg *= factor(1);
    out.yaw_inertia_kg_m2 *= factor(1);
    out.rolling_resistance_coeff *= factor(2);
    out.drivetrain_friction_nm *= factor(2);
    out.lateral_friction_coeff *= factor(2);
    out.extra_delay_samples = extra_delay;
    out.noise = SensorNoise::new(0.0, 0.0, 0);
    out
}

/// Simulates `params` from rest under `commands`: `out[k]` as in the log (`out[0] = 0`).
pub fn simulate(params: &HuskyParams, commands: &[Twist<f32>]) -> Option<Vec<Twist<f32>>> {
    let mut plant = Husky::new(*params).ok()?;
    let mut out = Vec::with_capacity(commands.len());
    out.push(Twist::new(0.0, 0.0));
    for &u in commands.iter().take(commands.len().saturating_sub(1)) {
        out.push(plant.step(u));
    }
    Some(out)
}

/// Fits the grey box on the first `estimation` samples of `log` (at most
/// [`MAX_FIT_SAMPLES`]).
pub fn fit_husky(log: &Log, estimation: usize, base: &HuskyParams) -> HuskyFit {
    let n = estimation.min(MAX_FIT_SAMPLES).min(log.len());
    let commands: Vec<Twist<f32>> = log.commands_f32().into_iter().take(n).collect();
    let measured: Vec<Twist<f64>> = log
        .linear
        .measured
        .iter()
        .zip(&log.angular.measured)
        .take(n)
        .map(|(&l, &a)| Twist::new(l, a))
        .collect();
    let variance = |f: fn(&Twist<f64>) -> f64| {
        let mean = measured.iter().map(f).sum::<f64>() / n.max(1) as f64;
        let v = measured.iter().map(|m| (f(m) - mean).powi(2)).sum::<f64>() / n.max(1) as f64;
        v.max(1e-12)
    };
    let weight = Twist::new(1.0 / variance(|m| m.linear), 1.0 / variance(|m| m.angular));
    let cost = |p: &[f64], delay: u8| -> f64 {
        let Some(simulated) = simulate(&apply(base, p, delay), &commands) else {
            return f64::INFINITY;
        };
        let sum: f64 = simulated
            .iter()
            .zip(&measured)
            .map(|(s, m)| {
                weight.linear * (f64::from(s.linear) - m.linear).powi(2)
                    + weight.angular * (f64::from(s.angular) - m.angular).powi(2)
            })
            .sum();
        sum / (2 * n.max(1)) as f64
    };
    // Factors between a third and three times the base.
    let bounds = [Bound::new(-(3.0_f64.ln()), 3.0_f64.ln()); 3];
    let run = |start: &[f64], scale: f64, delay: u8| {
        nelder_mead(start, &[scale; 3], &bounds, MAX_EVALUATIONS, |p| {
            cost(p, delay)
        })
    };
    // Each extra delay from the base parameters: a fit carried over from a neighbouring
    // delay can sit in that delay's minimum (a heavier, slower robot mimics a delay).
    let mut best: Option<(Vec<f64>, f64, u8)> = None;
    let mut delay = 0_u8;
    loop {
        let (p, c) = run(&[0.0; 3], 0.2, delay);
        let better = best.as_ref().is_none_or(|b| c < b.1);
        if better {
            best = Some((p, c, delay));
        }
        // Every delay up to the scan's end, then on while the cost keeps falling.
        if delay >= MAX_EXTRA_DELAY_SAMPLES || (delay >= SCAN_DELAYS && !better) {
            break;
        }
        delay += 1;
    }
    let (mut best_p, mut best_cost, best_delay) = best.unwrap_or((vec![0.0; 3], f64::INFINITY, 0));
    // A second, smaller simplex around the best: Nelder–Mead can stall on a flat step.
    let (p, c) = run(&best_p, 0.03, best_delay);
    if c < best_cost {
        best_p = p;
        best_cost = c;
    }
    // The written parameters keep the base's sensor noise: the fit says nothing about it
    // (the log's noise is in the residual, with the model's error), and a tuner run on
    // the identified plant should see the noise the preset (or the base file) has.
    let mut params = apply(base, &best_p, best_delay);
    params.noise = base.noise;
    HuskyFit {
        params,
        cost: best_cost,
    }
}

/// The factors of `params` on `base` within 1 % of the search's ×3 and ×⅓, and an extra
/// delay at its largest: a value the search stopped at, not one the log chose.
pub fn at_bound(params: &HuskyParams, base: &HuskyParams) -> Vec<String> {
    let factors = [
        (
            "torque_constant_nm_per_a",
            params.torque_constant_nm_per_a / base.torque_constant_nm_per_a,
        ),
        ("mass_kg", params.mass_kg / base.mass_kg),
        (
            "rolling_resistance_coeff",
            params.rolling_resistance_coeff / base.rolling_resistance_coeff,
        ),
    ];
    let mut out: Vec<String> = factors
        .into_iter()
        .filter(|(_, f)| f.is_finite() && (*f >= 3.0 * 0.99 || *f <= 1.01 / 3.0))
        .map(|(name, f)| {
            format!("{name}: the fit's factor ×{f:.3} on the base is within 1 % of the search bound (×3 or ×1/3): the log does not pin it")
        })
        .collect();
    if params.extra_delay_samples >= MAX_EXTRA_DELAY_SAMPLES {
        out.push(format!(
            "extra_delay_samples {} is the largest the search tries: the log does not pin it",
            params.extra_delay_samples
        ));
    }
    out
}
