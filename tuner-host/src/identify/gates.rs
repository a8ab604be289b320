//! What makes an identification untrustworthy (refusals: exit 1 and nothing written,
//! unless `--force`) or doubtful (warnings that name `gap`, `saturat…` or `closed loop`),
//! issue 27 item 3.

use super::linear_fit::ChannelFit;
use super::linear_model::{LinearModel, Series};
use super::log::SAMPLE_TIME_S;

/// A command change counts as excitation when the model's response to it (step × gain)
/// is at least this many noise standard deviations.
pub const EXCITATION_NOISE_RATIO: f64 = 5.0;

/// Changes each part of the log (estimation, held out) needs.
pub const MIN_CHANGES: usize = 3;

/// The default `--min-fit`, %: a model whose held-out simulation misses by half the
/// measurement's variation is no base for gains (a clean step log scores over 90).
pub const DEFAULT_MIN_FIT: f64 = 50.0;

/// The noise level used where the residual is (nearly) zero, as a fraction of the
/// largest |measurement|: a float's rounding, not a robot's noise.
const NOISE_FLOOR: f64 = 1e-4;

/// The measurement noise of a channel: the smaller of the residual's std and the noise
/// the measurement itself shows sample to sample ([`white_noise_std`]), never under the
/// floor. The residual alone would count the model's error as noise: a channel a linear
/// model fits at 60 % (a skid-steer's turning) would have its real steps called too small.
pub fn noise_level(fit: &ChannelFit, segments: &[Series]) -> f64 {
    let largest = segments
        .iter()
        .flat_map(|s| &s.y)
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    fit.noise_std
        .min(white_noise_std(segments).unwrap_or(f64::INFINITY))
        .max(NOISE_FLOOR * largest)
        .max(f64::MIN_POSITIVE)
}

/// A negative identified gain, refused: the measurement falls when the command rises.
/// The tuner's gains are positive (its search box and the PID's conventions), so a loop
/// tuned on it feeds back positively and runs away; the cause is a sign (a motor wired
/// backwards, a flipped frame, a negated column), which the user fixes, not the tuner.
pub fn negative_gain(channel: &str, gain: f64) -> Option<String> {
    (gain < 0.0).then(|| {
        format!(
            "channel={channel}: the identified gain is {gain:.4}, negative (the measurement falls when the command rises): positive PID gains on it make a loop that runs away; check the sign of command_{channel} or measured_{channel} (a motor wired backwards, a flipped frame) and negate one"
        )
    })
}

/// The measurement noise `identify` writes to the `PLANT.toml` (`[noise]`): as
/// [`noise_level`] but 0 under the floor (a noise-free log gives a noise-free plant,
/// not one whose "noise" is the fit's rounding).
pub fn measurement_noise(fit: &ChannelFit, segments: &[Series]) -> f64 {
    let largest = segments
        .iter()
        .flat_map(|s| &s.y)
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let noise = fit
        .noise_std
        .min(white_noise_std(segments).unwrap_or(f64::INFINITY));
    if noise.is_finite() && noise > NOISE_FLOOR * largest {
        noise
    } else {
        0.0
    }
}

/// The std of white measurement noise from the measurement alone: the second difference
/// `y_k − 2y_{k−1} + y_{k−2}` of white noise has variance 6σ², a smooth response's is
/// near 0, and the median absolute deviation (×1.4826 for a normal) ignores the few kinks
/// at the steps. `None` for fewer than 10 second differences.
pub fn white_noise_std(segments: &[Series]) -> Option<f64> {
    let mut d2: Vec<f64> = segments
        .iter()
        .flat_map(|s| s.y.windows(3))
        .filter_map(|w| Some((w.get(2)? - 2.0 * w.get(1)? + w.first()?).abs()))
        .collect();
    if d2.len() < 10 {
        return None;
    }
    d2.sort_by(f64::total_cmp);
    let median = *d2.get(d2.len() / 2)?;
    Some(1.4826 * median / 6.0_f64.sqrt())
}

