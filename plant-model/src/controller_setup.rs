//! The controller setup each preset is tuned with: gains come from the tuner, everything
//! else from here, so that tuner, emitted file and firmware agree.

use crate::AnyPlant;
use pid_nostd::{AntiWindup, DerivativeOn, DualPidConfig, Gains, PidConfig};

/// Output limit of the textbook controller used on `morse-like`, `fopdt` and `sopdt`: wide enough
/// never to bind in a sane run (the morse-like output is a velocity *increment* per
/// sample; 10 m/s per sample is no limit at all), finite so validation passes.
pub const TEXTBOOK_OUTPUT_LIMIT: f32 = 10.0;

/// Low-pass time constant on the Husky's D term, s: two samples, which tames the
/// encoder's quantization steps without delaying the D term past the plant's 0.08 s.
pub const HUSKY_DERIVATIVE_FILTER_S: f32 = 0.04;

/// The setup of both loops for `preset`, with the given gains, at 50 Hz.
///
/// - `husky`: the firmware-grade controller. Output is motor effort in `[-1, 1]`,
///   D on measurement (no kick at the route's steps), D filtered with
///   [`HUSKY_DERIVATIVE_FILTER_S`], conditional anti-windup with the integrator limited
///   to the effort range.
/// - `morse-like`, `fopdt`, `sopdt`: the paper's textbook PID (`u = kp·e + ki·∫e + kd·de/dt`):
///   D on error, no filter, no anti-windup (the paper has none), output and integrator
///   limited to ±[`TEXTBOOK_OUTPUT_LIMIT`] only so that a diverging candidate stays finite.
pub fn default_controller(
    preset: &AnyPlant,
    gains_linear: Gains<f32>,
    gains_angular: Gains<f32>,
) -> DualPidConfig<f32> {
    match preset {
        AnyPlant::Husky(_) => DualPidConfig {
            linear: husky_loop(gains_linear),
            angular: husky_loop(gains_angular),
        },
        AnyPlant::MorseLike(_) | AnyPlant::Fopdt(_) | AnyPlant::Sopdt(_) => DualPidConfig {
            linear: textbook_loop(gains_linear),
            angular: textbook_loop(gains_angular),
        },
    }
}

/// One loop of the Husky's firmware-grade controller (see [`default_controller`]).
pub const fn husky_loop(gains: Gains<f32>) -> PidConfig<f32> {
    let mut config = PidConfig::new(gains, crate::SAMPLE_TIME_S, -1.0, 1.0);
    config.derivative_on = DerivativeOn::Measurement;
    config.derivative_filter_s = HUSKY_DERIVATIVE_FILTER_S;
    config.anti_windup = AntiWindup::Conditional;
    config
}

/// One loop of the paper's textbook PID (see [`default_controller`]).
pub const fn textbook_loop(gains: Gains<f32>) -> PidConfig<f32> {
    let mut config = PidConfig::new(
        gains,
        crate::SAMPLE_TIME_S,
        -TEXTBOOK_OUTPUT_LIMIT,
        TEXTBOOK_OUTPUT_LIMIT,
    );
    config.derivative_on = DerivativeOn::Error;
    config.derivative_filter_s = 0.0;
    config.anti_windup = AntiWindup::None;
    config
}
