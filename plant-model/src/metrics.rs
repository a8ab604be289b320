//! What an episode is scored by, computed as it streams: nothing is stored per sample.
//!
//! Per channel, with `e_k = r_k − y_k` over the `N` samples of a route and `T = 0.02 s`:
//! `ae = Σ|e_k|/N` (the paper's fitness), `iae = Σ|e_k|·T`, `ise = Σe_k²·T`,
//! `mse = Σe_k²/N`, `itae = Σ(k·T)·|e_k|·T`, AE per segment, and for every setpoint step
//! the measures of [`StepMetrics`].

use crate::route::MAX_SEGMENTS;
use crate::SAMPLE_TIME_S;

/// Samples at the end of a step that the steady-state error averages: 0.5 s.
const STEADY_STATE_SAMPLES: usize = 25;

/// How long a response must stay in the settling band before its segment ends to count
/// as settled: 0.5 s (half the segment if that is shorter). Without it, an oscillation
/// that crosses the band at the last sample would report a settling time.
const SETTLED_DWELL_SAMPLES: usize = 25;

/// The response to one setpoint step (a [`Step`](crate::route::Shape::Step) segment whose
/// value differs from the previous segment's, or from 0 for the first), measured within
/// that segment. The response is normalised by `A = r − y_s`, `y_s` being the measurement
/// at the sample the step happens (so a run that starts elsewhere, or had not settled, is
/// measured from where it really was).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct StepMetrics {
    /// Index of the segment that holds the step.
    pub segment: usize,
    /// Peak beyond the setpoint, in % of `|A|` (0 when the response never passes it).
    pub overshoot_pct: f32,
    /// Time from 10 % to 90 % of `A`, s (linear interpolation between samples); `None`
    /// when 90 % is not reached within the segment.
    pub rise_time_s: Option<f32>,
    /// Time from the step until the measurement enters, for good, the band of ±2 % of `|A|`
    /// around the setpoint, s; `None` unless it then stays in the band for at least the
    /// segment's last 0.5 s (half the segment, if shorter): a response still oscillating
    /// through the band has not settled.
    pub settling_time_s: Option<f32>,
    /// Mean `|e|` over the segment's last 0.5 s (the whole segment if shorter).
    pub steady_state_error: f32,
}

/// The scores of one channel over one episode.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ChannelMetrics {
    /// The paper's AE: mean of `|e_k|` over every sample.
    pub ae: f32,
    /// Integral of `|e|` dt, s·(channel unit).
    pub iae: f32,
    /// Integral of `e²` dt.
    pub ise: f32,
    /// Mean of `e_k²`.
    pub mse: f32,
    /// Integral of `t·|e|` dt.
    pub itae: f32,
    /// Largest `|e_k|`.
    pub max_abs_error: f32,
    /// AE of each segment, in route order.
    pub segment_ae: heapless::Vec<f32, MAX_SEGMENTS>,
    /// One entry per setpoint step of this channel, in route order.
    pub steps: heapless::Vec<StepMetrics, MAX_SEGMENTS>,
}

impl ChannelMetrics {
    /// The AE as the tuner scores it and as `tuner-host evaluate` and the firmware print
    /// it: `ae`, or `f32::MAX` should it ever not be finite. One rule for every consumer,
    /// so host and target print the same line for any episode.
    pub fn reported_ae(&self) -> f32 {
        reported(self.ae)
    }
}

/// The AE of both channels of one episode and whether it diverged: the part of an
/// [`EpisodeReport`](crate::EpisodeReport) a search scores candidates by
/// ([`run_episodes_ae`](crate::run_episodes_ae)), equal bit for bit to the report's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AverageError {
    /// [`ChannelMetrics::ae`] of the linear channel.
    pub linear: f32,
    /// [`ChannelMetrics::ae`] of the angular channel.
    pub angular: f32,
    /// [`EpisodeReport::diverged`](crate::EpisodeReport::diverged).
    pub diverged: bool,
}

impl AverageError {
    /// The linear AE as [`ChannelMetrics::reported_ae`] gives it.
    pub fn reported_linear(&self) -> f32 {
        reported(self.linear)
    }

    /// The angular AE as [`ChannelMetrics::reported_ae`] gives it.
    pub fn reported_angular(&self) -> f32 {
        reported(self.angular)
    }
}

