//! A robot's log on the 50 Hz grid the plant models run on, read from a CSV file or a
//! ROS 2 bag, with the checks that make a log worth fitting.

use super::resample::{resample, Timed};
use super::{csv_log, mcap_log, IdentifyError};
use pid_nostd::Twist;
use std::path::Path;

/// The shortest log [`Log::read`] accepts, s.
pub const MIN_DURATION_S: f64 = 5.0;

/// Sample period of the grid, s (`plant_model::SAMPLE_TIME_S`, in f64).
pub const SAMPLE_TIME_S: f64 = 0.02;

/// The widest median spacing of the measurements [`Log::from_raw`] accepts, s: a velocity
/// log is sampled many times a second; a spacing over 1 s is a `t` in ms or µs.
pub const MAX_MEDIAN_SPACING_S: f64 = 1.0;

/// One channel of a log on the grid: `command[k]` is held from sample `k` to `k + 1`
/// (what the plant received), `measured[k]` is the measurement at sample `k`, taken before
/// `command[k]` acts: the convention of `plant_model::Plant::step`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChannelLog {
    /// Command, per sample.
    pub command: Vec<f64>,
    /// Measurement, per sample.
    pub measured: Vec<f64>,
}

/// Both channels on the 50 Hz grid, `t_s[k] = t_s[0] + k · 0.02`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    /// Time of each sample, s (from the log's own clock).
    pub t_s: Vec<f64>,
    /// The linear channel (m/s).
    pub linear: ChannelLog,
    /// The angular channel (rad/s).
    pub angular: ChannelLog,
    /// The log as read, at its own times (the `fopdt`/`sopdt` fits use these).
    pub raw: RawLog,
}

/// Which topics of a bag carry the commands and the odometry, and which time of a
/// message counts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topics {
    /// `geometry_msgs/msg/Twist` or `TwistStamped`.
    pub command: String,
    /// `nav_msgs/msg/Odometry`.
    pub odometry: String,
    /// The log time (receive, the default) or the messages' `header.stamp`.
    pub stamps: Stamps,
}

impl Default for Topics {
    fn default() -> Self {
        Self {
            command: "/cmd_vel".into(),
            odometry: "/odom".into(),
            stamps: Stamps::Receive,
        }
    }
}

/// The time a bag's message is taken at (`identify --stamps`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Stamps {
    /// The bag's log time, when the recorder received it (SPEC §7): every message has
    /// one, an unstamped `Twist` command too.
    #[default]
    Receive,
    /// The message's `header.stamp`, when the sender took it: both topics must carry a
    /// header (`TwistStamped` commands, `Odometry`), which receive delays do not shift.
    Header,
}

/// What a reader found before resampling: commands and measurements with their times, s.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawLog {
    /// `(t, command)`, times strictly increasing.
    pub commands: Vec<Timed>,
    /// `(t, measurement)`, times strictly increasing.
    pub measurements: Vec<Timed>,
}

/// `true` for a ROS 2 bag (`.mcap`), read by [`mcap_log`]; anything else is a CSV.
pub fn is_bag(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
}

impl Log {
    /// Reads `path` (`.mcap`: a ROS 2 bag on `topics`; anything else: CSV), resamples it
    /// onto the 50 Hz grid and checks it: at least [`MIN_DURATION_S`] of samples, and a
    /// command that changes on each channel.
    ///
    /// # Errors
    /// One line naming the file and the problem (SPEC §7's list).
    pub fn read(path: &Path, topics: &Topics) -> Result<Log, IdentifyError> {
        Self::read_with(path, topics, &csv_log::CsvOptions::default())
    }

    /// [`Log::read`], a CSV's columns and time unit per `csv`.
    ///
    /// # Errors
    /// As [`Log::read`].
    pub fn read_with(
        path: &Path,
        topics: &Topics,
        csv: &csv_log::CsvOptions,
    ) -> Result<Log, IdentifyError> {
        let raw = if is_bag(path) {
            mcap_log::read(path, topics)?
        } else {
            csv_log::read_with(path, csv)?
        };
        Self::from_raw(&raw).map_err(|e| e.in_file(path))
    }

