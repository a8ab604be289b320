//! `identify --routes-out FILE`: a routes file (docs/routes.md, `--routes`) spanning the
//! speeds the log shows, so the tuner scores gains where the robot drives, not on the
//! paper's ±0.3.
//!
//! Each channel's span is the 5th to the 95th percentile of its measurement (the extremes
//! of a noisy log are noise). The train route holds the low end for 3 s, then the high
//! end for 3 s (the shape of the paper's −0.3 then 0.3); the test route holds one third of
//! the span, then five sixths, 3 s each (levels the search did not train on, as the
//! paper's 0.1 then 0.7). A channel that did not move keeps 0.

use super::log::Log;
use std::fmt::Write as _;

/// The `q`-quantile of `values` (nearest rank), 0 for none.
fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let i = ((v.len() - 1) as f64 * q).round() as usize;
    v.get(i).copied().unwrap_or(0.0)
}

/// A channel's span `(low, high)`: the 5th and 95th percentiles of its measurement.
fn span(measured: &[f64]) -> (f64, f64) {
    (quantile(measured, 0.05), quantile(measured, 0.95))
}

/// Rounded to 3 decimals, so the file reads as a person would write it.
fn level(v: f64) -> f64 {
    (v * 1e3).round() / 1e3
}

/// The routes file's text for `log` (`identify` names the log in its first line).
pub fn routes_toml(log: &Log, source: &str) -> String {
    let (lin, ang) = (span(&log.linear.measured), span(&log.angular.measured));
    let at = |s: (f64, f64), f: f64| level(s.0 + f * (s.1 - s.0));
    let mut out = format!(
        "# Routes spanning the speeds of {source} (5th to 95th percentile of each\n\
         # measurement: linear {:.3} to {:.3}, angular {:.3} to {:.3}), written by\n\
         # `tuner-host identify --routes-out`. Use: tuner-host --routes FILE ...\n",
        lin.0, lin.1, ang.0, ang.1
    );
    for (route, fractions) in [("train", [0.0, 1.0]), ("test", [1.0 / 3.0, 5.0 / 6.0])] {
        for f in fractions {
            let _ = write!(
                out,
                "\n[[{route}]]\nduration_s = 3.0\nlinear = {:?}\nangular = {:?}\n",
                at(lin, f),
                at(ang, f)
            );
        }
    }
    out
}
