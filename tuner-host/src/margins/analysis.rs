//! The margins of one loop `L = C·P` from its frequency response on a grid, refined.
//!
//! With `w = z⁻¹ = e^{−jθ}` and `L = N/D` (`N = N_c·N_p`, `D = D_c·D_p`, polynomials in
//! `w`), the closed loop's characteristic polynomial is `Q = D + N`; its poles are the
//! inverses of `Q`'s zeros, so the loop is stable exactly when `Q` has no zero in the
//! closed unit disk, i.e. when `Q(e^{jθ})` winds around 0 zero times as θ goes round
//! the circle (the argument principle). `Q` has real coefficients, so half the circle,
//! `θ ∈ [0, π]`, gives half the winding; it is counted in quarter turns between grid
//! points, a step that jumps two quadrants being split until it does not. `S = D/Q` and
//! `T = N/Q` need no division by `D`, which vanishes at `θ = 0` under integral action.

use super::complex::Complex;
use super::controller::ControllerPolynomials;
use super::plant_models::ChannelModel;

/// One grid point: `θ = ω·T` and `w = e^{−jθ}`.
#[derive(Clone, Copy, Debug)]
pub struct GridPoint {
    /// Normalised frequency, rad per sample.
    pub theta: f64,
    /// `e^{−jθ}`.
    pub w: Complex,
}

/// The grid: `θᵢ = π·(i/n)²`, dense at low frequencies (the first step is `π/n²`), the
/// last step `2π/n`.
pub fn grid(n: usize) -> Vec<GridPoint> {
    (0..=n)
        .map(|i| {
            let theta = std::f64::consts::PI * (i as f64 / n as f64).powi(2);
            GridPoint {
                theta,
                w: Complex::delay(theta),
            }
        })
        .collect()
}

/// The figures of one loop, `θ` in rad per sample (scaled to rad/s by the caller).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopFigures {
    /// Whether the closed loop is stable.
    pub stable: bool,
    /// The gain margin (a factor) and its `θ`; `inf` if the phase never crosses −180°
    /// (0 for an unstable loop).
    pub gain_margin: (f64, f64),
    /// The phase margin (rad, the phase followed from 0 Hz) and the crossover `θ`; `inf`
    /// if `|L|` never crosses 1 (`−inf` for an unstable loop).
    pub phase_margin: (f64, f64),
    /// The delay margin in samples (`PM/θ_c`, the smallest over crossovers).
    pub delay_margin: f64,
    /// `max |S|`, `max |T|`.
    pub ms: f64,
    /// See `ms`.
    pub mt: f64,
    /// The first `θ` at which `|T|` falls 3 dB under `|T(1)|`; `inf` if never.
    pub bandwidth: f64,
}

/// A plant channel: its model and its `(N_p, D_p)` on the grid.
#[derive(Clone, Debug)]
pub struct ChannelResponse {
    /// The model, for evaluations between grid points.
    pub model: ChannelModel,
    /// `(N_p(wᵢ), D_p(wᵢ))` on the grid.
    pub on_grid: Vec<(Complex, Complex)>,
}

impl ChannelResponse {
    /// `model` evaluated on `grid`.
    pub fn new(model: ChannelModel, grid: &[GridPoint]) -> Self {
        let on_grid = grid.iter().map(|g| model.at(g.w)).collect();
        Self { model, on_grid }
    }
}

impl ChannelModel {
    /// `(N_p(w), D_p(w))`.
    pub fn at(&self, w: Complex) -> (Complex, Complex) {
        (
            w.polynomial(&self.numerator),
            w.polynomial(&self.denominator),
        )
    }
}

/// The loop's `(N, D)` at `θ`, off the grid.
fn loop_at(plant: &ChannelModel, c: &ControllerPolynomials, theta: f64) -> (Complex, Complex) {
    let w = Complex::delay(theta);
    let (np, dp) = plant.at(w);
    let (nc, dc) = c.at(w);
    (nc * np, dc * dp)
}

fn norm2(z: Complex) -> f64 {
    z.re * z.re + z.im * z.im
}

