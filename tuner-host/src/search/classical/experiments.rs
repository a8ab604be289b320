//! The plant experiments of the classical rules: the relay feedback test and the
//! open-loop step test with its FOPDT (or integrating) fit, one channel at a time.

use crate::genome::Channel;
use pid_nostd::Twist;
use plant_model::{AnyPlant, Plant, SAMPLE_TIME_S};

pub(super) const DT: f64 = SAMPLE_TIME_S as f64;

/// Relay amplitudes (effort or command units) per channel, and experiment lengths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExperimentSettings {
    /// Relay amplitude / step size on the linear channel.
    pub linear_amplitude: f32,
    /// Relay amplitude / step size on the angular channel (turning needs more effort).
    pub angular_amplitude: f32,
    /// Samples of a relay experiment (the second half is analysed).
    pub relay_samples: usize,
    /// Samples of a step experiment (the last fifth gives the final value).
    pub step_samples: usize,
}

impl Default for ExperimentSettings {
    fn default() -> Self {
        Self {
            linear_amplitude: 0.5,
            angular_amplitude: 0.8,
            relay_samples: 600,
            step_samples: 250,
        }
    }
}

impl ExperimentSettings {
    fn amplitude(&self, channel: Channel) -> f32 {
        match channel {
            Channel::Linear => self.linear_amplitude,
            Channel::Angular => self.angular_amplitude,
        }
    }
}

fn command(channel: Channel, u: f32) -> Twist<f32> {
    match channel {
        Channel::Linear => Twist::new(u, 0.0),
        Channel::Angular => Twist::new(0.0, u),
    }
}

fn measured(channel: Channel, y: Twist<f32>) -> f64 {
    f64::from(match channel {
        Channel::Linear => y.linear,
        Channel::Angular => y.angular,
    })
}

/// What a relay experiment measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UltimatePoint {
    /// Ultimate gain K_u = 4d/(πa).
    pub gain: f64,
    /// Ultimate period T_u, s (mean of the limit cycle's periods).
    pub period_s: f64,
}

/// The relay experiment on `channel` around setpoint 0, from rest.
///
/// # Errors
/// No sustained oscillation in the second half of the experiment.
pub fn relay_experiment(
    plant: &AnyPlant,
    channel: Channel,
    settings: &ExperimentSettings,
) -> Result<UltimatePoint, String> {
    let mut plant = *plant;
    plant.reset();
    let d = settings.amplitude(channel);
    let (mut y, mut u) = (0.0_f64, d);
    let mut switches = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let half = settings.relay_samples / 2;
    for k in 0..settings.relay_samples {
        // Ideal relay on the error 0 − y; at exactly 0 it holds its last output, so the
        // encoder's quantization cannot make it chatter.
        let next = if y < 0.0 {
            d
        } else if y > 0.0 {
            -d
        } else {
            u
        };
        if k >= half {
            if next > 0.0 && u < 0.0 {
                switches.push(k as f64 * DT);
            }
            lo = lo.min(y);
            hi = hi.max(y);
        }
        u = next;
        y = measured(channel, plant.step(command(channel, u)));
    }
    let periods = switches.windows(2).filter_map(|w| match w {
        [a, b] => Some(b - a),
        _ => None,
    });
    let (sum, count) = periods.fold((0.0, 0usize), |(s, n), p| (s + p, n + 1));
    let amplitude = (hi - lo) / 2.0;
    if count < 2 || !(amplitude > 0.0 && amplitude.is_finite()) {
        return Err(format!(
            "ziegler-nichols: no limit cycle on the {} channel of {} with relay amplitude {d}",
            channel.name(),
            plant.name()
        ));
    }
    Ok(UltimatePoint {
        gain: 4.0 * f64::from(d) / (std::f64::consts::PI * amplitude),
        period_s: sum / count as f64,
    })
}

/// A first-order-plus-dead-time model `K·e^{−θs}/(τs + 1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FopdtModel {
    /// Static gain K.
    pub gain: f64,
    /// Time constant τ, s.
    pub time_constant_s: f64,
    /// Dead time θ, s.
    pub dead_time_s: f64,
}

