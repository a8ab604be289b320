//! Onto the 50 Hz grid: the command is held (zero-order hold, as the plant received it),
//! the measurement is interpolated linearly between its neighbours.

use super::log::{ChannelLog, Log, RawLog};
use super::IdentifyError;
use pid_nostd::Twist;

/// The longest grid [`resample`] builds, samples: 24 h at 50 Hz. A longer span is a log
/// whose times are not in seconds (or one wild time), not a robot's day.
pub const MAX_GRID_SAMPLES: usize = 24 * 3600 * 50;

/// A value with its time, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timed {
    /// Time, s.
    pub t_s: f64,
    /// Linear and angular values.
    pub value: Twist<f64>,
}

/// How close (in periods) a sample's time must be to a grid point to count as on it: a
/// log written at 50 Hz with rounded times resamples to itself.
const ON_GRID_PERIODS: f64 = 1e-6;

/// The grid from the first time both a command and a measurement exist to the last
/// measurement. Empty when either series is.
///
/// # Errors
/// A grid longer than [`MAX_GRID_SAMPLES`] (checked before anything is allocated).
pub fn resample(raw: &RawLog, period_s: f64) -> Result<Log, IdentifyError> {
    let (Some(c0), Some(m0), Some(m_end)) = (
        raw.commands.first(),
        raw.measurements.first(),
        raw.measurements.last(),
    ) else {
        return Ok(Log::default());
    };
    let start = c0.t_s.max(m0.t_s);
    let span = m_end.t_s - start;
    if span.is_nan() || span < 0.0 {
        return Ok(Log::default());
    }
    let periods = (span / period_s + ON_GRID_PERIODS).floor();
    if periods.is_nan() || periods >= MAX_GRID_SAMPLES as f64 {
        return Err(IdentifyError::new(format!(
            "the log spans {span} s (t = {start} to {}), over 24 h of {:.0} Hz samples; is `t` in seconds?",
            m_end.t_s,
            1.0 / period_s
        )));
    }
    let n = periods as usize + 1;
    let eps = ON_GRID_PERIODS * period_s;
    let mut log = Log {
        t_s: Vec::with_capacity(n),
        linear: ChannelLog::default(),
        angular: ChannelLog::default(),
        raw: raw.clone(),
    };
    let (mut ci, mut mi) = (0_usize, 0_usize);
    for k in 0..n {
        let t = start + k as f64 * period_s;
        // Last command at or before t.
        while raw.commands.get(ci + 1).is_some_and(|c| c.t_s <= t + eps) {
            ci += 1;
        }
        // Measurement segment [mi, mi + 1] containing t.
        while raw
            .measurements
            .get(mi + 1)
            .is_some_and(|m| m.t_s <= t + eps)
        {
            mi += 1;
        }
        let command = raw
            .commands
            .get(ci)
            .map_or(Twist::new(0.0, 0.0), |c| c.value);
        let measured = match (raw.measurements.get(mi), raw.measurements.get(mi + 1)) {
            (Some(a), _) if (t - a.t_s).abs() <= eps => a.value,
            (Some(a), Some(b)) => {
                let w = ((t - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0);
                Twist::new(
                    a.value.linear + w * (b.value.linear - a.value.linear),
                    a.value.angular + w * (b.value.angular - a.value.angular),
                )
            }
            (Some(a), None) => a.value,
            (None, _) => Twist::new(0.0, 0.0),
        };
        log.t_s.push(t);
        log.linear.command.push(command.linear);
        log.angular.command.push(command.angular);
        log.linear.measured.push(measured.linear);
        log.angular.measured.push(measured.angular);
    }
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timed(t_s: f64, l: f64, a: f64) -> Timed {
        Timed {
            t_s,
            value: Twist::new(l, a),
        }
    }

    #[test]
    fn a_log_on_the_grid_is_unchanged_and_an_offset_one_is_held_and_interpolated() {
        let on: Vec<Timed> = (0..10)
            .map(|k| timed(k as f64 * 0.02, k as f64, -(k as f64)))
            .collect();
        let raw = RawLog {
            commands: on.clone(),
            measurements: on.clone(),
        };
        let log = resample(&raw, 0.02).unwrap();
        assert_eq!(log.len(), 10);
        assert_eq!(
            log.linear.command,
            (0..10).map(f64::from).collect::<Vec<_>>()
        );
        assert_eq!(log.angular.measured[9], -9.0);

        // Commands at 25 Hz, measurements at 100 Hz with a ramp.
        let raw = RawLog {
            commands: (0..5)
                .map(|k| timed(k as f64 * 0.04, k as f64, 0.0))
                .collect(),
            measurements: (0..17)
                .map(|k| timed(0.005 + k as f64 * 0.01, k as f64, 0.0))
                .collect(),
        };
        let log = resample(&raw, 0.02).unwrap();
        assert_eq!(log.t_s[0], 0.005);
        // t = 0.045: the command of t = 0.04 is held; the measurement is the ramp's 4.0.
        assert_eq!(log.linear.command[2], 1.0);
        assert!((log.linear.measured[2] - 4.0).abs() < 1e-9);
        assert!((log.linear.measured[1] - 2.0).abs() < 1e-9);
    }
}
