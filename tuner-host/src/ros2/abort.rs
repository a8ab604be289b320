//! The rules that abort a live episode (SPEC §8, §10 "Live safety"), each checked on
//! every odometry message: the error stays above `--abort-error` for 1 s
//! ([`AbortWatch`]), the RMS error over the last second exceeds `--abort-rms`, the error
//! oscillates by more than `--abort-oscillation` peak to peak over the last second (the
//! verdict's limit-cycle test, [`LastSecond::oscillation`], on a sliding window), or the
//! robot is further than `--max-distance` from where the episode started
//! ([`super::distance`]). An aborted episode is stopped (zero command) and scored unfit.

use super::distance::DistanceWatch;
use super::safety::AbortWatch;
use crate::genome::Channel;
use crate::verdict::signal::{LastSecond, LAST_SECOND_SAMPLES};
use pid_nostd::Twist;

/// Default `--abort-rms`, m/s or rad/s: the RMS error over one second (judged from
/// [`RMS_SETTLE_S`] after a setpoint change) above which an episode is aborted. Gains
/// tuned on `morse-like` reach 0.003 on the `morse-like` robot and 0.13 on a
/// velocity-commanded FOPDT (τ 0.25 s, θ 0.04 s), at the default and the A200's
/// acceleration limits; the Husky's unreachable test-route setpoint leaves 0.1; a ±0.9
/// m/s oscillation is 0.64, and the slow (0.4 Hz) surges the oscillation test cannot
/// see in one second reached 0.26 to 0.34 among ep-plus's first candidates.
pub const DEFAULT_ABORT_RMS: f32 = 0.25;

/// How long after a setpoint change the RMS rule waits before its window starts, s: the
/// error right after a step is the step itself, for a good controller too (0.6 m/s on the
/// train route; its RMS over the second after the step reached 0.32 for the morse-like
/// tuned gains at the A200's limits, and it grows with the step).
pub const RMS_SETTLE_S: f32 = 0.5;

/// [`RMS_SETTLE_S`] in 50 Hz samples.
const RMS_SETTLE_SAMPLES: usize = 25;

/// Default `--abort-oscillation`, m/s or rad/s peak to peak: a sustained oscillation of
/// the error larger than this over the last second aborts the episode (a robot visibly
/// shaking; odometry noise and a decaying ring do not count, see
/// [`crate::verdict::signal::oscillation`]).
pub const DEFAULT_ABORT_OSCILLATION: f32 = 0.2;

/// The abort rules beyond `--abort-error` (the live loop's settings keep that one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AbortRules {
    /// `--abort-rms`: largest RMS error over the last second (`inf`: none).
    pub rms: f32,
    /// `--abort-oscillation`: largest sustained peak-to-peak oscillation of the error over
    /// the last second (`inf`: none).
    pub oscillation: f32,
    /// `--max-distance`: farthest the robot may go from where the episode started, m.
    pub max_distance_m: Option<f64>,
}

impl Default for AbortRules {
    fn default() -> Self {
        Self {
            rms: DEFAULT_ABORT_RMS,
            oscillation: DEFAULT_ABORT_OSCILLATION,
            max_distance_m: None,
        }
    }
}

impl AbortRules {
    /// Checks that every threshold is positive (`inf` switches a window rule off).
    ///
    /// # Errors
    /// The flag and value of the first bad threshold.
    pub fn validate(&self) -> Result<(), String> {
        for (flag, v) in [
            ("--abort-rms", self.rms),
            ("--abort-oscillation", self.oscillation),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(format!("{flag} {v}: must be a positive number (or inf)"));
            }
        }
        if let Some(m) = self.max_distance_m {
            if !(m > 0.0 && m.is_finite()) {
                return Err(format!("--max-distance {m}: must be a positive number"));
            }
        }
        Ok(())
    }
}

/// Why an episode was aborted: the line the run prints.
#[derive(Clone, Debug, PartialEq)]
pub enum Abort {
    /// The error stayed above `--abort-error` for 1 s.
    Error {
        /// `--abort-error`.
        threshold: f32,
    },
    /// The RMS error over the last second exceeded `--abort-rms`.
    Rms {
        /// The channel.
        channel: Channel,
        /// Its RMS error over the last second.
        rms: f32,
        /// `--abort-rms`.
        threshold: f32,
    },
    /// The error oscillated by more than `--abort-oscillation` over the last second.
    Oscillation {
        /// The channel.
        channel: Channel,
        /// Peak to peak over the last second.
        peak_to_peak: f32,
        /// Swings through the window's mean.
        swings: usize,
        /// `--abort-oscillation`.
        threshold: f32,
    },
    /// The robot went further than `--max-distance` from where the episode started.
    Distance {
        /// How far it was, m.
        distance_m: f64,
        /// `--max-distance`, m.
        max_m: f64,
    },
}