/// An integrating model `k′·e^{−θs}/s`: the output's slope per unit of a constant input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratingModel {
    /// k′: output slope per unit input, 1/s (output units per input unit per second).
    pub slope_gain: f64,
    /// Dead time θ, s: where the ramp's asymptote crosses 0 (delays and short lags lumped).
    pub dead_time_s: f64,
}

/// What a step test found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepModel {
    /// The response settled: a first-order-plus-dead-time fit.
    SelfRegulating(FopdtModel),
    /// The response kept rising at a steady slope: an integrating fit.
    Integrating(IntegratingModel),
}

/// The open-loop step response on `channel` from rest: `y_0 = 0` then `samples` samples.
fn step_response(plant: &AnyPlant, channel: Channel, u: f32, samples: usize) -> Vec<f64> {
    let mut plant = *plant;
    plant.reset();
    let mut ys = Vec::with_capacity(samples + 1);
    ys.push(0.0);
    for _ in 0..samples {
        ys.push(measured(channel, plant.step(command(channel, u))));
    }
    ys
}

/// Least-squares line `y = slope·t + intercept` through the samples `from..` of `ys`
/// (sample k at t = k·DT); `None` with fewer than two samples or a non-finite fit.
fn line_fit(ys: &[f64], from: usize) -> Option<(f64, f64)> {
    let (mut n, mut st, mut sy, mut stt, mut sty) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, y) in ys.iter().enumerate().skip(from) {
        let t = k as f64 * DT;
        n += 1.0;
        st += t;
        sy += y;
        stt += t * t;
        sty += t * y;
    }
    let denominator = n * stt - st * st;
    if n < 2.0 || denominator.abs() < 1e-15 {
        return None;
    }
    let slope = (n * sty - st * sy) / denominator;
    let intercept = (sy - slope * st) / n;
    (slope.is_finite() && intercept.is_finite()).then_some((slope, intercept))
}

/// The slope of the last fifth of a step response against its mean slope since the step:
/// near 0 for a response that settled, near 1 (or above, with dead time) for a ramp.
/// A first-order response still rising at its end has `x·e^{−x}/(1 − e^{−x})` with
/// x = T/τ: 0.3 for τ = 2 s after 5 s, but 0.77 for τ = 10 s, so the ratio alone cannot
/// tell a slow lag from a ramp (see [`shape`]).
fn tail_slope_ratio(ys: &[f64]) -> f64 {
    let tail_from = ys.len() - (ys.len() / 5).max(2);
    let end_s = (ys.len() - 1) as f64 * DT;
    let mean_slope = ys.last().copied().unwrap_or(0.0) / end_s;
    match line_fit(ys, tail_from) {
        Some((slope, _)) if mean_slope.abs() > 1e-12 => slope / mean_slope,
        _ => 0.0,
    }
}

/// Above this tail-slope ratio (the last fifth's slope over the mean slope since the
/// step) a step response may be a ramp.
pub const INTEGRATING_TAIL_RATIO: f64 = 0.6;

/// At or below this tail-slope ratio a step response has settled (for a first-order lag,
/// x = T/τ ≥ 4.2 with the line fitted through the last fifth: its mean is then within
/// about 2 % of the final value). A lag too slow to settle within the longest step
/// (τ ≳ 20 s at the default 5 s step, stretched 16×) reads as a ramp once its fifths'
/// slopes agree within [`RAMP_SLOPE_TOLERANCE`]: SIMC's integrating rule is then its
/// lag-dominant limit, which is what the rule recommends for τ ≫ θ anyway.
pub const SETTLED_TAIL_RATIO: f64 = 0.1;

/// A ramp's last fifth and the fifth before it agree in slope within this fraction. A
/// first-order lag's fifths differ by `1 − e^{−T/(5τ)}`: 9.5 % for τ = 10 s over a 5 s
/// step, so the tolerance is kept well under 10 %.
pub const RAMP_SLOPE_TOLERANCE: f64 = 0.05;

