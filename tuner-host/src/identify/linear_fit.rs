//! Fitting one channel's `fopdt` or `sopdt` by output error: the model is *simulated* in
//! continuous time at the log's own measurement times (not predicted one step ahead,
//! which noise biases; not on a resampled grid, which moves off-grid commands), started
//! from ARX least squares over a scan of whole dead times, then refined by
//! Levenberg–Marquardt on gain, time constant(s), dead time (continuous, fractions of a
//! sample included) and input offset together.
//!
//! Operating points: each segment of the log (cut at its gaps) starts steady at its own
//! level, which is the linear least squares of the rest (so it is no Levenberg–Marquardt
//! parameter), and the input offset is the log's: a robot that is cruising when the log
//! starts, or a driver's bias, is fit as exactly as a log from rest. The presets start at
//! rest without an offset, and that is what the tuner wants: K, τ and θ are the robot's,
//! the level and the offset were the log's.
//!
//! Uncertainty: the covariance `s²(JᵀJ)⁻¹` at the optimum (`s²` the residual variance
//! over the residual degrees of freedom), for white measurement noise.

use super::linear_model::{arx_scan, LinearModel, Series};
use super::log::{ChannelLog, SAMPLE_TIME_S};
use super::solve::{inverse_normal_diagonal, jacobian, levenberg_marquardt, Bound};
use super::timeline::before;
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

/// Within this fraction of a search bound, a parameter is the bound's, not the log's.
pub const BOUND_MARGIN: f64 = 0.01;

/// What [`fit_channel`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelFit {
    /// The fitted model, its input offset included (the presets drop the offset).
    pub model: LinearModel,
    /// One standard deviation of each parameter, in the same fields (`dead_time_samples`
    /// in samples); NaN where the covariance is singular.
    pub std: LinearModel,
    /// The residual's standard deviation: the measurement noise, if the model is right.
    pub noise_std: f64,
    /// Parameters within [`BOUND_MARGIN`] of a search bound, with the bound, one phrase
    /// each.
    pub at_bound: Vec<String>,
}

/// The search space of one channel: bounds, difference steps, and the parameter vector.
struct Space {
    second_order: bool,
    gain_limit: f64,
    offset_limit: f64,
    bounds: Vec<Bound>,
    steps: Vec<f64>,
}

const TAU_MAX_S: f64 = 1e3;

impl Space {
    fn new(estimation: &[Series], second_order: bool) -> Self {
        let largest = |f: &dyn Fn(&Series) -> Vec<f64>| {
            estimation
                .iter()
                .flat_map(f)
                .fold(0.0_f64, |m, v| m.max(v.abs()))
                .max(1e-9)
        };
        let spread = largest(&|s| s.y.clone());
        let command_spread = largest(&|s| s.changes.iter().map(|c| c.1).collect());
        let gain_limit = 1e3 * spread / command_spread;
        let tau = Bound::new(1e-3_f64.ln(), TAU_MAX_S.ln());
        // The last dead time the preset holds, a hair under so a fraction stays in range.
        let theta = Bound::new(0.0, f64::from(MAX_DEAD_TIME_SAMPLES) - 1e-6);
        let mut bounds = vec![Bound::new(-gain_limit, gain_limit), tau];
        let mut steps = vec![1e-6 * spread / command_spread, 1e-6];
        if second_order {
            bounds.push(tau);
            steps.push(1e-6);
        }
        bounds.extend([theta, Bound::new(-command_spread, command_spread)]);
        steps.extend([1e-4, 1e-6 * command_spread]);
        Self {
            second_order,
            gain_limit,
            offset_limit: command_spread,
            bounds,
            steps,
        }
    }

    fn pack(&self, m: &LinearModel) -> Vec<f64> {
        let mut p = vec![m.gain, m.time_constant_s.max(1e-3).ln()];
        if self.second_order {
            p.push(m.time_constant2_s.max(1e-3).ln());
        }
        p.extend([m.dead_time_samples, m.input_offset]);
        p
    }

