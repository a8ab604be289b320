//! Fitting one channel's `fopdt` or `sopdt` by output error: the model is *simulated* over
//! the estimation part from rest (as the preset starts, so the fit minimises the error the
//! written `PLANT.toml` has; not predicted one step ahead, which noise biases), started
//! from ARX least squares over a scan of whole dead times, then refined by
//! Levenberg–Marquardt on gain, time constant(s), dead time (continuous, fractions of a
//! sample included) and input offset together. The presets have no input offset, so the
//! model returned is refined once more with the offset fixed at 0: the parameters written
//! are the best the preset can hold, and the free offset is only reported.

use super::linear_model::{arx_scan, LinearModel};
use super::log::{ChannelLog, SAMPLE_TIME_S};
use super::solve::{levenberg_marquardt, Bound};
use plant_model::MAX_DEAD_TIME_SAMPLES;

/// Whole dead times the ARX scan tries first (the refinement may move past them).
const MAX_SCAN_DELAY: usize = 50;

/// The start when the scan has nothing (a log too short for any delay): no response.
const FALLBACK: LinearModel = LinearModel {
    gain: 0.0,
    time_constant_s: 0.2,
    time_constant2_s: 0.0,
    dead_time_samples: 0.0,
    input_offset: 0.0,
};

/// Levenberg–Marquardt iterations per start.
const MAX_ITERATIONS: usize = 60;

/// What [`fit_channel`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelFit {
    /// The best model the preset can hold (input offset 0), refit without the offset.
    pub model: LinearModel,
    /// The input offset of the best model with a free offset (a driver's bias: reported,
    /// not written).
    pub free_offset: f64,
}

/// `fopdt` (`second_order = false`) or `sopdt` on the first `estimation` samples of
/// `channel`.
pub fn fit_channel(channel: &ChannelLog, estimation: usize, second_order: bool) -> ChannelFit {
    let u = channel
        .command
        .get(..estimation)
        .unwrap_or(&channel.command);
    let y = channel
        .measured
        .get(..estimation)
        .unwrap_or(&channel.measured);
    let max_delay = MAX_SCAN_DELAY.min(u.len() / 4);
    let starts = arx_scan(u, y, max_delay);
    // The three best whole delays: equation error and output error need not agree on one.
    let first_order: Vec<(LinearModel, f64)> = starts
        .iter()
        .take(3)
        .map(|s| refine(&s.model, u, y, false, true))
        .collect();
    let best_of = |c: &[(LinearModel, f64)]| c.iter().min_by(|a, b| a.1.total_cmp(&b.1)).copied();
    let mut best = best_of(&first_order);
    if second_order {
        let base = best.map_or(FALLBACK, |b| b.0);
        // Split the first-order lag: a second lag of ratio r takes about r·τ from the
        // dead time (the mean residence time τ₁ + τ₂ + θ stays that of the FOPDT).
        let candidates: Vec<(LinearModel, f64)> = [0.05, 0.2, 0.5, 1.0]
            .iter()
            .map(|ratio| {
                let tau2 = ratio * base.time_constant_s;
                let start = LinearModel {
                    time_constant2_s: tau2,
                    dead_time_samples: (base.dead_time_samples - tau2 / SAMPLE_TIME_S).max(0.0),
                    time_constant_s: base.time_constant_s * (1.0 - 0.5 * ratio).max(0.3),
                    ..base
                };
                refine(&start, u, y, true, true)
            })
            .collect();
        best = best_of(&candidates);
    }
    let free = best.map_or(FALLBACK, |b| b.0);
    let start = LinearModel {
        input_offset: 0.0,
        ..free
    };
    let (mut model, _) = refine(&start, u, y, second_order, false);
    if model.time_constant2_s > model.time_constant_s {
        std::mem::swap(&mut model.time_constant_s, &mut model.time_constant2_s);
    }
    ChannelFit {
        model,
        free_offset: free.input_offset,
    }
}

/// Output-error refinement from `start` (simulated from rest), with the input offset a
/// parameter when `free_offset`, else fixed at 0; returns the model and its cost.
fn refine(
    start: &LinearModel,
    u: &[f64],
    y: &[f64],
    second_order: bool,
    free_offset: bool,
) -> (LinearModel, f64) {
    let spread = y.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-9);
    let command_spread = u.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-9);
    let gain_limit = 1e3 * spread / command_spread;
    let tau_bound = Bound::new(1e-3_f64.ln(), 1e3_f64.ln());
    // The last dead time the preset holds, a hair under so a fraction stays in range.
    let theta_bound = Bound::new(0.0, f64::from(MAX_DEAD_TIME_SAMPLES) - 1e-6);
    let offset_bound = Bound::new(-command_spread, command_spread);
    let unpack = |p: &[f64]| -> LinearModel {
        let get = |i: usize| p.get(i).copied().unwrap_or(0.0);
        LinearModel {
            gain: get(0),
            time_constant_s: get(1).exp(),
            time_constant2_s: if second_order { get(2).exp() } else { 0.0 },
            dead_time_samples: get(if second_order { 3 } else { 2 }),
            input_offset: if free_offset {
                get(if second_order { 4 } else { 3 })
            } else {
                0.0
            },
        }
    };
    let mut p = vec![start.gain, start.time_constant_s.max(1e-3).ln()];
    let mut bounds = vec![Bound::new(-gain_limit, gain_limit), tau_bound];
    let mut steps = vec![1e-6 * start.gain.abs().max(1e-3), 1e-6];
    if second_order {
        p.push(start.time_constant2_s.max(1e-3).ln());
        bounds.push(tau_bound);
        steps.push(1e-6);
    }
    p.push(start.dead_time_samples);
    bounds.push(theta_bound);
    steps.push(1e-4);
    if free_offset {
        p.push(start.input_offset);
        bounds.push(offset_bound);
        steps.push(1e-6 * command_spread);
    }
    let mut simulated = Vec::with_capacity(u.len());
    let (p, cost) = levenberg_marquardt(&p, &bounds, &steps, MAX_ITERATIONS, |p, r| {
        unpack(p).simulate(u, 0.0, &mut simulated);
        r.clear();
        r.extend(simulated.iter().zip(y).map(|(s, m)| s - m));
    });
    (unpack(&p), cost)
}
