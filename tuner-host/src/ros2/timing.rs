//! The timing of a live episode: the latency from an odometry message received to the
//! command sent for it, and the period between odometry messages with its jitter (the
//! distance from the 20 ms a 50 Hz robot promises).

use std::time::Duration;

/// The robot's promised period, s: 50 Hz (as f64 exactly, not the f32 `SAMPLE_TIME_S`).
const NOMINAL_PERIOD_S: f64 = 0.02;

/// Latencies and periods of one episode.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timing {
    latency_s: Vec<f64>,
    period_s: Vec<f64>,
}

/// Median and largest value, ms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spread {
    /// Median, ms.
    pub median_ms: f64,
    /// Largest, ms.
    pub max_ms: f64,
}

impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "median={:.3}ms max={:.3}ms", self.median_ms, self.max_ms)
    }
}

/// What the summary prints about an episode's timing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimingSummary {
    /// Odometry received → command sent.
    pub latency: Spread,
    /// Between two odometry messages.
    pub period: Spread,
    /// |period − 20 ms|.
    pub jitter: Spread,
}

impl Timing {
    /// Records the latency of one command.
    pub fn latency(&mut self, d: Duration) {
        self.latency_s.push(d.as_secs_f64());
    }

    /// Records the period before one odometry message.
    pub fn period(&mut self, d: Duration) {
        self.period_s.push(d.as_secs_f64());
    }

    /// Adds another episode's records.
    pub fn extend(&mut self, other: &Timing) {
        self.latency_s.extend_from_slice(&other.latency_s);
        self.period_s.extend_from_slice(&other.period_s);
    }

    /// Medians and maxima (zeros for no records).
    pub fn summary(&self) -> TimingSummary {
        let jitter: Vec<f64> = self
            .period_s
            .iter()
            .map(|p| (p - NOMINAL_PERIOD_S).abs())
            .collect();
        TimingSummary {
            latency: spread(&self.latency_s),
            period: spread(&self.period_s),
            jitter: spread(&jitter),
        }
    }
}

fn spread(values_s: &[f64]) -> Spread {
    let mut sorted = values_s.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let median = match n {
        0 => 0.0,
        _ if n % 2 == 1 => sorted.get(n / 2).copied().unwrap_or(0.0),
        _ => {
            let a = sorted.get(n / 2 - 1).copied().unwrap_or(0.0);
            let b = sorted.get(n / 2).copied().unwrap_or(0.0);
            (a + b) / 2.0
        }
    };
    Spread {
        median_ms: median * 1e3,
        max_ms: sorted.last().copied().unwrap_or(0.0) * 1e3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jitter_is_the_distance_from_twenty_milliseconds() {
        let mut t = Timing::default();
        for ms in [19u64, 20, 21, 25] {
            t.period(Duration::from_millis(ms));
        }
        t.latency(Duration::from_micros(300));
        let s = t.summary();
        assert!((s.period.median_ms - 20.5).abs() < 1e-9);
        assert!((s.period.max_ms - 25.0).abs() < 1e-9);
        assert!((s.jitter.median_ms - 1.0).abs() < 1e-9);
        assert!((s.jitter.max_ms - 5.0).abs() < 1e-9);
        assert!((s.latency.max_ms - 0.3).abs() < 1e-9);
    }

    #[test]
    fn no_records_give_zeros() {
        assert_eq!(Timing::default().summary(), TimingSummary::default());
    }
}