    fn unpack(&self, p: &[f64]) -> LinearModel {
        let get = |i: usize| p.get(i).copied().unwrap_or(0.0);
        let o = usize::from(self.second_order);
        LinearModel {
            gain: get(0),
            time_constant_s: get(1).exp(),
            time_constant2_s: if self.second_order { get(2).exp() } else { 0.0 },
            dead_time_samples: get(2 + o),
            input_offset: get(3 + o),
        }
    }

    /// The search limits a model sits at (θ = 0 and τ = 1 ms are answers, no delay and
    /// no lag, not limits of the search).
    fn at_bound(&self, m: &LinearModel) -> Vec<String> {
        let near = |v: f64, limit: f64| v.abs() >= (1.0 - BOUND_MARGIN) * limit;
        let theta_max = f64::from(MAX_DEAD_TIME_SAMPLES) * SAMPLE_TIME_S;
        [
            (
                near(m.gain, self.gain_limit),
                "gain",
                m.gain,
                self.gain_limit,
            ),
            (
                near(m.time_constant_s, TAU_MAX_S) || near(m.time_constant2_s, TAU_MAX_S),
                "time_constant_s",
                m.time_constant_s.max(m.time_constant2_s),
                TAU_MAX_S,
            ),
            (
                near(m.dead_time_samples * SAMPLE_TIME_S, theta_max),
                "dead_time_s",
                m.dead_time_samples * SAMPLE_TIME_S,
                theta_max,
            ),
            (
                near(m.input_offset, self.offset_limit),
                "input offset",
                m.input_offset,
                self.offset_limit,
            ),
        ]
        .into_iter()
        .filter(|c| c.0)
        .map(|(_, name, v, limit)| format!("{name} {v:.4} at its search bound ±{limit:.4}"))
        .collect()
    }
}

/// Residuals of `model` over the estimation segments, each from its best level.
fn residuals(model: &LinearModel, estimation: &[Series], r: &mut Vec<f64>) {
    let (mut sim, mut scratch) = (Vec::new(), Vec::new());
    r.clear();
    for s in estimation {
        model.response_from_best_level(s, &mut sim, &mut scratch);
        r.extend(sim.iter().zip(&s.y).map(|(a, b)| a - b));
    }
}

/// `fopdt` (`second_order = false`) or `sopdt` on the measurements before `t_split` of
/// `segments`; `grid` (that channel on the 50 Hz grid, `split` its first held-out
/// sample) gives the ARX start.
pub fn fit_channel(
    grid: &ChannelLog,
    split: usize,
    segments: &[Series],
    t_split: f64,
    second_order: bool,
) -> ChannelFit {
    let estimation: Vec<Series> = segments
        .iter()
        .map(|s| before(s, t_split))
        .filter(|s| s.t_s.len() >= 10)
        .collect();
    let space = Space::new(&estimation, second_order);
    let u = grid.command.get(..split).unwrap_or(&grid.command);
    let y = grid.measured.get(..split).unwrap_or(&grid.measured);
    let starts = arx_scan(u, y, MAX_SCAN_DELAY.min(u.len() / 4));
    let refine = |start: &LinearModel, sopdt: bool| {
        let space = Space::new(&estimation, sopdt);
        let (p, cost) = levenberg_marquardt(
            &space.pack(start),
            &space.bounds,
            &space.steps,
            MAX_ITERATIONS,
            |p, r2| residuals(&space.unpack(p), &estimation, r2),
        );
        (space.unpack(&p), cost)
    };
    // The three best whole delays: equation error and output error need not agree on one.
    let best_of = |c: Vec<(LinearModel, f64)>| c.into_iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let mut best = best_of(
        starts
            .iter()
            .take(3)
            .map(|s| refine(&s.model, false))
            .collect(),
    );
    if second_order {
        let base = best.map_or(FALLBACK, |b| b.0);
        // Split the first-order lag: a second lag of ratio r takes about r·τ from the
        // dead time (the mean residence time τ₁ + τ₂ + θ stays that of the FOPDT).
        let candidates = [0.05, 0.2, 0.5, 1.0].iter().map(|ratio| {
            let tau2 = ratio * base.time_constant_s;
            let start = LinearModel {
                time_constant2_s: tau2,
                dead_time_samples: (base.dead_time_samples - tau2 / SAMPLE_TIME_S).max(0.0),
                time_constant_s: base.time_constant_s * (1.0 - 0.5 * ratio).max(0.3),
                ..base
            };
            refine(&start, true)
        });
        best = best_of(candidates.collect());
    }
    let (mut model, cost) = best.unwrap_or((FALLBACK, f64::INFINITY));
    if model.time_constant2_s > model.time_constant_s {
        std::mem::swap(&mut model.time_constant_s, &mut model.time_constant2_s);
    }
    let (std, noise_std) = uncertainty(&space, &model, &estimation, cost);
    ChannelFit {
        at_bound: space.at_bound(&model),
        model,
        std,
        noise_std,
    }
}