    /// Resamples and checks `raw` (see [`Log::read`]).
    ///
    /// # Errors
    /// Times that are not in seconds (a median spacing of the measurements over
    /// [`MAX_MEDIAN_SPACING_S`], or a grid over 24 h), too short, or a channel without
    /// excitation.
    pub fn from_raw(raw: &RawLog) -> Result<Log, IdentifyError> {
        if let Some(spacing) = median_spacing_s(&raw.measurements) {
            if spacing > MAX_MEDIAN_SPACING_S {
                return Err(IdentifyError::new(format!(
                    "the median spacing of the measurements is {spacing} (in the units of `t`); is `t` in seconds? (a 50 Hz log in ms or µs has 20 or 20000: say so with --time-unit or `t [ms]`)"
                )));
            }
        }
        let log = resample(raw, SAMPLE_TIME_S)?;
        // n samples on the grid span n − 1 periods.
        let duration = log.len().saturating_sub(1) as f64 * SAMPLE_TIME_S;
        if duration < MIN_DURATION_S - 1e-9 {
            return Err(IdentifyError::new(format!(
                "{duration:.2} s of samples on the 50 Hz grid; at least {MIN_DURATION_S} s are needed"
            )));
        }
        for (name, channel) in [("linear", &log.linear), ("angular", &log.angular)] {
            let first = channel.command.first().copied().unwrap_or(0.0);
            if channel.command.iter().all(|&u| u == first) {
                return Err(IdentifyError::new(format!(
                    "command_{name} never changes (it is {first} throughout): no excitation on the {name} channel"
                )));
            }
        }
        Ok(log)
    }

    /// Checks that the command changes on each channel in the estimation part
    /// (samples `..split`) and in the held-out part (`split..`): a part without a step
    /// can neither pin a model nor score one. `validation` is only for the message.
    ///
    /// # Errors
    /// The channel and the part that have no excitation, one line.
    pub fn check_parts(&self, split: usize, validation: f64) -> Result<(), IdentifyError> {
        let t = self.t_s.get(split).copied().unwrap_or(0.0);
        let parts = [
            format!(
                "estimation part (t < {t} s, the first {:.0} % of the log)",
                100.0 * (1.0 - validation)
            ),
            format!(
                "held-out part (t >= {t} s, the last {:.0} % of the log, --validation {validation})",
                100.0 * validation
            ),
        ];
        for (name, channel) in [("linear", &self.linear), ("angular", &self.angular)] {
            let (estimation, held_out) = channel.command.split_at(split.min(channel.command.len()));
            for (part, commands) in parts.iter().zip([estimation, held_out]) {
                let first = commands.first().copied().unwrap_or(0.0);
                if commands.iter().all(|&u| u == first) {
                    return Err(IdentifyError::new(format!(
                        "command_{name} never changes in the {part}: no excitation there; step it in both parts or change --validation"
                    )));
                }
            }
        }
        Ok(())
    }

    /// One channel's commands as read (not resampled).
    pub fn raw_channel(&self, linear: bool) -> Vec<f64> {
        self.raw
            .commands
            .iter()
            .map(|c| {
                if linear {
                    c.value.linear
                } else {
                    c.value.angular
                }
            })
            .collect()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// `true` without samples.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// The channels by name order (linear, angular).
    pub fn channels(&self) -> Twist<&ChannelLog> {
        Twist::new(&self.linear, &self.angular)
    }

    /// The commands as the plant models take them.
    pub fn commands_f32(&self) -> Vec<Twist<f32>> {
        self.linear
            .command
            .iter()
            .zip(&self.angular.command)
            .map(|(&l, &a)| Twist::new(l as f32, a as f32))
            .collect()
    }

    /// Splits at the start of the held-out part: the first `1 − validation` of the
    /// samples are for estimation. At least one sample on each side.
    pub fn split(&self, validation: f64) -> usize {
        let n = self.len();
        let estimation = ((1.0 - validation) * n as f64).round() as usize;
        estimation.clamp(1.min(n), n.saturating_sub(1))
    }
}

/// The median of the spacings between successive times (`None` under two samples).
fn median_spacing_s(series: &[Timed]) -> Option<f64> {
    let mut spacing: Vec<f64> = series
        .windows(2)
        .filter_map(|w| Some(w.get(1)?.t_s - w.first()?.t_s))
        .collect();
    if spacing.is_empty() {
        return None;
    }
    let middle = spacing.len() / 2;
    let (_, median, _) = spacing.select_nth_unstable_by(middle, f64::total_cmp);
    Some(*median)
}