/// The command changes `(t, Δu)` of `segments` (a segment's first entry is its held
/// command, not a change).
pub fn changes(segments: &[Series]) -> Vec<(f64, f64)> {
    segments
        .iter()
        .flat_map(|s| s.changes.windows(2))
        .filter_map(|w| Some((w.get(1)?.0, w.get(1)?.1 - w.first()?.1)))
        .collect()
}

/// A refusal when either part has fewer than [`MIN_CHANGES`] changes whose response
/// `|gain · Δu|` reaches [`EXCITATION_NOISE_RATIO`] noise stds (`gain` `None`: every
/// change counts, for the husky grey box).
pub fn excitation(
    name: &str,
    changes: &[(f64, f64)],
    gain: Option<f64>,
    noise: f64,
    t_split: f64,
) -> Option<String> {
    let big = |d: f64| gain.is_none_or(|k| (k * d).abs() >= EXCITATION_NOISE_RATIO * noise);
    let count = |early: bool| {
        changes
            .iter()
            .filter(|(t, d)| (*t < t_split) == early && big(*d))
            .count()
    };
    let (estimation, held_out) = (count(true), count(false));
    (estimation < MIN_CHANGES || held_out < MIN_CHANGES).then(|| {
        let size = gain.map_or_else(String::new, |_| {
            format!(
                " that move the model's output by at least {EXCITATION_NOISE_RATIO}× the noise std ({noise:.3e})"
            )
        });
        format!(
            "channel={name}: too little excitation: {estimation} command changes in the estimation part and {held_out} in the held-out part{size}; at least {MIN_CHANGES} in each are needed (step the command more often, or by more)"
        )
    })
}

/// The "not at rest" warning: the mean of the first 0.5 s against the noise level.
pub fn rest(name: &str, segments: &[Series], noise: f64) -> Option<String> {
    let first = segments.first()?;
    let t0 = *first.t_s.first()?;
    let early: Vec<f64> = first
        .t_s
        .iter()
        .zip(&first.y)
        .take_while(|(t, _)| **t < t0 + 0.5)
        .map(|(_, y)| *y)
        .collect();
    let mean = early.iter().sum::<f64>() / early.len().max(1) as f64;
    (mean.abs() > 3.0 * noise).then(|| {
        format!(
            "channel={name}: the log does not start at rest (measured_{name} averages {mean:.4} over its first 0.5 s, {:.0}× the noise std): fit from that level; the preset, and the tuner's routes, start at rest",
            mean.abs() / noise
        )
    })
}

/// Steady levels `(u, mean y)` of the holds long enough to settle.
fn steady_levels(model: &LinearModel, segments: &[Series]) -> Vec<(f64, f64)> {
    let settle = model.dead_time_samples * SAMPLE_TIME_S
        + 4.0 * (model.time_constant_s + model.time_constant2_s);
    let mut out = Vec::new();
    for s in segments {
        let end = s.t_s.last().copied().unwrap_or(0.0);
        for (i, &(t, u)) in s.changes.iter().enumerate() {
            let until = s.changes.get(i + 1).map_or(end, |c| c.0);
            let ys: Vec<f64> = s
                .t_s
                .iter()
                .zip(&s.y)
                .filter(|(tm, _)| **tm >= t + settle && **tm < until)
                .map(|(_, y)| *y)
                .collect();
            if ys.len() >= 5 {
                out.push((u, ys.iter().sum::<f64>() / ys.len() as f64));
            }
        }
    }
    out
}

/// The saturation warnings: the measurement plateaus while the command still rises (the
/// largest commands' steady levels fall short of the line through the smaller ones), or
/// a controller's command sits at its range limit.
pub fn saturation(name: &str, fit: &ChannelFit, segments: &[Series], noise: f64) -> Option<String> {
    let mut levels = steady_levels(&fit.model, segments);
    if levels.len() >= 4 {
        levels.sort_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
        let (low, high) = levels.split_at(levels.len() / 2);
        // The least-squares line y = a + b·u through the smaller commands' levels.
        let n = low.len() as f64;
        let (mu, my) = low
            .iter()
            .fold((0.0, 0.0), |(a, b), (u, y)| (a + u / n, b + y / n));
        let suu: f64 = low.iter().map(|(u, _)| (u - mu).powi(2)).sum();
        let suy: f64 = low.iter().map(|(u, y)| (u - mu) * (y - my)).sum();
        if suu > 0.0 {
            let b = suy / suu;
            let worst = high
                .iter()
                .map(|&(u, y)| {
                    let predicted = my + b * (u - mu);
                    let short = predicted.abs() - y.abs();
                    (
                        short - (5.0 * noise).max(0.05 * predicted.abs()),
                        u,
                        y,
                        predicted,
                    )
                })
                .max_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((_, u, y, predicted)) = worst.filter(|w| w.0 > 0.0) {
                return Some(format!(
                    "channel={name}: the measurement saturates: at command {u:.4} it settles at {y:.4}, where the smaller commands' levels predict {predicted:.4}; the fit averages over the limit (fit the range below it, or raise the limit)"
                ));
            }
        }
    }
    held_at_limit(name, segments)
}

