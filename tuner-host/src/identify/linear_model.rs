//! The `fopdt`/`sopdt` channel model in f64 for fitting — the same exact zero-order-hold
//! discretisation as `plant_model::Sopdt` (a second time constant of 0 is the FOPDT) — and
//! the equation-error (ARX) least squares that gives the output-error fit its start.

use super::log::SAMPLE_TIME_S;
use super::solve::solve_linear;

/// One channel: `y = K·e^{−θs}/((τ₁s+1)(τ₂s+1)) · (u + offset)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearModel {
    /// Static gain K.
    pub gain: f64,
    /// τ₁, s (> 0).
    pub time_constant_s: f64,
    /// τ₂, s (0 for the FOPDT).
    pub time_constant2_s: f64,
    /// θ in samples (fractions included).
    pub dead_time_samples: f64,
    /// Added to every logged command: the command at which the output rests is
    /// `−offset` (a driver's bias, a velocity loop's trim).
    pub input_offset: f64,
}

/// The exact update over a stretch of `h` s with a held input.
#[derive(Clone, Copy, Debug)]
struct Stretch {
    alpha1: f64,
    alpha2: f64,
    c: f64,
}

impl Stretch {
    fn new(h: f64, tau1: f64, tau2: f64) -> Self {
        let alpha1 = (-h / tau1).exp();
        let alpha2 = if tau2 > 0.0 { (-h / tau2).exp() } else { 0.0 };
        let c = if (tau1 - tau2).abs() <= 1e-9 * tau1 {
            h / tau1 * alpha1
        } else {
            tau1 * (alpha1 - alpha2) / (tau1 - tau2)
        };
        Self { alpha1, alpha2, c }
    }

    fn apply(&self, x: &mut f64, y: &mut f64, target: f64) {
        *y = self.alpha2 * *y + (1.0 - self.alpha2) * target + self.c * (*x - target);
        *x = self.alpha1 * *x + (1.0 - self.alpha1) * target;
    }
}

impl LinearModel {
    /// The simulated output for the commands `u`, `out[k]` for `k = 0..u.len()`: the log's
    /// convention (`out[0]` before any command, `out[k + 1]` after `u[k]`). The model
    /// starts at rest at the level `y0` (the log's first measurement): its state, and the
    /// inputs it had before the log, are those of a steady `y0`.
    pub fn simulate(&self, u: &[f64], y0: f64, out: &mut Vec<f64>) {
        out.clear();
        let theta = self.dead_time_samples.max(0.0);
        let whole = theta.floor();
        let fraction = theta - whole;
        let whole = whole as usize;
        let early = Stretch::new(
            fraction * SAMPLE_TIME_S,
            self.time_constant_s,
            self.time_constant2_s,
        );
        let late = Stretch::new(
            (1.0 - fraction) * SAMPLE_TIME_S,
            self.time_constant_s,
            self.time_constant2_s,
        );
        let before = if self.gain != 0.0 {
            y0 / self.gain
        } else {
            0.0
        };
        let input = |i: Option<usize>| {
            i.and_then(|i| u.get(i))
                .map_or(before, |v| v + self.input_offset)
        };
        let (mut x, mut y) = (y0, y0);
        out.push(y);
        for k in 0..u.len().saturating_sub(1) {
            if fraction > 0.0 {
                let held = input(k.checked_sub(whole + 1));
                early.apply(&mut x, &mut y, self.gain * held);
            }
            let held = input(k.checked_sub(whole));
            late.apply(&mut x, &mut y, self.gain * held);
            out.push(y);
        }
    }
}

/// One channel over one stretch of a log without gaps, at the log's own times (s): the
/// measurements `y` at `t_s`, and the command as its changes `(t, u)`, the first at or
/// before `t_s[0]` (a command holds until the next change, as the robot received it).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// Measurement times, increasing.
    pub t_s: Vec<f64>,
    /// Measurements.
    pub y: Vec<f64>,
    /// Command changes `(t, u)`, times increasing.
    pub changes: Vec<(f64, f64)>,
}

/// [`Stretch`]es by length: a log on a grid needs only a few lengths, so the exponentials
/// are computed once, not per step.
struct StretchCache {
    tau1: f64,
    tau2: f64,
    entries: [(u64, Stretch); 6],
    next: usize,
}

