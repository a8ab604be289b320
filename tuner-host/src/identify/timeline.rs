//! The log at its own times, for the `fopdt`/`sopdt` fits: no resampling, so a command
//! that changes between two measurements splits its hold exactly and a jittered or
//! 100 Hz log is fit as it was measured; rows missing for longer than [`GAP_PERIODS`]
//! measurement periods cut the log into segments, fit each from its own level, never
//! interpolated across.

use super::linear_model::Series;
use super::log::{Log, RawLog};
use pid_nostd::Twist;

/// A spacing of the measurements over this many median periods is a gap (rows missing;
/// a jitter of ±30 % is not one).
pub const GAP_PERIODS: f64 = 2.5;

/// A segment shorter than this many measurements pins nothing and is left out.
const MIN_SEGMENT_SAMPLES: usize = 10;

/// The log cut at its gaps, per channel, and what the cutting found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timeline {
    /// The segments of each channel (the same times on both).
    pub segments: Twist<Vec<Series>>,
    /// The gaps `(from, to)`, s.
    pub gaps: Vec<(f64, f64)>,
    /// The median spacing of the measurements, s.
    pub period_s: f64,
}

/// `raw` cut at its gaps, from the first time both a command and a measurement exist.
pub fn timeline(raw: &RawLog) -> Timeline {
    let start = match (raw.commands.first(), raw.measurements.first()) {
        (Some(c), Some(_)) => c.t_s,
        _ => return Timeline::default(),
    };
    let measurements: Vec<_> = raw.measurements.iter().filter(|m| m.t_s >= start).collect();
    // Half the span of two periods: a jitter that alternates short and long spacings
    // leaves it the period.
    let mut spacing: Vec<f64> = measurements
        .windows(3)
        .filter_map(|w| Some(0.5 * (w.get(2)?.t_s - w.first()?.t_s)))
        .collect();
    spacing.sort_by(f64::total_cmp);
    let period_s = spacing.get(spacing.len() / 2).copied().unwrap_or(0.0);
    let mut out = Timeline {
        period_s,
        ..Timeline::default()
    };
    let mut from = 0_usize;
    for i in 1..=measurements.len() {
        let cut = match (measurements.get(i - 1), measurements.get(i)) {
            (Some(a), Some(b)) if b.t_s - a.t_s > GAP_PERIODS * period_s => {
                out.gaps.push((a.t_s, b.t_s));
                true
            }
            (_, None) => true,
            _ => false,
        };
        if cut {
            if let Some(part) = measurements.get(from..i) {
                push_segment(&mut out, raw, part);
            }
            from = i;
        }
    }
    out
}

fn push_segment(out: &mut Timeline, raw: &RawLog, part: &[&super::resample::Timed]) {
    let (Some(first), Some(last)) = (part.first(), part.last()) else {
        return;
    };
    if part.len() < MIN_SEGMENT_SAMPLES {
        return;
    }
    // The command at the segment's start, then every change up to its end.
    let held = raw
        .commands
        .iter()
        .rposition(|c| c.t_s <= first.t_s)
        .unwrap_or(0);
    let commands: Vec<_> = raw
        .commands
        .iter()
        .skip(held)
        .take_while(|c| c.t_s <= last.t_s)
        .collect();
    let one = |pick: fn(&Twist<f64>) -> f64| Series {
        t_s: part.iter().map(|m| m.t_s).collect(),
        y: part.iter().map(|m| pick(&m.value)).collect(),
        changes: commands.iter().map(|c| (c.t_s, pick(&c.value))).fold(
            Vec::new(),
            |mut v: Vec<(f64, f64)>, c| {
                if v.last().is_none_or(|l| l.1 != c.1) {
                    v.push(c);
                }
                v
            },
        ),
    };
    out.segments.linear.push(one(|v| v.linear));
    out.segments.angular.push(one(|v| v.angular));
}

/// The part of `series` before `t_split`: the estimation part of SPEC §7.
pub fn before(series: &Series, t_split: f64) -> Series {
    let n = series.t_s.iter().take_while(|&&t| t < t_split).count();
    Series {
        t_s: series.t_s.iter().take(n).copied().collect(),
        y: series.y.iter().take(n).copied().collect(),
        changes: series
            .changes
            .iter()
            .copied()
            .filter(|c| c.0 < t_split)
            .collect(),
    }
}

/// One channel of the grid log as a [`Series`] at the grid's times with the commands at
/// their own (for the figure and the closed-loop test, which want the grid).
pub fn grid_series(log: &Log, linear: bool) -> Series {
    let pick = |v: &Twist<f64>| if linear { v.linear } else { v.angular };
    let channel = if linear { &log.linear } else { &log.angular };
    Series {
        t_s: log.t_s.clone(),
        y: channel.measured.clone(),
        changes: log
            .raw
            .commands
            .iter()
            .map(|c| (c.t_s, pick(&c.value)))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::resample::Timed;

    #[test]
    fn missing_rows_cut_the_log_and_jitter_does_not() {
        let at = |t_s: f64| Timed {
            t_s,
            value: Twist::new(t_s, -t_s),
        };
        let times: Vec<f64> = (0..100)
            .map(|k| k as f64 * 0.02 + if k % 2 == 0 { 0.005 } else { -0.005 })
            .filter(|t| !(1.0..1.5).contains(t))
            .collect();
        let raw = RawLog {
            commands: times.iter().map(|&t| at(t)).collect(),
            measurements: times.iter().map(|&t| at(t)).collect(),
        };
        let tl = timeline(&raw);
        assert_eq!(tl.gaps.len(), 1, "{:?}", tl.gaps);
        assert_eq!(tl.segments.linear.len(), 2);
        assert!((tl.period_s - 0.02).abs() < 0.011, "{}", tl.period_s);
        let second = &tl.segments.angular[1];
        assert_eq!(second.changes[0].0, second.t_s[0]);
    }
}