/// `N·conj(D)`: `L` times the positive `|D|²`, so it has `L`'s phase and signs.
fn cross(n: Complex, d: Complex) -> Complex {
    Complex::new(n.re * d.re + n.im * d.im, n.im * d.re - n.re * d.im)
}

/// The quadrant of `z`, each a half-open quarter turn, counted anticlockwise: `[0, π/2)`,
/// `[π/2, π]`, `(π, 3π/2]`, `(3π/2, 2π)`.
fn quadrant(z: Complex) -> i32 {
    match (z.re > 0.0, z.im >= 0.0) {
        (true, true) => 0,
        (false, true) => 1,
        (false, false) => 2,
        (true, false) => 3,
    }
}

/// The quarter turns `Q` makes from `θa` to `θb`, split while a step jumps two quadrants;
/// `None` if that does not resolve (a zero of `Q` on the circle, or nearly).
fn quarters(
    plant: &ChannelModel,
    c: &ControllerPolynomials,
    (ta, qa): (f64, i32),
    (tb, qb): (f64, i32),
    depth: u32,
) -> Option<i32> {
    match (qb - qa).rem_euclid(4) {
        0 => Some(0),
        1 => Some(1),
        3 => Some(-1),
        _ if depth == 0 => None,
        _ => {
            let tm = 0.5 * (ta + tb);
            let (n, d) = loop_at(plant, c, tm);
            let qm = quadrant(n + d);
            Some(
                quarters(plant, c, (ta, qa), (tm, qm), depth - 1)?
                    + quarters(plant, c, (tm, qm), (tb, qb), depth - 1)?,
            )
        }
    }
}