impl StretchCache {
    fn new(tau1: f64, tau2: f64) -> Self {
        let none = (u64::MAX, Stretch::new(0.0, tau1, tau2));
        Self {
            tau1,
            tau2,
            entries: [none; 6],
            next: 0,
        }
    }

    fn get(&mut self, h: f64) -> Stretch {
        let bits = h.to_bits();
        if let Some((_, s)) = self.entries.iter().find(|(b, _)| *b == bits) {
            return *s;
        }
        let s = Stretch::new(h, self.tau1, self.tau2);
        if let Some(slot) = self.entries.get_mut(self.next) {
            *slot = (bits, s);
        }
        self.next = (self.next + 1) % 6;
        s
    }
}

impl LinearModel {
    /// The exact continuous-time response at `series.t_s`: the model starts steady at
    /// `y0` (the inputs before the stretch are those of a steady `y0`), then each command
    /// acts `θ` later, held exactly from its own time, fractions of a sample included.
    /// Without `with_inputs` the commands count as 0: the part of the response that `y0`
    /// alone causes, so the best `y0` is a linear least squares.
    pub fn response(&self, series: &Series, y0: f64, with_inputs: bool, out: &mut Vec<f64>) {
        out.clear();
        let Some(&start) = series.t_s.first() else {
            return;
        };
        let theta = self.dead_time_samples.max(0.0) * SAMPLE_TIME_S;
        let target_of = |u: f64| {
            if with_inputs {
                self.gain * (u + self.input_offset)
            } else {
                0.0
            }
        };
        // The command at the start, then the changes after it, each θ later.
        let first = series
            .changes
            .iter()
            .take_while(|c| c.0 <= start)
            .count()
            .max(1);
        let at_start = series.changes.get(first - 1).map_or(0.0, |c| c.1);
        let events = std::iter::once((start + theta, target_of(at_start))).chain(
            series
                .changes
                .iter()
                .skip(first)
                .map(|&(t, u)| (t + theta, target_of(u))),
        );
        let mut events = events.peekable();
        let mut cache = StretchCache::new(self.time_constant_s, self.time_constant2_s);
        let (mut x, mut y, mut now, mut target) = (y0, y0, start, y0);
        for &t in &series.t_s {
            while let Some(&(te, next)) = events.peek().filter(|e| e.0 <= t) {
                if te > now {
                    cache.get(te - now).apply(&mut x, &mut y, target);
                    now = te;
                }
                target = next;
                events.next();
            }
            if t > now {
                cache.get(t - now).apply(&mut x, &mut y, target);
                now = t;
            }
            out.push(y);
        }
    }

    /// [`LinearModel::response`] from the `y0` that fits `series` best (least squares over
    /// its samples), and that `y0`. `scratch` is reused between calls.
    pub fn response_from_best_level(
        &self,
        series: &Series,
        out: &mut Vec<f64>,
        scratch: &mut Vec<f64>,
    ) -> f64 {
        self.response(series, 0.0, true, out);
        self.response(series, 1.0, false, scratch);
        let (num, den) = scratch
            .iter()
            .zip(out.iter())
            .zip(&series.y)
            .fold((0.0, 0.0), |(n, d), ((g, s), y)| {
                (n + g * (y - s), d + g * g)
            });
        let y0 = if den > 0.0 { num / den } else { 0.0 };
        for (s, g) in out.iter_mut().zip(scratch.iter()) {
            *s += y0 * g;
        }
        y0
    }
}

/// Equation-error fit of `y_{k+1} = a·y_k + b₁·u_{k−d} + b₂·u_{k−d−1} + e` for one whole
/// delay `d`: the FOPDT with `d + f` samples of dead time is exactly of this form (SPEC §7),
/// so its coefficients give K, τ, the fraction f and the offset in closed form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArxStart {
    /// The model read from the coefficients.
    pub model: LinearModel,
    /// Sum of squared equation errors.
    pub residual: f64,
}

/// [`ArxStart`] for every whole delay `0..=max_delay` on `u`, `y`, best first.
pub fn arx_scan(u: &[f64], y: &[f64], max_delay: usize) -> Vec<ArxStart> {
    let mut out: Vec<ArxStart> = (0..=max_delay).filter_map(|d| arx(u, y, d)).collect();
    out.sort_by(|a, b| a.residual.total_cmp(&b.residual));
    out
}

