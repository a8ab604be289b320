//! The two minimisers the fits use: Levenberg–Marquardt on a residual vector (smooth
//! linear-model fits) and Nelder–Mead on a cost (the Husky's quantized, piecewise-flat
//! output, where finite differences see steps, not slopes). Both deterministic.

/// A parameter's allowed interval; the solvers clamp every trial point into it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    /// Lowest value.
    pub lo: f64,
    /// Highest value.
    pub hi: f64,
}

impl Bound {
    /// `[lo, hi]`.
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    fn clamp(&self, x: f64) -> f64 {
        if x.is_nan() {
            self.lo
        } else {
            x.clamp(self.lo, self.hi)
        }
    }
}

fn sum_of_squares(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Solves `a · x = b` (`a` as rows) by Gaussian elimination with partial pivoting;
/// `None` when singular or not square.
pub fn solve_linear(mut a: Vec<Vec<f64>>, b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    if a.len() != n || a.iter().any(|row| row.len() != n) {
        return None;
    }
    // Augment each row with its right-hand side.
    for (row, v) in a.iter_mut().zip(b) {
        row.push(v);
    }
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| {
            let at = |r: usize| {
                a.get(r)
                    .and_then(|row| row.get(col))
                    .map_or(0.0, |v| v.abs())
            };
            at(i).total_cmp(&at(j))
        })?;
        a.swap(col, pivot);
        let (done, rest) = a.split_at_mut(col + 1);
        let pivot_row = done.last()?;
        let p = *pivot_row.get(col)?;
        if p.is_nan() || p.abs() <= 1e-300 {
            return None;
        }
        for row in rest {
            let factor = row.get(col).copied().unwrap_or(0.0) / p;
            for (x, &y) in row.iter_mut().zip(pivot_row).skip(col) {
                *x -= factor * y;
            }
        }
    }
    let mut x = vec![0.0; n];
    for (i, row) in a.iter().enumerate().rev() {
        let tail: f64 = row
            .iter()
            .zip(&x)
            .skip(i + 1)
            .take(n - i - 1)
            .map(|(a, x)| a * x)
            .sum();
        let rhs = row.get(n).copied().unwrap_or(0.0);
        let diagonal = row.get(i).copied().unwrap_or(0.0);
        if let Some(slot) = x.get_mut(i) {
            *slot = (rhs - tail) / diagonal;
        }
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Levenberg–Marquardt (Marquardt's diagonal scaling) with central-difference
/// Jacobians: minimises `Σ r(p)²` from `start` within `bounds`; `steps[i]` is the
/// difference step of parameter `i`. Returns the best point and its cost.
pub fn levenberg_marquardt<F>(
    start: &[f64],
    bounds: &[Bound],
    steps: &[f64],
    max_iterations: usize,
    mut residuals: F,
) -> (Vec<f64>, f64)
where
    F: FnMut(&[f64], &mut Vec<f64>),
{
    let clamp = |p: &mut [f64]| {
        for (v, b) in p.iter_mut().zip(bounds) {
            *v = b.clamp(*v);
        }
    };
    let mut p = start.to_vec();
    clamp(&mut p);
    let mut r = Vec::new();
    residuals(&p, &mut r);
    let mut cost = sum_of_squares(&r);
    let mut lambda = 1e-3;
    let mut plus = Vec::new();
    for _ in 0..max_iterations {
        let jacobian = jacobian(&p, bounds, steps, r.len(), &mut residuals);
        // Normal equations JᵀJ δ = −Jᵀr.
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let jtj: Vec<Vec<f64>> = jacobian
            .iter()
            .map(|a| jacobian.iter().map(|b| dot(a, b)).collect())
            .collect();
        let jtr: Vec<f64> = jacobian.iter().map(|a| -dot(a, &r)).collect();
        let mut improved = false;
        for _ in 0..12 {
            let damped: Vec<Vec<f64>> = jtj
                .iter()
                .enumerate()
                .map(|(i, row)| {
                    let mut row = row.clone();
                    if let Some(d) = row.get_mut(i) {
                        *d += lambda * d.max(1e-12);
                    }
                    row
                })
                .collect();
            let Some(delta) = solve_linear(damped, jtr.clone()) else {
                lambda *= 10.0;
                continue;
            };
            let mut trial: Vec<f64> = p.iter().zip(&delta).map(|(a, d)| a + d).collect();
            clamp(&mut trial);
            residuals(&trial, &mut plus);
            let trial_cost = sum_of_squares(&plus);
            if trial_cost < cost {
                let gain = (cost - trial_cost) / cost.max(f64::MIN_POSITIVE);
                p = trial;
                std::mem::swap(&mut r, &mut plus);
                cost = trial_cost;
                lambda = (lambda / 3.0).max(1e-9);
                improved = gain > 1e-10;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    (p, cost)
}

/// Central-difference Jacobian of `residuals` at `p` (rows per parameter), each trial
/// point clamped into `bounds`; `n` residuals.
pub fn jacobian<F>(
    p: &[f64],
    bounds: &[Bound],
    steps: &[f64],
    n: usize,
    residuals: &mut F,
) -> Vec<Vec<f64>>
where
    F: FnMut(&[f64], &mut Vec<f64>),
{
    let clamp = |p: &mut [f64]| {
        for (v, b) in p.iter_mut().zip(bounds) {
            *v = b.clamp(*v);
        }
    };
    let (mut plus, mut minus) = (Vec::new(), Vec::new());
    let mut out = Vec::with_capacity(p.len());
    for (i, step) in steps.iter().enumerate().take(p.len()) {
        let mut hi = p.to_vec();
        let mut lo = p.to_vec();
        if let (Some(h), Some(l)) = (hi.get_mut(i), lo.get_mut(i)) {
            *h += step;
            *l -= step;
        }
        clamp(&mut hi);
        clamp(&mut lo);
        let width = hi.get(i).zip(lo.get(i)).map_or(0.0, |(h, l)| h - l);
        residuals(&hi, &mut plus);
        residuals(&lo, &mut minus);
        out.push(if width > 0.0 {
            plus.iter()
                .zip(&minus)
                .map(|(a, b)| (a - b) / width)
                .collect()
        } else {
            vec![0.0; n]
        });
    }
    out
}

/// The diagonal of `(JᵀJ)⁻¹` for the Jacobian `j` (rows per parameter): times the
/// residual variance, each parameter's variance. `None` when `JᵀJ` is singular.
pub fn inverse_normal_diagonal(j: &[Vec<f64>]) -> Option<Vec<f64>> {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let jtj: Vec<Vec<f64>> = j
        .iter()
        .map(|a| j.iter().map(|b| dot(a, b)).collect())
        .collect();
    (0..j.len())
        .map(|i| {
            let unit: Vec<f64> = (0..j.len())
                .map(|k| if k == i { 1.0 } else { 0.0 })
                .collect();
            solve_linear(jtj.clone(), unit).and_then(|x| x.get(i).copied())
        })
        .collect()
}

/// Nelder–Mead (the standard coefficients 1, 2, ½, ½) from `start` with initial simplex
/// steps `scale`, within `bounds`, for at most `max_evaluations` costs. Returns the best
/// point and its cost.
pub fn nelder_mead<F>(
    start: &[f64],
    scale: &[f64],
    bounds: &[Bound],
    max_evaluations: usize,
    mut cost: F,
) -> (Vec<f64>, f64)
where
    F: FnMut(&[f64]) -> f64,
{
    let mut eval = |mut p: Vec<f64>| -> (Vec<f64>, f64) {
        for (v, b) in p.iter_mut().zip(bounds) {
            *v = b.clamp(*v);
        }
        let c = cost(&p);
        (p, if c.is_nan() { f64::INFINITY } else { c })
    };
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![eval(start.to_vec())];
    for (i, s) in scale.iter().enumerate().take(start.len()) {
        let mut v = start.to_vec();
        if let Some(x) = v.get_mut(i) {
            *x += s;
        }
        simplex.push(eval(v));
    }
    let n = simplex.len() - 1;
    let mut used = simplex.len();
    while used < max_evaluations && n > 0 {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (Some(best), Some(second_worst), Some(worst)) = (
            simplex.first().cloned(),
            simplex.get(n - 1).map(|v| v.1),
            simplex.last().cloned(),
        ) else {
            break;
        };
        if (worst.1 - best.1).abs() <= 1e-12 * best.1.abs().max(1e-300) {
            break;
        }
        let mut centroid = vec![0.0; start.len()];
        for (p, _) in simplex.iter().take(n) {
            for (c, v) in centroid.iter_mut().zip(p) {
                *c += v / n as f64;
            }
        }
        let towards = |t: f64| -> Vec<f64> {
            centroid
                .iter()
                .zip(&worst.0)
                .map(|(c, w)| c + t * (w - c))
                .collect()
        };
        let reflected = eval(towards(-1.0));
        used += 1;
        let replacement = if reflected.1 < best.1 {
            let expanded = eval(towards(-2.0));
            used += 1;
            Some(if expanded.1 < reflected.1 {
                expanded
            } else {
                reflected
            })
        } else if reflected.1 < second_worst {
            Some(reflected)
        } else {
            let t = if reflected.1 < worst.1 { -0.5 } else { 0.5 };
            let contracted = eval(towards(t));
            used += 1;
            (contracted.1 < worst.1.min(reflected.1)).then_some(contracted)
        };
        match replacement {
            Some(v) => {
                if let Some(last) = simplex.last_mut() {
                    *last = v;
                }
            }
            None => {
                for vertex in simplex.iter_mut().skip(1) {
                    let v: Vec<f64> = best
                        .0
                        .iter()
                        .zip(&vertex.0)
                        .map(|(b, x)| b + 0.5 * (x - b))
                        .collect();
                    *vertex = eval(v);
                    used += 1;
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex
        .into_iter()
        .next()
        .unwrap_or_else(|| (start.to_vec(), f64::INFINITY))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_find_the_minimum_of_rosenbrock() {
        let bounds = [Bound::new(-5.0, 5.0); 2];
        let (p, cost) = levenberg_marquardt(&[-1.2, 1.0], &bounds, &[1e-7; 2], 200, |p, r| {
            r.clear();
            r.push(10.0 * (p[1] - p[0] * p[0]));
            r.push(1.0 - p[0]);
        });
        assert!(cost < 1e-12 && (p[0] - 1.0).abs() < 1e-5, "{p:?} {cost}");
        let (p, cost) = nelder_mead(&[-1.2, 1.0], &[0.5, 0.5], &bounds, 2000, |p| {
            (100.0 * (p[1] - p[0] * p[0]).powi(2)) + (1.0 - p[0]).powi(2)
        });
        assert!(cost < 1e-8 && (p[0] - 1.0).abs() < 1e-3, "{p:?} {cost}");
    }

    #[test]
    fn linear_solve_refuses_a_singular_matrix() {
        assert_eq!(
            solve_linear(vec![vec![1.0, 2.0], vec![2.0, 4.0]], vec![1.0, 2.0]),
            None
        );
        let x =
            solve_linear(vec![vec![0.0, 1.0], vec![2.0, 0.0]], vec![3.0, 4.0]).expect("regular");
        assert_eq!(x, vec![2.0, 3.0]);
    }
}
