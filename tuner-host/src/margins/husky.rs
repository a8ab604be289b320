//! The Husky's linearisation: its frequency response measured by small-signal simulation,
//! once per plant.
//!
//! The Husky is nonlinear (Coulomb and skid friction, effort clamps, encoder counts), so
//! it has margins only about an operating point. Those taken are the routes' own: every
//! (linear, angular) setpoint the train and test routes hold. At each, the efforts that
//! hold the plant there are found by a slow integral loop on the simulated plant; a copy
//! of the settled plant then gets a small effort step on one channel (the other
//! channel's effort held), and the difference of its measured output from an unpulsed
//! copy's, divided by the pulse, is that channel's impulse response (taken as the
//! differences of a step response, see `impulse`) from effort to
//! measurement: delay line and encoder averaging included. Its first [`TAPS`] samples
//! are the plant as a polynomial in `z⁻¹` (an FIR model). The simulated encoder is given
//! 10⁸ counts per metre and no noise, so that counts do not hide a small signal.
//! A setpoint the plant cannot hold without a side's effort at its limit (the test
//! route's 0.7 m/s with 0.7 rad/s) has no linear loop about it and is left out.

use super::plant_models::ChannelModel;
use pid_nostd::Twist;
use plant_model::{Husky, HuskyParams, Plant, Route, SensorNoise};

/// Samples of impulse response kept (5.12 s: the Husky's response has died out well
/// before; a test checks the tail).
pub const TAPS: usize = 256;

/// The effort step, small against the operating efforts and large against `f32`
/// rounding of the measured speed.
const PULSE: f32 = 0.02;

/// Samples the integral loop gets to settle on an operating point (40 s).
const SETTLE_SAMPLES: usize = 2000;

/// One operating point's model of each channel.
#[derive(Clone, Debug, PartialEq)]
pub struct OperatingPoint {
    /// The setpoint (m/s, rad/s) the plant was linearised about.
    pub setpoint: Twist<f32>,
    /// The efforts that hold it there.
    pub effort: Twist<f32>,
    /// Linear channel: effort to measured m/s.
    pub linear: ChannelModel,
    /// Angular channel: effort to measured rad/s.
    pub angular: ChannelModel,
}

/// The distinct (linear, angular) setpoints of the train and test routes, in order.
pub fn route_setpoints() -> Vec<Twist<f32>> {
    let mut out: Vec<Twist<f32>> = Vec::new();
    for route in [Route::train(), Route::test()] {
        for s in route.segments() {
            let point = Twist::new(s.linear, s.angular);
            if !out.contains(&point) {
                out.push(point);
            }
        }
    }
    out
}

/// The Husky of `params` with a fine, noiseless encoder.
fn fine(params: &HuskyParams) -> Result<Husky, String> {
    let mut params = *params;
    params.encoder_counts_per_m = 1e8;
    params.noise = SensorNoise::new(0.0, 0.0, 0);
    Husky::new(params).map_err(|e| format!("husky linearisation: {e}"))
}

/// The efforts holding `plant` at `setpoint`, the plant left there; `None` if a side's
/// effort reaches its limit on the way or the loop does not settle.
fn settle(plant: &mut Husky, setpoint: Twist<f32>) -> Option<Twist<f32>> {
    // Integral gains per sample well inside the loop's stability for the Husky's effort
    // to speed gains (about 1 m/s and 2 rad/s at full effort) and its delay.
    let (g_linear, g_angular) = (0.02, 0.01);
    let mut effort = Twist::new(0.0, 0.0);
    let mut y = Twist::new(0.0, 0.0);
    for _ in 0..SETTLE_SAMPLES {
        effort.linear += g_linear * (setpoint.linear - y.linear);
        effort.angular += g_angular * (setpoint.angular - y.angular);
        let (left, right) = Husky::side_efforts(effort);
        if left.abs() >= 0.99 || right.abs() >= 0.99 {
            return None;
        }
        y = plant.step(effort);
    }
    let close = |a: f32, b: f32| (a - b).abs() <= 1e-3 * b.abs().max(0.1);
    (close(y.linear, setpoint.linear) && close(y.angular, setpoint.angular)).then_some(effort)
}

/// The impulse response of `channel` (true: linear) about the settled `plant`, as the
/// differences of its step response: the plant's `f32` state settles into any of a band
/// of rounding-level equilibria, which after a pulse would leave a lasting offset (5 % of
/// the DC gain over the taps) but is a 10⁻⁴ error on a step's final value.
fn impulse(plant: &Husky, effort: Twist<f32>, linear: bool) -> ChannelModel {
    let (mut base, mut pulsed) = (*plant, *plant);
    let mut first = effort;
    if linear {
        first.linear += PULSE;
    } else {
        first.angular += PULSE;
    }
    let mut numerator = vec![0.0];
    let mut previous = 0.0;
    for _ in 0..TAPS {
        let y0 = base.step(effort);
        let y1 = pulsed.step(first);
        let (a, b) = if linear {
            (y0.linear, y1.linear)
        } else {
            (y0.angular, y1.angular)
        };
        let step = f64::from(b - a) / f64::from(PULSE);
        numerator.push(step - previous);
        previous = step;
    }
    // The taps after the response has died out (under 10⁻³ of its peak: rounding of the
    // simulation; the taps are differences of a step response, so dropping them moves
    // the DC gain by that rounding only) are dropped; every candidate's margins evaluate the rest.
    let peak = numerator.iter().fold(0.0_f64, |m, h| m.max(h.abs()));
    while numerator.len() > 2 && numerator.last().is_some_and(|h| h.abs() < 1e-3 * peak) {
        numerator.pop();
    }
    ChannelModel {
        numerator,
        denominator: vec![1.0],
    }
}

/// The linearisation of the Husky of `params` about every reachable route setpoint.
///
/// # Errors
/// The parameters are invalid, or no route setpoint is reachable.
pub fn linearise(params: &HuskyParams) -> Result<Vec<OperatingPoint>, String> {
    let mut points = Vec::new();
    for setpoint in route_setpoints() {
        let mut plant = fine(params)?;
        let Some(effort) = settle(&mut plant, setpoint) else {
            continue;
        };
        // Held at the found efforts a while, so the pulse starts from a steady state.
        for _ in 0..250 {
            plant.step(effort);
        }
        points.push(OperatingPoint {
            setpoint,
            effort,
            linear: impulse(&plant, effort, true),
            angular: impulse(&plant, effort, false),
        });
    }
    if points.is_empty() {
        return Err("husky linearisation: no route setpoint can be held with the efforts inside their limits".to_string());
    }
    Ok(points)
}