/// An AE as reported: itself, or `f32::MAX` should it not be finite.
fn reported(ae: f32) -> f32 {
    if ae.is_finite() {
        ae
    } else {
        f32::MAX
    }
}

/// `sum` over `count` samples (`count` of 0 counts as 1), as every AE is computed.
#[inline]
pub(crate) fn mean(sum: f32, count: usize) -> f32 {
    sum / count.max(1) as f32
}

/// The step being measured.
#[derive(Clone, Copy, Debug)]
struct StepTracker {
    segment: usize,
    samples: usize,
    base: f32,
    target: f32,
    /// `1 / A`.
    inv_amplitude: f32,
    band: f32,
    peak: f32,
    previous_progress: f32,
    t10: Option<f32>,
    t90: Option<f32>,
    /// Relative index after the last sample outside the band.
    settled_from: usize,
    steady_sum: f32,
    steady_count: usize,
}

impl StepTracker {
    fn push(&mut self, j: usize, y: f32) {
        let progress = (y - self.base) * self.inv_amplitude;
        if progress > self.peak {
            self.peak = progress;
        }
        if j > 0 {
            let crossing = |level: f32, before: f32, after: f32| {
                let slope = after - before;
                let frac = if slope > 0.0 {
                    (level - before) / slope
                } else {
                    1.0
                };
                ((j - 1) as f32 + frac) * SAMPLE_TIME_S
            };
            if self.t10.is_none() && progress >= 0.1 {
                self.t10 = Some(crossing(0.1, self.previous_progress, progress));
            }
            if self.t90.is_none() && progress >= 0.9 {
                self.t90 = Some(crossing(0.9, self.previous_progress, progress));
            }
        }
        self.previous_progress = progress;
        let error = libm::fabsf(self.target - y);
        if error > self.band {
            self.settled_from = j + 1;
        }
        if j + STEADY_STATE_SAMPLES >= self.samples {
            self.steady_sum += error;
            self.steady_count += 1;
        }
    }

    /// Samples in the band at the end of the segment that make the response settled.
    fn dwell_samples(&self) -> usize {
        SETTLED_DWELL_SAMPLES.min(self.samples / 2).max(1)
    }

    fn finish(&self) -> StepMetrics {
        let rise_time_s = match (self.t10, self.t90) {
            (Some(a), Some(b)) => Some(b - a),
            _ => None,
        };
        StepMetrics {
            segment: self.segment,
            overshoot_pct: (self.peak - 1.0).max(0.0) * 100.0,
            rise_time_s,
            settling_time_s: (self.settled_from + self.dwell_samples() <= self.samples)
                .then_some(self.settled_from as f32 * SAMPLE_TIME_S),
            steady_state_error: if self.steady_count > 0 {
                self.steady_sum / self.steady_count as f32
            } else {
                0.0
            },
        }
    }
}

/// Streams one channel's samples into its [`ChannelMetrics`].
#[derive(Clone, Debug)]
pub(crate) struct ChannelAccumulator {
    count: usize,
    sum_abs: f32,
    sum_sq: f32,
    /// `Σ k·|e_k|`
    sum_k_abs: f32,
    max_abs: f32,
    segment_sum: f32,
    segment_count: usize,
    /// Sample index within the current segment.
    within: usize,
    step: Option<StepTracker>,
    segment_ae: heapless::Vec<f32, MAX_SEGMENTS>,
    steps: heapless::Vec<StepMetrics, MAX_SEGMENTS>,
}

impl ChannelAccumulator {
    pub(crate) fn new() -> Self {
        Self {
            count: 0,
            sum_abs: 0.0,
            sum_sq: 0.0,
            sum_k_abs: 0.0,
            max_abs: 0.0,
            segment_sum: 0.0,
            segment_count: 0,
            within: 0,
            step: None,
            segment_ae: heapless::Vec::new(),
            steps: heapless::Vec::new(),
        }
    }