fn unit(channel: Channel) -> &'static str {
    match channel {
        Channel::Linear => "m/s",
        Channel::Angular => "rad/s",
    }
}

impl std::fmt::Display for Abort {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Abort::Error { threshold } => {
                write!(f, "the error stayed above --abort-error {threshold} for 1 s")
            }
            Abort::Rms {
                channel,
                rms,
                threshold,
            } => write!(
                f,
                "the {} error's RMS over the last second reached {rms:.3} {} (over --abort-rms {threshold})",
                channel.name(),
                unit(*channel)
            ),
            Abort::Oscillation {
                channel,
                peak_to_peak,
                swings,
                threshold,
            } => write!(
                f,
                "the {} velocity oscillates by {peak_to_peak:.3} {} peak to peak ({swings} swings in the last second; over --abort-oscillation {threshold})",
                channel.name(),
                unit(*channel)
            ),
            Abort::Distance { distance_m, max_m } => write!(
                f,
                "the robot went {distance_m:.2} m from where the episode started (over --max-distance {max_m})"
            ),
        }
    }
}

/// Watches one episode for every abort rule.
#[derive(Clone, Debug)]
pub struct Watch {
    error: AbortWatch,
    abort_error: f32,
    rules: AbortRules,
    /// The last second of each channel's error `r − y`, linear first.
    errors: [LastSecond; 2],
    /// Each channel's setpoint and for how many samples it has stood still.
    still: [(f32, usize); 2],
    distance: Option<DistanceWatch>,
}

impl Watch {
    /// A watch with `--abort-error abort_error` and `rules`.
    pub fn new(abort_error: f32, rules: AbortRules) -> Self {
        Self {
            error: AbortWatch::new(abort_error),
            abort_error,
            rules,
            errors: [LastSecond::new(), LastSecond::new()],
            still: [(f32::NAN, 0); 2],
            distance: rules.max_distance_m.map(DistanceWatch::new),
        }
    }

    /// Takes one sample: the setpoint, the measured velocity and the odometry position
    /// `(x, y)` in m. The first rule that fires, if one does; the window rules judge
    /// once a whole second has been seen.
    pub fn push(
        &mut self,
        setpoint: Twist<f32>,
        measurement: Twist<f32>,
        position: (f64, f64),
    ) -> Option<Abort> {
        if let Some(d) = self.distance.as_mut().and_then(|d| d.push(position)) {
            return Some(d);
        }
        let consecutive = self.error.push(setpoint, measurement);
        let pairs = [
            (setpoint.linear, measurement.linear),
            (setpoint.angular, measurement.angular),
        ];
        for ((window, still), (r, y)) in self.errors.iter_mut().zip(&mut self.still).zip(pairs) {
            window.push(r - y);
            *still = if r == still.0 {
                (r, still.1 + 1)
            } else {
                (r, 1)
            };
        }
        if consecutive {
            return Some(Abort::Error {
                threshold: self.abort_error,
            });
        }
        Channel::BOTH
            .into_iter()
            .zip(self.errors.iter().zip(&self.still))
            .find_map(|(channel, (window, still))| {
                let settled = still.1 >= RMS_SETTLE_SAMPLES + LAST_SECOND_SAMPLES;
                judge(channel, window, settled, &self.rules)
            })
    }
}

/// The window rules on one channel's last second of error; `settled`: its setpoint has
/// not changed since [`RMS_SETTLE_S`] before the window.
fn judge(
    channel: Channel,
    window: &LastSecond,
    settled: bool,
    rules: &AbortRules,
) -> Option<Abort> {
    if !window.is_full() {
        return None;
    }
    let rms = window.rms();
    // A NaN error (a broken measurement) is over any threshold.
    if settled && (rms.is_nan() || rms > rules.rms) {
        return Some(Abort::Rms {
            channel,
            rms,
            threshold: rules.rms,
        });
    }
    // The verdict's band is the step tolerance; here it is half the largest peak to peak
    // allowed, so that the test's "half peak-to-peak above the band" reads "peak to peak
    // above --abort-oscillation".
    let band = rules.oscillation / 2.0;
    if !band.is_finite() {
        return None;
    }
    window.oscillation(band).map(|o| Abort::Oscillation {
        channel,
        peak_to_peak: 2.0 * o.amplitude,
        swings: o.swings,
        threshold: rules.oscillation,
    })
}

#[cfg(test)]
#[path = "abort_tests.rs"]
mod tests;
