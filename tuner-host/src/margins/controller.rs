//! The feedback path of `pid_nostd`'s own discretisation, as a ratio of polynomials in
//! `w = z⁻¹`: what the controller does to the measurement, in its linear range.
//!
//! `Pid::update` computes, per sample `k` (pid-nostd `update.rs`, `coefficients.rs`):
//! - P: `kp·(b·r − y)`;
//! - I: the integral that enters the output is the sum of the *previous* errors,
//!   `I_k = I_{k−1} + ki·h·e_{k−1}`, so `ki·h·w/(1 − w)`;
//! - D: `D_k = ad·D_{k−1} + bd·(x_k − x_{k−1})` with `ad = Tf/(Tf + h)`,
//!   `bd = kd/(Tf + h)` and `x = −y` (on measurement) or `r − y` (on error): the same
//!   `bd·(1 − w)/(1 − ad·w)` from `−y` either way.
//!
//! So from `−y` to the output `C = kp + ki·h·w/(1 − w) + bd·(1 − w)/(1 − ad·w)`; the
//! setpoint weight, the feed-forward and the D-on choice act on the setpoint path only,
//! which margins are not about. Output limits, integrator limits, the slew limit and the
//! anti-windup act only at a limit: outside the linear model (see docs/margins.md). In
//! velocity form the output is accumulated before the plant: one more `1/(1 − w)`.

use super::complex::Complex;
use pid_nostd::PidConfig;

/// How the controller's output reaches the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoopForm {
    /// The PID output is the plant's input (effort, duty, torque).
    Effort,
    /// The PID output is added to a command, `c_k = c_{k−1} + u_k`, which is the plant's
    /// input.
    Velocity,
}

/// `C(w) = numerator(w)/denominator(w)`, coefficients in ascending powers of `w = z⁻¹`
/// (at most degree 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerPolynomials {
    numerator: [f64; 4],
    denominator: [f64; 4],
}

impl ControllerPolynomials {
    /// The numerator and denominator coefficients in `z⁻¹`, ascending.
    pub fn coefficients(&self) -> (&[f64; 4], &[f64; 4]) {
        (&self.numerator, &self.denominator)
    }
}

/// `a·b` for polynomials whose product has degree 3 at most.
fn times(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            if let Some(slot) = out.get_mut(i + j) {
                *slot += x * y;
            }
        }
    }
    out
}

fn plus(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

const ONE: [f64; 4] = [1.0, 0.0, 0.0, 0.0];
const DIFFERENCE: [f64; 4] = [1.0, -1.0, 0.0, 0.0];

impl ControllerPolynomials {
    /// The feedback path of `config` (its gains, sample time and D filter) in `form`.
    ///
    /// The coefficients are those `Pid::new` precomputes, in `f64`. An absent term
    /// (`ki = 0`, `kd = 0`) leaves its pole out, so no pole and zero cancel on the unit
    /// circle.
    pub fn new(config: &PidConfig<f32>, form: LoopForm) -> Self {
        let h = f64::from(config.sample_time_s);
        let tf = f64::from(config.derivative_filter_s).max(0.0);
        let kp = f64::from(config.gains.kp);
        let bi = f64::from(config.gains.ki) * h;
        let bd = f64::from(config.gains.kd) / (tf + h);
        let ad = tf / (tf + h);
        let integral = if bi != 0.0 { DIFFERENCE } else { ONE };
        let filter = if bd != 0.0 { [1.0, -ad, 0.0, 0.0] } else { ONE };
        let mut numerator = times(&[kp, 0.0, 0.0, 0.0], &times(&integral, &filter));
        if bi != 0.0 {
            numerator = plus(&numerator, &times(&[0.0, bi, 0.0, 0.0], &filter));
        }
        if bd != 0.0 {
            numerator = plus(&numerator, &times(&[bd, -bd, 0.0, 0.0], &integral));
        }
        let mut denominator = times(&integral, &filter);
        if form == LoopForm::Velocity {
            denominator = times(&denominator, &DIFFERENCE);
        }
        Self {
            numerator,
            denominator,
        }
    }

    /// Whether the controller does nothing (all gains 0): no loop to have margins.
    pub fn is_zero(&self) -> bool {
        self.numerator.iter().all(|&c| c == 0.0)
    }

    /// `(numerator(w), denominator(w))`.
    #[inline]
    pub fn at(&self, w: Complex) -> (Complex, Complex) {
        (
            w.polynomial(&self.numerator),
            w.polynomial(&self.denominator),
        )
    }

    /// The numerator's coefficients (ascending powers of `w`).
    pub fn numerator(&self) -> &[f64; 4] {
        &self.numerator
    }

    /// The denominator's coefficients (ascending powers of `w`).
    pub fn denominator(&self) -> &[f64; 4] {
        &self.denominator
    }
}
