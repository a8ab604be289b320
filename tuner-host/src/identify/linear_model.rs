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