/// What a step response looks like.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    /// Settled: fit a first-order model.
    Settled,
    /// Rising at a constant slope: fit an integrating model.
    Ramp,
    /// Neither yet (a lag slower than the experiment): repeat the step for longer.
    Undecided,
}

fn shape(ys: &[f64]) -> Shape {
    let ratio = tail_slope_ratio(ys);
    if ratio <= SETTLED_TAIL_RATIO {
        return Shape::Settled;
    }
    let fifth = (ys.len() / 5).max(2);
    let tail_from = ys.len().saturating_sub(fifth);
    let before_from = tail_from.saturating_sub(fifth);
    let tail = line_fit(ys, tail_from);
    let before = line_fit(ys.get(..tail_from).unwrap_or(&[]), before_from);
    match (tail, before) {
        (Some((s5, _)), Some((s4, _)))
            if ratio > INTEGRATING_TAIL_RATIO
                && (s5 - s4).abs() <= RAMP_SLOPE_TOLERANCE * s5.abs() =>
        {
            Shape::Ramp
        }
        _ => Shape::Undecided,
    }
}

/// How many times its configured length [`step_model`] may stretch a step that has
/// neither settled nor become a ramp (doubling each time).
pub const MAX_STEP_STRETCH: usize = 16;

/// Where the response first leaves a noise band around its start (1 % of its largest
/// magnitude), s: a lower bound on the dead time.
fn departure_s(ys: &[f64]) -> f64 {
    let band = 0.01 * ys.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    let first = ys.iter().position(|y| y.abs() > band).unwrap_or(1);
    first.saturating_sub(1) as f64 * DT
}

/// The open-loop step on `channel` from rest, and the FOPDT fitted to it: K from the final
/// value (mean of the last fifth), then a least-squares line through
/// `ln(1 − y/y_∞) = (θ − t)/τ` over the samples between 10 % and 90 % of the final value —
/// exact for a true FOPDT, whatever its dead time.
///
/// # Errors
/// The response does not settle to a non-zero value (a ramp: an integrating plant, for
/// which [`step_model`] fits the right model) or rise monotonically enough to fit.
pub fn step_experiment(
    plant: &AnyPlant,
    channel: Channel,
    settings: &ExperimentSettings,
) -> Result<FopdtModel, String> {
    let u = settings.amplitude(channel);
    let ys = step_response(plant, channel, u, settings.step_samples);
    match shape(&ys) {
        Shape::Settled => {}
        Shape::Ramp => {
            return Err(format!(
                "simc: the step response of the {} channel of {} is a ramp (an integrating plant): \
                 no first-order model fits it",
                channel.name(),
                plant.name()
            ))
        }
        Shape::Undecided => {
            return Err(format!(
                "simc: the step response of the {} channel of {} has not settled after {} samples",
                channel.name(),
                plant.name(),
                settings.step_samples
            ))
        }
    }
    fopdt_fit(&ys, u).ok_or_else(|| {
        format!(
            "simc: the step response of the {} channel of {} cannot be fitted by a first-order model",
            channel.name(),
            plant.name()
        )
    })
}

/// The FOPDT fit of [`step_experiment`] on the response `ys` to a step of size `u`.
fn fopdt_fit(ys: &[f64], u: f32) -> Option<FopdtModel> {
    let tail = ys.len() / 5;
    let final_value = ys.iter().rev().take(tail.max(1)).sum::<f64>() / tail.max(1) as f64;
    if !(final_value.abs() > 1e-9 && final_value.is_finite()) {
        return None;
    }
    let (mut n, mut st, mut sz, mut stt, mut stz) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, y) in ys.iter().enumerate() {
        let r = y / final_value;
        if (0.1..=0.9).contains(&r) {
            let (t, z) = (k as f64 * DT, (1.0 - r).ln());
            n += 1.0;
            st += t;
            sz += z;
            stt += t * t;
            stz += t * z;
        }
    }
    let denominator = n * stt - st * st;
    if n < 2.0 || denominator.abs() < 1e-15 {
        return None;
    }
    let slope = (n * stz - st * sz) / denominator;
    let intercept = (sz - slope * st) / n;
    if slope >= 0.0 || !slope.is_finite() {
        return None;
    }
    let tau = -1.0 / slope;
    Some(FopdtModel {
        gain: final_value / f64::from(u),
        time_constant_s: tau,
        dead_time_s: (intercept * tau).max(0.0),
    })
}