fn arx(u: &[f64], y: &[f64], d: usize) -> Option<ArxStart> {
    let n = u.len().min(y.len());
    let first = d + 1;
    if n < first + 10 {
        return None;
    }
    let mut ata = [[0.0_f64; 4]; 4];
    let mut atb = [0.0_f64; 4];
    let mut count = 0_usize;
    let rows = (first..n - 1).filter_map(|k| {
        Some((
            [*y.get(k)?, *u.get(k - d)?, *u.get(k - d - 1)?, 1.0],
            *y.get(k + 1)?,
        ))
    });
    for (phi, target) in rows.clone() {
        for (row, &pi) in ata.iter_mut().zip(&phi) {
            for (v, &pj) in row.iter_mut().zip(&phi) {
                *v += pi * pj;
            }
        }
        for (v, &pi) in atb.iter_mut().zip(&phi) {
            *v += pi * target;
        }
        count += 1;
    }
    if count < 10 {
        return None;
    }
    let theta = solve_linear(ata.iter().map(|r| r.to_vec()).collect(), atb.to_vec())?;
    let [a, b1, b2, e] = <[f64; 4]>::try_from(theta).ok()?;
    let residual: f64 = rows
        .map(|(phi, target)| {
            let predicted = a * phi[0] + b1 * phi[1] + b2 * phi[2] + e;
            (target - predicted).powi(2)
        })
        .sum();
    // A pole outside (0, 1) is no first-order lag; keep the start inside the model set.
    let a = a.clamp(1e-3, 0.9995);
    let b = b1 + b2;
    let gain = b / (1.0 - a);
    let tau = -SAMPLE_TIME_S / a.ln();
    // b₁ = K(1 − α), α = a^{1−f}.
    let fraction = if b.abs() > 0.0 {
        let alpha = 1.0 - (1.0 - a) * b1 / b;
        if alpha > a && alpha < 1.0 {
            (1.0 - alpha.ln() / a.ln()).clamp(0.0, 0.999)
        } else {
            0.0
        }
    } else {
        0.0
    };
    let offset = if b.abs() > 1e-12 { e / b } else { 0.0 };
    Some(ArxStart {
        model: LinearModel {
            gain,
            time_constant_s: tau,
            time_constant2_s: 0.0,
            dead_time_samples: d as f64 + fraction,
            input_offset: offset,
        },
        residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_continuous_response_on_the_grid_is_the_discrete_simulation() {
        let m = LinearModel {
            gain: 1.5,
            time_constant_s: 0.2,
            time_constant2_s: 0.07,
            dead_time_samples: 2.3,
            input_offset: 0.1,
        };
        let u: Vec<f64> = (0..300).map(|k| f64::from((k / 40) % 3) - 1.0).collect();
        let mut grid = Vec::new();
        m.simulate(&u, 0.3, &mut grid);
        let series = Series {
            t_s: (0..300).map(|k| k as f64 * SAMPLE_TIME_S).collect(),
            y: grid.clone(),
            changes: u
                .iter()
                .enumerate()
                .map(|(k, &v)| (k as f64 * SAMPLE_TIME_S, v))
                .collect(),
        };
        let mut out = Vec::new();
        m.response(&series, 0.3, true, &mut out);
        for (k, (a, b)) in grid.iter().zip(&out).enumerate() {
            assert!((a - b).abs() < 1e-9, "sample {k}: {a} vs {b}");
        }
        let mut scratch = Vec::new();
        let y0 = m.response_from_best_level(&series, &mut out, &mut scratch);
        assert!((y0 - 0.3).abs() < 1e-9, "{y0}");
    }

    #[test]
    fn arx_recovers_a_noise_free_fractional_fopdt_exactly() {
        let truth = LinearModel {
            gain: 2.0,
            time_constant_s: 0.3,
            time_constant2_s: 0.0,
            dead_time_samples: 3.4,
            input_offset: 0.0,
        };
        let u: Vec<f64> = (0..600)
            .map(|k| match (k / 60) % 4 {
                0 => 0.0,
                1 => 1.0,
                2 => -0.5,
                _ => 0.25,
            })
            .collect();
        let mut y = Vec::new();
        truth.simulate(&u, 0.0, &mut y);
        let best = arx_scan(&u, &y, 10)[0];
        assert!((best.model.gain - 2.0).abs() < 1e-6, "{best:?}");
        assert!((best.model.time_constant_s - 0.3).abs() < 1e-6, "{best:?}");
        assert!(
            (best.model.dead_time_samples - 3.4).abs() < 1e-6,
            "{best:?}"
        );
    }
}