/// The `θ` in `[a, b]` where `f` changes sign (given it does), by bisection.
fn root(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let fa_negative = f(a) < 0.0;
    for _ in 0..30 {
        let m = 0.5 * (a + b);
        if (f(m) < 0.0) == fa_negative {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The largest `f` on `[a, b]` near its grid maximum, by golden-section search.
fn peak(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    const R: f64 = 0.618_033_988_749_894_9;
    let (mut x1, mut x2) = (b - R * (b - a), a + R * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..30 {
        if f1 < f2 {
            a = x1;
            (x1, f1) = (x2, f2);
            x2 = a + R * (b - a);
            f2 = f(x2);
        } else {
            b = x2;
            (x2, f2) = (x1, f1);
            x1 = b - R * (b - a);
            f1 = f(x1);
        }
    }
    f1.max(f2).max(f(a)).max(f(b))
}

/// A gain crossover as the sweep found it: the grid index after it, and the loop's phase
/// at the grid point before it, followed continuously from 0 Hz and as `arg` gives it.
#[derive(Clone, Copy, Debug)]
struct GainCrossing {
    index: usize,
    before: Option<(f64, f64)>,
}

/// What one pass over the grid finds: the extremes and where the crossings lie.
#[derive(Default)]
struct Sweep {
    quarter_turns: i32,
    resolved: bool,
    ms: (f64, usize),
    mt: (f64, usize),
    gain_crossings: Vec<GainCrossing>,
    phase_crossings: Vec<usize>,
    bandwidth: Option<usize>,
    t0: f64,
    integrators: usize,
}

/// `x` folded into `(−π, π]`.
fn wrap(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let y = x.rem_euclid(TAU);
    if y > PI {
        y - TAU
    } else {
        y
    }
}

/// How many times `(1 − w)` divides the polynomial `p` (ascending powers of `w`): its
/// integrators, each a pole at `z = 1`.
fn integrators(p: &[f64]) -> usize {
    let mut q = p.to_vec();
    let mut count = 0;
    loop {
        let scale = q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let sum: f64 = q.iter().sum();
        if q.len() < 2 || scale == 0.0 || sum.abs() > 1e-9 * scale {
            return count;
        }
        // q = (1 − w)·r: r's coefficients are q's running sums.
        let mut acc = 0.0;
        q = q
            .iter()
            .take(q.len() - 1)
            .map(|c| {
                acc += c;
                acc
            })
            .collect();
        count += 1;
    }
}

/// The phase of `L` on its continuous branch at the lowest frequency: the one nearest
/// `−m·90°` for a loop with `m` integrators (`L ≈ K/(jθ)^m` there).
fn low_frequency_branch(arg: f64, integrators: usize) -> f64 {
    let target = -(integrators as f64) * std::f64::consts::FRAC_PI_2;
    arg + std::f64::consts::TAU * ((target - arg) / std::f64::consts::TAU).round()
}

fn sweep(grid: &[GridPoint], plant: &ChannelResponse, c: &ControllerPolynomials) -> Sweep {
    let mut s = Sweep {
        resolved: true,
        ..Sweep::default()
    };
    let (_, dc) = c.coefficients();
    let m = integrators(dc) + integrators(&plant.model.denominator);
    // The unwrapped and the wrapped phase of L at the previous point (none while L is 0
    // or infinite: θ = 0 under integral action).
    let mut phase: Option<(f64, f64)> = None;
    let mut previous: Option<(f64, i32, f64, Complex)> = None;
    for (i, (g, &(np, dp))) in grid.iter().zip(&plant.on_grid).enumerate() {
        let (nc, dc) = c.at(g.w);
        let (n, d) = (nc * np, dc * dp);
        let q = n + d;
        let (n2, d2, q2) = (norm2(n), norm2(d), norm2(q));
        let (s2, t2) = (d2 / q2, n2 / q2);
        let qd = quadrant(q);
        let l = cross(n, d);
        let magnitude = n2 - d2;
        if i == 0 {
            s.t0 = t2;
        }
        if s2 > s.ms.0 {
            s.ms = (s2, i);
        }
        if t2 > s.mt.0 {
            s.mt = (t2, i);
        }
        if s.bandwidth.is_none() && i > 0 && t2 < 0.5 * s.t0 {
            s.bandwidth = Some(i);
        }
        let before = phase;
        if norm2(l) > 0.0 {
            let arg = l.arg();
            phase = Some(match phase {
                Some((unwrapped, wrapped)) => (unwrapped + wrap(arg - wrapped), arg),
                None => (low_frequency_branch(arg, m), arg),
            });
        }
        if let Some((theta, q_prev, m_prev, l_prev)) = previous {
            match quarters(&plant.model, c, (theta, q_prev), (g.theta, qd), 16) {
                Some(turns) => s.quarter_turns += turns,
                None => s.resolved = false,
            }
            if (m_prev < 0.0) != (magnitude < 0.0) {
                s.gain_crossings.push(GainCrossing { index: i, before });
            }
            let negative = l.re < 0.0 || l_prev.re < 0.0;
            if i > 1 && negative && (l_prev.im < 0.0) != (l.im < 0.0) {
                s.phase_crossings.push(i);
            }
        }
        previous = Some((g.theta, qd, magnitude, l));
    }
    s.integrators = m;
    s
}

/// One loop `C·P` off the grid: the refinements between grid points.
struct Loop<'a> {
    grid: &'a [GridPoint],
    model: &'a ChannelModel,
    c: &'a ControllerPolynomials,
}

impl Loop<'_> {
    fn at(&self, theta: f64) -> (Complex, Complex) {
        loop_at(self.model, self.c, theta)
    }

    /// The grid step that ends at point `i`.
    fn span(&self, i: usize) -> (f64, f64) {
        let a = self.grid.get(i.saturating_sub(1)).map_or(0.0, |g| g.theta);
        let b = self.grid.get(i).map_or(a, |g| g.theta);
        (a, b)
    }

    /// The two grid steps either side of point `i`.
    fn around(&self, i: usize) -> (f64, f64) {
        let a = self.grid.get(i.saturating_sub(1)).map_or(0.0, |g| g.theta);
        let b = self
            .grid
            .get(i + 1)
            .or(self.grid.last())
            .map_or(a, |g| g.theta);
        (a, b)
    }

    fn s_at(&self, t: f64) -> f64 {
        let (n, d) = self.at(t);
        (norm2(d) / norm2(n + d)).sqrt()
    }

    fn t_at(&self, t: f64) -> f64 {
        let (n, d) = self.at(t);
        (norm2(n) / norm2(n + d)).sqrt()
    }

    /// The gain margin (a factor) and its `θ`. Stable: the gain increase that reaches
    /// instability first (crossings at which |L| > 1 are lower margins, of a loop stable
    /// only above some gain). Unstable: the smallest factor, under 1, the gain must shrink
    /// by.
    fn gain_margin(&self, phase_crossings: &[usize], stable: bool) -> (f64, f64) {
        let mut best = (f64::INFINITY, f64::INFINITY);
        let mut consider = |l: Complex, gm: f64, theta: f64| {
            if l.re < 0.0 && (gm > 1.0 || !stable) && gm < best.0 {
                best = (gm, theta);
            }
        };
        for &i in phase_crossings {
            let (a, b) = self.span(i);
            let theta = root(a, b, |t| {
                let (n, d) = self.at(t);
                cross(n, d).im
            });
            let (n, d) = self.at(theta);
            consider(cross(n, d), (norm2(d) / norm2(n)).sqrt(), theta);
        }
        // At the Nyquist frequency L is real: a loop whose phase reaches −180° only there
        // (no whole dead time) crosses at θ = π, where rounding leaves Im L without the
        // sign change the sweep looks for.
        let (n, d) = self.at(std::f64::consts::PI);
        consider(
            cross(n, d),
            (norm2(d) / norm2(n)).sqrt(),
            std::f64::consts::PI,
        );
        best
    }

    /// The phase margin (rad) and its crossover `θ`, the smallest over crossovers, and
    /// the delay margin (samples). The phase is followed continuously from 0 Hz, not
    /// folded into ±180°: a loop whose phase has turned past −180° at crossover (an
    /// unstable one) has a negative phase margin however far past it is. A stable loop's
    /// margins are folded into (−180°, 180°]: with several crossovers (a resonance) the
    /// unwrapped phase at a later one can be a whole turn off, and the delay that makes
    /// the loop unstable there turns the phase by (PM mod 360°), not by PM.
    fn phase_margin(
        &self,
        crossings: &[GainCrossing],
        integrators: usize,
        stable: bool,
    ) -> ((f64, f64), f64) {
        let mut best = (f64::INFINITY, f64::INFINITY);
        let mut delay_margin = f64::INFINITY;
        for crossing in crossings {
            let (a, b) = self.span(crossing.index);
            let theta = root(a, b, |t| {
                let (n, d) = self.at(t);
                norm2(n) - norm2(d)
            });
            let (n, d) = self.at(theta);
            let arg = cross(n, d).arg();
            let phase = match crossing.before {
                Some((unwrapped, wrapped)) => unwrapped + wrap(arg - wrapped),
                None => low_frequency_branch(arg, integrators),
            };
            let unwrapped = std::f64::consts::PI + phase;
            let tau = std::f64::consts::TAU;
            let pm = if stable {
                // (−π, π]: the folded angle of the same point.
                std::f64::consts::PI - (std::f64::consts::PI - unwrapped).rem_euclid(tau)
            } else {
                unwrapped
            };
            if pm < best.0 {
                best = (pm, theta);
            }
            delay_margin = delay_margin.min(unwrapped.rem_euclid(tau) / theta);
        }
        (best, delay_margin)
    }

    /// `max |S|` and `max |T|`, refined about their grid maxima.
    fn peaks(&self, s: &Sweep) -> (f64, f64) {
        let (a, b) = self.around(s.ms.1);
        let (c0, c1) = self.around(s.mt.1);
        (
            peak(a, b, |t| self.s_at(t)).max(s.ms.0.sqrt()),
            peak(c0, c1, |t| self.t_at(t)).max(s.mt.0.sqrt()),
        )
    }

    /// The first `θ` at which `|T|` falls 3 dB under `|T(1)|`.
    fn bandwidth(&self, s: &Sweep) -> f64 {
        let t0 = s.t0.sqrt();
        s.bandwidth.map_or(f64::INFINITY, |i| {
            let (a, b) = self.span(i);
            root(a, b, |t| self.t_at(t) - t0 / std::f64::consts::SQRT_2)
        })
    }
}

/// The figures of the loop `C·P` for the plant channel `plant`: one sweep of the grid,
/// then stability, the margins at the crossings, the peaks and the bandwidth, each
/// refined off the grid.
pub fn analyse(
    grid: &[GridPoint],
    plant: &ChannelResponse,
    c: &ControllerPolynomials,
) -> LoopFigures {
    let s = sweep(grid, plant, c);
    let lp = Loop {
        grid,
        model: &plant.model,
        c,
    };
    // The winding of the whole circle is twice that of the half: quarter turns / 2. The
    // Schur–Cohn test on the characteristic polynomial decides where it applies: the
    // sweep misreads a closed-loop pole a hair from the circle (a slow integral).
    let winding = s.resolved && s.quarter_turns == 0;
    let stable = schur_stable(&plant.model, c).unwrap_or(winding);
    let gain_margin = lp.gain_margin(&s.phase_crossings, stable);
    let (phase_margin, delay_margin) = lp.phase_margin(&s.gain_crossings, s.integrators, stable);
    // An unstable loop has no margins: no peaks, no delay margin, and gain and phase
    // margins that say how far past instability it is. A crossing at which it would look
    // stable (a well-damped crossover while the loop fails at high frequency, where the
    // gain margin shows it) is not a margin of this loop: 0 dB / 0°; none at all, −inf
    // (a gain factor of 0). So no figure of an unstable loop reads as a stable one's.
    let ((ms, mt), delay_margin, gain_margin, phase_margin) = if stable {
        (lp.peaks(&s), delay_margin, gain_margin, phase_margin)
    } else {
        let past = |(m, theta): (f64, f64), zero: f64, none: f64| {
            (if m.is_finite() { m.min(zero) } else { none }, theta)
        };
        (
            (f64::INFINITY, f64::INFINITY),
            0.0,
            past(gain_margin, 1.0, 0.0),
            past(phase_margin, 0.0, f64::NEG_INFINITY),
        )
    };
    LoopFigures {
        stable,
        gain_margin,
        phase_margin,
        delay_margin,
        ms,
        mt,
        bandwidth: lp.bandwidth(&s),
    }
}

/// The stride of [`quick_ms`]'s first pass over the grid.
const QUICK_STRIDE: usize = 8;

/// `max |S|` alone, for the `--max-ms` bound, without a function evaluated off the grid:
/// every 8th (`QUICK_STRIDE`) grid point, then up the grid from the largest to its local
/// maximum, refined by the parabola through it and its two neighbours; within 10 % of
/// `near` (the bound, where the decision is close) by [`analyse`]'s own golden-section
/// search instead. It says nothing of stability ([`quick_stable`] does).
///
/// It is [`analyse`]'s Ms within the grid's resolution (10⁻⁵ on a smooth peak) whenever
/// the largest grid point lies up the slope from the largest strided one; a peak narrower
/// than a stride could be missed, so the verdict recomputes the winner's Ms in full.
pub fn quick_ms(
    grid: &[GridPoint],
    plant: &ChannelResponse,
    c: &ControllerPolynomials,
    near: f64,
) -> f64 {
    let s2_at = |i: usize| {
        let (Some(g), Some(&(np, dp))) = (grid.get(i), plant.on_grid.get(i)) else {
            return 0.0;
        };
        let (nc, dc) = c.at(g.w);
        let (n, d) = (nc * np, dc * dp);
        norm2(d) / norm2(n + d)
    };
    let (mut value, mut i) = (0..grid.len())
        .step_by(QUICK_STRIDE)
        .map(|i| (s2_at(i), i))
        .fold(
            (0.0_f64, 0_usize),
            |best, x| if x.0 > best.0 { x } else { best },
        );
    // Up the slope, one grid point at a time, to the local maximum.
    let (mut below, mut above) = (s2_at(i.wrapping_sub(1)), s2_at(i + 1));
    while above > value || below > value {
        if above >= below {
            (below, value, i) = (value, above, i + 1);
            above = s2_at(i + 1);
        } else {
            (above, value, i) = (value, below, i - 1);
            below = s2_at(i.wrapping_sub(1));
        }
    }
    // Within 10 % of `near` (the bound) the decision is close: the full analysis's own
    // refinement, off the grid.
    if (value.sqrt() - near).abs() <= 0.1 * near {
        let lp = Loop {
            grid,
            model: &plant.model,
            c,
        };
        let (a, b) = lp.around(i);
        return peak(a, b, |t| lp.s_at(t)).max(value.sqrt());
    }
    // The parabola through the three points, in θ (the grid is not uniform).
    let theta = |i: usize| grid.get(i).map(|g| g.theta);
    let refined = match (theta(i.wrapping_sub(1)), theta(i), theta(i + 1)) {
        (Some(a), Some(b), Some(c)) => {
            let (fa, fb, fc) = (below.sqrt(), value.sqrt(), above.sqrt());
            // Divided differences: f ≈ fb + p·(x − b) + q·(x − a)(x − b)... its top.
            let (d1, d2) = ((fb - fa) / (b - a), (fc - fb) / (c - b));
            let q = (d2 - d1) / (c - a);
            if q < 0.0 {
                // f(x) = fa + d1·(x − a) + q·(x − a)(x − b); f'(x*) = 0.
                let x = 0.5 * (a + b) - d1 / (2.0 * q);
                fa + d1 * (x - a) + q * (x - a) * (x - b)
            } else {
                fb
            }
        }
        _ => value.sqrt(),
    };
    refined.max(value.sqrt())
}

/// Whether the closed loop is stable, for the `--max-ms` bound: the Schur–Cohn test, or
/// [`analyse`]'s when it cannot decide.
pub fn quick_stable(
    grid: &[GridPoint],
    plant: &ChannelResponse,
    c: &ControllerPolynomials,
) -> bool {
    schur_stable(&plant.model, c).unwrap_or_else(|| analyse(grid, plant, c).stable)
}

/// Whether `Q(w) = D_c·D_p + N_c·N_p` (in `w = z⁻¹`) has every zero outside the unit
/// circle, i.e. the closed loop every pole inside it, by the Schur–Cohn recursion on the
/// reversed polynomial; `None` for a degenerate polynomial (a zero leading coefficient
/// the recursion cannot step past).
pub fn schur_stable(plant: &ChannelModel, c: &ControllerPolynomials) -> Option<bool> {
    let (nc, dc) = c.coefficients();
    let mul = |a: &[f64], b: &[f64]| {
        let mut out = vec![0.0; a.len() + b.len()];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                if let Some(slot) = out.get_mut(i + j) {
                    *slot += x * y;
                }
            }
        }
        out
    };
    let (mut q, other) = (mul(dc, &plant.denominator), mul(nc, &plant.numerator));
    if other.len() > q.len() {
        q.resize(other.len(), 0.0);
    }
    for (slot, v) in q.iter_mut().zip(&other) {
        *slot += v;
    }
    let scale = q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    while q.last().is_some_and(|v| v.abs() <= 1e-14 * scale) {
        q.pop();
    }
    // The closed loop's polynomial in z: Q's coefficients reversed. Each step of the
    // recursion writes the next, one degree lower, into the other buffer (no allocation
    // per step: `--max-ms` runs this for every candidate).
    let mut a: Vec<f64> = q.into_iter().rev().collect();
    let mut b: Vec<f64> = Vec::with_capacity(a.len());
    while a.len() > 1 {
        let (first, last) = (*a.first()?, *a.last()?);
        if last == 0.0 {
            return None;
        }
        if first.abs() >= last.abs() {
            return Some(false);
        }
        let n = a.len() - 1;
        // b_k = last·a_{k+1} − first·a_{n−1−k}, k = 0..n.
        b.clear();
        b.extend(
            a.iter()
                .skip(1)
                .zip(a.iter().take(n).rev())
                .map(|(x, y)| last * x - first * y),
        );
        // Scaled back to a largest coefficient of 1: the products grow or shrink with
        // the degree (a dead time of 63 samples) past what an f64 holds.
        let m = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if !(m.is_finite() && m > 0.0) {
            return None;
        }
        let inverse = 1.0 / m;
        b.iter_mut().for_each(|v| *v *= inverse);
        std::mem::swap(&mut a, &mut b);
    }
    Some(true)
}