/// Below this share of the time off the limit in values that last one sample, a command
/// is a step sequence (ramped or not), not a controller's output.
const FLEETING_SHARE: f64 = 0.25;

/// A command that takes many values (a controller's output: one sample each for at least
/// [`FLEETING_SHARE`] of the time off the limit) and sits at its largest |value| for over
/// 5 % of the log: held at a saturation limit.
fn held_at_limit(name: &str, segments: &[Series]) -> Option<String> {
    let changes: Vec<(f64, f64)> = segments.iter().flat_map(|s| s.changes.clone()).collect();
    let limit = changes.iter().fold(0.0_f64, |m, c| m.max(c.1.abs()));
    // A step test holds a few amplitudes, its largest for a good share of the log, by
    // design; a controller's output takes a new value nearly every sample.
    let mut values: Vec<u64> = changes.iter().map(|c| c.1.to_bits()).collect();
    values.sort_unstable();
    values.dedup();
    if values.len() < 20 || limit <= 0.0 {
        return None;
    }
    // "Fleeting" is relative to the command's own period (its median hold): a controller
    // publishing at 20 Hz holds each value 50 ms, longer than one 50 Hz sample. Capped at
    // 0.1 s (a controller slower than 10 Hz is not one this warning looks for), so that a
    // staircase of many held levels is not taken for a controller's output.
    let period = median_hold(segments).clamp(SAMPLE_TIME_S, MAX_CONTROLLER_PERIOD_S);
    let (mut at, mut total, mut fleeting) = (0.0, 0.0, 0.0);
    for s in segments {
        let end = s.t_s.last().copied().unwrap_or(0.0);
        for (i, &(t, u)) in s.changes.iter().enumerate() {
            let t = t.max(s.t_s.first().copied().unwrap_or(t));
            let span = (s.changes.get(i + 1).map_or(end, |c| c.0) - t).max(0.0);
            total += span;
            if u.abs() >= limit * (1.0 - 1e-9) {
                at += span;
            } else if span < 1.5 * period {
                fleeting += span;
            }
        }
    }
    // Many values, yet nearly all the time off the limit spent on held levels: a step
    // test whose steps an acceleration limit made ramps (`ros2 excite`), whose ramps'
    // values each last one sample. A controller's output moves most of that time.
    let other = total - at;
    if fleeting < FLEETING_SHARE * other {
        return None;
    }
    (total > 0.0 && at / total > 0.05).then(|| {
        format!(
            "channel={name}: the command sits at its range limit ±{limit:.4} for {:.0} % of the log: saturated, so the fit sees the limit, not the plant",
            100.0 * at / total
        )
    })
}

/// The slowest controller period the held-at-limit warning recognises, s.
const MAX_CONTROLLER_PERIOD_S: f64 = 0.1;

/// The median time a command value is held, s (0 without changes).
fn median_hold(segments: &[Series]) -> f64 {
    let mut spans: Vec<f64> = segments
        .iter()
        .flat_map(|s| {
            s.changes
                .windows(2)
                .filter_map(|w| Some(w.get(1)?.0 - w.first()?.0))
        })
        .filter(|d| *d > 0.0)
        .collect();
    spans.sort_by(f64::total_cmp);
    spans.get(spans.len() / 2).copied().unwrap_or(0.0)
}