/// One standard deviation of each parameter of `model` and the residual's, from the
/// Jacobian at the optimum.
fn uncertainty(
    space: &Space,
    model: &LinearModel,
    estimation: &[Series],
    cost: f64,
) -> (LinearModel, f64) {
    let p = space.pack(model);
    let mut f = |p: &[f64], r: &mut Vec<f64>| residuals(&space.unpack(p), estimation, r);
    let n: usize = estimation.iter().map(|s| s.t_s.len()).sum();
    // One level per segment is fitted too.
    let dof = n.saturating_sub(p.len() + estimation.len()).max(1);
    let variance = cost / dof as f64;
    let j = jacobian(&p, &space.bounds, &space.steps, n, &mut f);
    let diag = inverse_normal_diagonal(&j).unwrap_or_else(|| vec![f64::NAN; p.len()]);
    let sd = |i: usize| {
        (diag.get(i).copied().unwrap_or(f64::NAN) * variance)
            .max(0.0)
            .sqrt()
    };
    let o = usize::from(space.second_order);
    let std = LinearModel {
        gain: sd(0),
        // τ is searched as ln τ: σ_τ = τ·σ_ln τ.
        time_constant_s: model.time_constant_s * sd(1),
        time_constant2_s: if space.second_order {
            model.time_constant2_s * sd(2)
        } else {
            0.0
        },
        dead_time_samples: sd(2 + o),
        input_offset: sd(3 + o),
    };
    (std, variance.sqrt())
}

/// `model`'s NRMSE fit (%) on the measurements from `t_split` on: each segment from the
/// level its estimation part fits (a segment wholly held out: its own best level).
pub fn held_out_fit(model: &LinearModel, segments: &[Series], t_split: f64) -> Option<f64> {
    let (mut sim, mut scratch) = (Vec::new(), Vec::new());
    let mut pairs: Vec<(f64, f64)> = Vec::new();
    for s in segments {
        let early = before(s, t_split);
        if early.t_s.is_empty() {
            model.response_from_best_level(s, &mut sim, &mut scratch);
        } else {
            let y0 = model.response_from_best_level(&early, &mut sim, &mut scratch);
            model.response(s, y0, true, &mut sim);
        }
        pairs.extend(
            s.t_s
                .iter()
                .zip(s.y.iter().zip(&sim))
                .filter(|(t, _)| **t >= t_split)
                .map(|(_, (y, m))| (*y, *m)),
        );
    }
    let n = pairs.len().max(1) as f64;
    let mean = pairs.iter().map(|p| p.0).sum::<f64>() / n;
    let error: f64 = pairs.iter().map(|(y, m)| (y - m).powi(2)).sum();
    let spread: f64 = pairs.iter().map(|(y, _)| (y - mean).powi(2)).sum();
    let fit = 100.0 * (1.0 - (error / spread).sqrt());
    (spread > 0.0 && fit.is_finite()).then_some(fit)
}
