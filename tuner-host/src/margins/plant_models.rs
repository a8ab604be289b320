//! Each linear preset's channel as the exact ratio of polynomials in `w = z⁻¹` its
//! simulator realises (plant-model `fopdt.rs`, `sopdt.rs`, `morse.rs`), computed in `f64`
//! from the same parameters.
//!
//! A dead time of `d + f` samples (`d` whole, `0 <= f < 1`) holds `u_{k−d−1}` over the
//! first `f·T` of a period and `u_{k−d}` over the rest: the fraction is one more term of
//! the numerator, so the whole channel, delay included, is rational and exact.

use plant_model::{FopdtParams, MorseLikeParams, SopdtParams, SAMPLE_TIME_S};

/// Dead times within this many samples of a whole number are whole (plant-model
/// `dead_time.rs` uses the same tolerance).
const WHOLE_SAMPLE_TOLERANCE: f64 = 1e-4;

/// One channel's plant, `P(w) = numerator(w)/denominator(w)`, ascending powers of `w`.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelModel {
    /// Numerator coefficients (the dead time is its leading zeros).
    pub numerator: Vec<f64>,
    /// Denominator coefficients, the first 1.
    pub denominator: Vec<f64>,
}

/// `(whole, fraction)` samples of `dead_time_s`, as the simulator splits it.
fn dead_time(dead_time_s: f32) -> (usize, f64) {
    let samples = f64::from(dead_time_s) / f64::from(SAMPLE_TIME_S);
    let nearest = samples.round();
    if (samples - nearest).abs() <= WHOLE_SAMPLE_TOLERANCE {
        (nearest.max(0.0) as usize, 0.0)
    } else {
        let floor = samples.floor();
        (floor.max(0.0) as usize, samples - floor)
    }
}

/// `leading` zeros, then `tail`.
fn delayed(leading: usize, tail: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; leading];
    out.extend_from_slice(tail);
    out
}

impl ChannelModel {
    /// `y_{k+1} = a·y_k + K·(1 − α)·u_{k−d} + K·(α − a)·u_{k−d−1}` (fopdt.rs).
    pub fn fopdt(p: &FopdtParams) -> Self {
        let t = f64::from(SAMPLE_TIME_S);
        let (k, tau) = (f64::from(p.gain), f64::from(p.time_constant_s));
        let (d, f) = dead_time(p.dead_time_s);
        let a = (-t / tau).exp();
        let alpha = (-(1.0 - f) * t / tau).exp();
        let numerator = if f > 0.0 {
            delayed(d + 1, &[k * (1.0 - alpha), k * (alpha - a)])
        } else {
            delayed(d + 1, &[k * (1.0 - a)])
        };
        Self {
            numerator,
            denominator: vec![1.0, -a],
        }
    }

    /// Two lags in series, state `(x, y)`, one or two exact stretches per period
    /// (sopdt.rs): `s_{k+1} = A·s_k + B₀·u_{k−d} + B₁·u_{k−d−1}`, `y = s₂`.
    pub fn sopdt(p: &SopdtParams) -> Self {
        let t = f64::from(SAMPLE_TIME_S);
        let (d, f) = dead_time(p.dead_time_s);
        let (tau1, tau2) = (f64::from(p.time_constant_s), f64::from(p.time_constant2_s));
        let k = f64::from(p.gain);
        let late = Stretch::new((1.0 - f) * t, tau1, tau2);
        let (a, b1) = if f > 0.0 {
            let early = Stretch::new(f * t, tau1, tau2);
            (late.a.times(&early.a), late.a.apply(early.b))
        } else {
            (late.a, [0.0, 0.0])
        };
        let b0 = late.b;
        // C·adj(zI − A)·b / det(zI − A) with C = [0 1], divided through by z².
        let n = |b: [f64; 2]| [b[1], a.0[1][0] * b[0] - a.0[0][0] * b[1]];
        let (n0, n1) = (n(b0), n(b1));
        let tail = [k * n0[0], k * (n0[1] + n1[0]), k * n1[1]];
        let trace = a.0[0][0] + a.0[1][1];
        let det = a.0[0][0] * a.0[1][1] - a.0[0][1] * a.0[1][0];
        Self {
            numerator: delayed(d + 1, &tail),
            denominator: vec![1.0, -trace, det],
        }
    }

    /// The accumulated command `c_k = c_{k−1} + u_k`, `d` samples of extra delay, then
    /// `v_{k+1} = v_k + α·(c_{k−d} − v_k)` (morse.rs); its acceleration limit is a
    /// nonlinearity this linear model leaves out.
    pub fn morse_like(p: &MorseLikeParams) -> Self {
        let t = f64::from(SAMPLE_TIME_S);
        let lag = f64::from(p.lag_time_constant_s);
        let alpha = if lag > 0.0 {
            1.0 - (-t / lag).exp()
        } else {
            1.0
        };
        let d = usize::from(p.extra_delay_samples);
        Self {
            numerator: delayed(d + 1, &[alpha]),
            denominator: vec![1.0, -(2.0 - alpha), 1.0 - alpha],
        }
    }

    /// The number of whole samples before the first non-zero numerator term.
    pub fn delay_samples(&self) -> usize {
        self.numerator.iter().take_while(|&&c| c == 0.0).count()
    }
}

/// A 2×2 matrix.
#[derive(Clone, Copy, Debug)]
struct Matrix([[f64; 2]; 2]);

impl Matrix {
    fn times(&self, o: &Matrix) -> Matrix {
        let (a, b) = (self.0, o.0);
        Matrix([
            [
                a[0][0] * b[0][0] + a[0][1] * b[1][0],
                a[0][0] * b[0][1] + a[0][1] * b[1][1],
            ],
            [
                a[1][0] * b[0][0] + a[1][1] * b[1][0],
                a[1][0] * b[0][1] + a[1][1] * b[1][1],
            ],
        ])
    }

    fn apply(&self, v: [f64; 2]) -> [f64; 2] {
        let a = self.0;
        [
            a[0][0] * v[0] + a[0][1] * v[1],
            a[1][0] * v[0] + a[1][1] * v[1],
        ]
    }
}

/// One stretch of `h` seconds with the input held: `s ← A·s + b·(K·u)` (sopdt.rs
/// `Stretch::apply`: `y ← α₂·y + (1 − α₂)·t + c·(x − t)`, `x ← α₁·x + (1 − α₁)·t`).
struct Stretch {
    a: Matrix,
    b: [f64; 2],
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
        Self {
            a: Matrix([[alpha1, 0.0], [c, alpha2]]),
            b: [1.0 - alpha1, 1.0 - alpha2 - c],
        }
    }
}