    /// A segment of `samples` samples starts; `step_from` is `Some(previous setpoint)`
    /// when it is a step of this channel to `target`, and `measurement` is `y` now.
    pub(crate) fn begin_segment(
        &mut self,
        segment: usize,
        samples: usize,
        step_from: Option<f32>,
        target: f32,
        measurement: f32,
    ) {
        self.segment_sum = 0.0;
        self.segment_count = 0;
        self.within = 0;
        self.step = step_from.map(|previous| {
            let from_measurement = target - measurement;
            // Already at the new setpoint: normalise by the setpoint change instead.
            let amplitude = if libm::fabsf(from_measurement) > 1e-6 {
                from_measurement
            } else {
                target - previous
            };
            StepTracker {
                segment,
                samples,
                base: target - amplitude,
                target,
                inv_amplitude: 1.0 / amplitude,
                band: 0.02 * libm::fabsf(amplitude),
                peak: 0.0,
                previous_progress: 0.0,
                t10: None,
                t90: None,
                settled_from: 0,
                steady_sum: 0.0,
                steady_count: 0,
            }
        });
    }

    /// Sample `k` of the episode: setpoint `r`, measurement `y` (both finite).
    #[inline]
    pub(crate) fn push(&mut self, k: usize, r: f32, y: f32) {
        let e = r - y;
        let abs = libm::fabsf(e);
        self.count += 1;
        self.sum_abs += abs;
        self.sum_sq += e * e;
        self.sum_k_abs += k as f32 * abs;
        if abs > self.max_abs {
            self.max_abs = abs;
        }
        self.segment_sum += abs;
        self.segment_count += 1;
        if let Some(step) = self.step.as_mut() {
            step.push(self.within, y);
        }
        self.within += 1;
    }

    pub(crate) fn end_segment(&mut self) {
        let ae = if self.segment_count > 0 {
            self.segment_sum / self.segment_count as f32
        } else {
            0.0
        };
        // One entry per segment: a route has at most MAX_SEGMENTS, so these never fail.
        let _ = self.segment_ae.push(ae);
        if let Some(step) = self.step.take() {
            let _ = self.steps.push(step.finish());
        }
    }

    pub(crate) fn finish(self) -> ChannelMetrics {
        let n = self.count.max(1) as f32;
        ChannelMetrics {
            ae: mean(self.sum_abs, self.count),
            iae: self.sum_abs * SAMPLE_TIME_S,
            ise: self.sum_sq * SAMPLE_TIME_S,
            mse: self.sum_sq / n,
            itae: self.sum_k_abs * (SAMPLE_TIME_S * SAMPLE_TIME_S),
            max_abs_error: self.max_abs,
            segment_ae: self.segment_ae,
            steps: self.steps,
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    /// The step metrics of one segment of `response` (a step from 0 to 1).
    fn step_of(response: impl ExactSizeIterator<Item = f32>) -> StepMetrics {
        let mut channel = ChannelAccumulator::new();
        channel.begin_segment(0, response.len(), Some(0.0), 1.0, 0.0);
        for (k, y) in response.enumerate() {
            channel.push(k, 1.0, y);
        }
        channel.end_segment();
        channel.finish().steps[0]
    }

    /// Issue 16, bug 4: a sustained ±10 % oscillation that happens to be inside the 2 %
    /// band at the last sample used to report `settling_time_s: Some(4.98)`.
    #[test]
    fn a_sustained_oscillation_has_no_settling_time() {
        let period_samples = 40.0; // 0.8 s
        let last = 249usize; // 5 s; the last sample is at a zero crossing
        let oscillation = (0..last + 1).map(|k: usize| {
            let phase = (k as f32 - last as f32) / period_samples;
            1.0 + 0.1 * libm::sinf(2.0 * core::f32::consts::PI * phase)
        });
        let step = step_of(oscillation);
        assert_eq!(step.settling_time_s, None, "{step:?}");
    }

    /// A response that enters the band and stays there for the last 0.5 s has settled,
    /// at the sample it entered.
    #[test]
    fn a_response_that_stays_in_the_band_settles_when_it_enters() {
        let settle_at = 200; // 4 s of a 5 s segment: 1 s in the band
        let late = (0..250).map(|k| if k < settle_at { 0.5 } else { 1.0 });
        let step = step_of(late);
        let settling = step.settling_time_s.unwrap();
        assert!((settling - 4.0).abs() < 1e-5, "{step:?}");
        // Entering the band 0.3 s before the end is too late to call it settled.
        let too_late = (0..250).map(|k| if k < 235 { 0.5 } else { 1.0 });
        assert_eq!(step_of(too_late).settling_time_s, None);
    }
}