/// The closed-loop warning: the residual at one sample correlates with the command's
/// small changes over the next ten (the command reacts to the measurement). In open loop a
/// command's future changes are independent of the noise, so each correlation is about
/// N(0, 1/N); over 4.5/√N at any lag is a feedback.
pub fn closed_loop(name: &str, residual: &[f64], command: &[f64]) -> Option<String> {
    // du[k] = u[k + 1] − u[k]: the change at sample k + 1.
    let du: Vec<f64> = command
        .windows(2)
        .filter_map(|w| Some(w.get(1)? - w.first()?))
        .collect();
    // A controller's steady adjustments, not the setpoint's jumps: each change less its
    // median, clipped at 3 robust stds. A step test's changes are all jumps (the median
    // absolute deviation is 0), so it has none and is not tested.
    let mut sorted = du.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let mut deviations: Vec<f64> = du.iter().map(|d| (d - median).abs()).collect();
    deviations.sort_by(f64::total_cmp);
    let mad = deviations.get(deviations.len() / 2).copied().unwrap_or(0.0);
    if mad <= 0.0 {
        return None;
    }
    let clip = 3.0 * 1.4826 * mad;
    let du: Vec<f64> = du.iter().map(|d| (d - median).clamp(-clip, clip)).collect();
    let n = residual.len().min(du.len());
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let (re, rd) = (norm(residual.get(..n)?), norm(du.get(..n)?));
    if n < 100 || re <= 0.0 || rd <= 0.0 {
        return None;
    }
    let threshold = 4.5 / (n as f64).sqrt();
    // Lag 0 is the change at the residual's own sample: a command computed from that
    // measurement; in open loop it was set before it acted.
    let strongest = (0..=10)
        .map(|lag| {
            let c: f64 = (1..n.saturating_sub(lag))
                .map(|k| {
                    residual.get(k).copied().unwrap_or(0.0)
                        * du.get(k + lag - 1).copied().unwrap_or(0.0)
                })
                .sum();
            c / (re * rd)
        })
        .fold(0.0_f64, |m, c| if c.abs() > m.abs() { c } else { m });
    (strongest.abs() > threshold).then(|| {
        format!(
            "channel={name}: the command reacts to the measurement (correlation {strongest:.3} of the fit's residual with the command's changes from that sample on, over {threshold:.3}): a closed loop; its feedback biases an open-loop fit (log open loop)"
        )
    })
}

#[cfg(test)]
mod held_tests {
    use super::held_at_limit;
    use crate::identify::linear_model::Series;

    /// A controller's output published every `period_s`, clamped at ±0.5 for the first
    /// third of the log, then moving (a new value each period).
    fn controller(period_s: f64) -> Series {
        let n = (30.0 / period_s) as usize;
        let changes = (0..n)
            .map(|k| {
                let t = k as f64 * period_s;
                let u = if t < 10.0 {
                    0.5
                } else {
                    0.3 * (0.7 * t).sin() + 0.001 * k as f64 % 0.05
                };
                (t, u.min(0.5))
            })
            .collect();
        let t_s: Vec<f64> = (0..1500).map(|k| k as f64 * 0.02).collect();
        let y = vec![0.0; t_s.len()];
        Series { t_s, y, changes }
    }

    #[test]
    fn a_saturated_controller_is_warned_at_50_and_at_20_hz() {
        for period in [0.02, 0.05] {
            let w = held_at_limit("linear", &[controller(period)]);
            assert!(
                w.as_deref().is_some_and(|w| w.contains("range limit")),
                "{period}: {w:?}"
            );
        }
    }

    #[test]
    fn a_step_test_of_held_levels_is_not() {
        // 24 levels held 1 s each, then the largest held 6 s (20 % of the log): a step test
        // at its largest amplitude, not a controller at its limit.
        let mut changes: Vec<(f64, f64)> =
            (0..24).map(|k| (k as f64, 0.1 + 0.01 * k as f64)).collect();
        changes.push((24.0, 0.5));
        let t_s: Vec<f64> = (0..1500).map(|k| k as f64 * 0.02).collect();
        let y = vec![0.0; t_s.len()];
        assert_eq!(held_at_limit("linear", &[Series { t_s, y, changes }]), None);
    }
}