/// Most step sizes [`step_model`] tries on an integrating plant.
const MAX_RAMP_STEPS: usize = 6;

/// The step test on `channel`, and the model that fits it, with the number of step
/// experiments it took.
///
/// A response that settled (see [`SETTLED_TAIL_RATIO`]) gets [`step_experiment`]'s FOPDT
/// fit. A ramp (the last fifth rising at the mean slope or faster, and at the slope of the
/// fifth before it within [`RAMP_SLOPE_TOLERANCE`]) is an integrating plant: a line
/// through the second half of the ramp gives k′ (its slope per unit step) and θ (where it
/// crosses 0, or where the response leaves a 1 % noise band if that crossing is under one
/// sample). A response that is neither (a lag slower than the experiment) is stepped again
/// for twice as long, up to [`MAX_STEP_STRETCH`] times the configured length.
/// A ramp's slope can be set by a rate limit rather than by the step size (the
/// `morse-like` preset's acceleration limit), so the step is repeated at a quarter of its
/// size until two successive k′ agree within 5 %: only then is the response linear.
///
/// # Errors
/// No model fits, the response neither settles nor ramps within the longest step, or k′
/// still depends on the step size after six step sizes.
pub fn step_model(
    plant: &AnyPlant,
    channel: Channel,
    settings: &ExperimentSettings,
) -> Result<(StepModel, usize), String> {
    let mut u = settings.amplitude(channel);
    let mut samples = settings.step_samples;
    let longest = settings.step_samples.saturating_mul(MAX_STEP_STRETCH);
    let mut previous: Option<IntegratingModel> = None;
    let (mut experiments, mut ramps) = (0, 0);
    while ramps < MAX_RAMP_STEPS {
        experiments += 1;
        let ys = step_response(plant, channel, u, samples);
        // The longest step, still neither: a lag so slow that its tail is only nearly flat
        // (τ about 4× the longest step). Not a ramp (its slope falls): fitted as settled,
        // the first-order fit then reading most of the rise.
        let shape = match shape(&ys) {
            Shape::Undecided
                if samples >= longest && tail_slope_ratio(&ys) <= INTEGRATING_TAIL_RATIO =>
            {
                Shape::Settled
            }
            other => other,
        };
        match shape {
            Shape::Settled => {
                return fopdt_fit(&ys, u)
                    .map(|model| (StepModel::SelfRegulating(model), experiments))
                    .ok_or_else(|| {
                        format!(
                            "simc: the step response of the {} channel of {} cannot be fitted by a first-order model",
                            channel.name(),
                            plant.name()
                        )
                    });
            }
            Shape::Undecided if samples < longest => {
                samples = samples.saturating_mul(2).min(longest);
                continue;
            }
            Shape::Undecided => {
                return Err(format!(
                    "simc: the step response of the {} channel of {} neither settles nor ramps \
                     within {samples} samples",
                    channel.name(),
                    plant.name()
                ))
            }
            Shape::Ramp => ramps += 1,
        }
        let fit = line_fit(&ys, ys.len() / 2).filter(|(slope, _)| *slope != 0.0);
        let Some((slope, intercept)) = fit else {
            break;
        };
        let crossing_s = -intercept / slope;
        let model = IntegratingModel {
            slope_gain: slope / f64::from(u),
            dead_time_s: if crossing_s >= DT {
                crossing_s
            } else {
                departure_s(&ys)
            },
        };
        if let Some(before) = previous {
            if (model.slope_gain - before.slope_gain).abs() <= 0.05 * model.slope_gain.abs() {
                return Ok((StepModel::Integrating(model), experiments));
            }
        }
        previous = Some(model);
        u *= 0.25;
    }
    Err(format!(
        "simc: the step response of the {} channel of {} is a ramp whose slope does not \
         scale with the step size (a rate limit?): no integrating model fits it",
        channel.name(),
        plant.name()
    ))
}
