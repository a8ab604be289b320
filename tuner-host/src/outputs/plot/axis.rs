//! Value axes: linear, or log10 when the values span decades, with round ticks.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use std::ops::Range;

/// How values map onto a value axis: as they are, or as `log10` when they are all
/// positive and span a decade or more (gains from 1e-12 to 0.1 are otherwise a flat
/// line at zero and a spike).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Scale {
    pub(super) log: bool,
    /// The axis range, in axis units (`log10` of the value when `log`).
    pub(super) range: (f64, f64),
}

impl Scale {
    /// The scale that shows every finite value of `values`, with a margin. With
    /// `allow_log`, a log axis when the positive values span a decade or more (a zero,
    /// such as an unused `k_i`, then sits on the axis' floor).
    pub(super) fn fit(values: impl Iterator<Item = f64> + Clone, allow_log: bool) -> Self {
        let extent = |it: &mut dyn Iterator<Item = f64>| {
            it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            })
        };
        let (lo, hi) = extent(&mut values.clone().filter(|v| v.is_finite()));
        if !lo.is_finite() {
            return Self {
                log: false,
                range: (0.0, 1.0),
            };
        }
        let (plo, phi) = extent(&mut values.filter(|v| v.is_finite() && *v > 0.0));
        let log = allow_log && lo >= 0.0 && plo.is_finite() && phi / plo >= 10.0;
        let (lo, hi) = if log {
            (plo.log10(), phi.log10())
        } else {
            (lo, hi)
        };
        let span = hi - lo;
        let pad = if span > 0.0 {
            span * 0.06
        } else if log {
            0.5
        } else {
            (hi.abs() * 0.1).max(1e-3)
        };
        Self {
            log,
            range: (lo - pad, hi + pad),
        }
    }

    pub(super) fn axis(self) -> Range<f64> {
        self.range.0..self.range.1
    }

    /// A value in axis units; on a log axis, zero (or less) is the axis' floor.
    pub(super) fn to_axis(self, v: f64) -> f64 {
        if !self.log {
            v
        } else if v > 0.0 {
            v.log10()
        } else {
            self.range.0
        }
    }

    /// The tick positions, in axis units: on a log axis 1, 2, 5 × 10^k over up to two
    /// and a half decades and powers of ten beyond; otherwise 1, 2, 5 × 10^k steps.
    pub(super) fn ticks(self) -> Vec<f64> {
        let (lo, hi) = self.range;
        let mut ticks = Vec::new();
        if self.log {
            let decades = hi - lo;
            let (mantissas, every): (&[f64], i64) = if decades <= 2.5 {
                (&[1.0, 2.0, 5.0], 1)
            } else {
                (&[1.0], (decades / 12.0).ceil().max(1.0) as i64)
            };
            let (first, last) = (lo.floor() as i64, hi.ceil() as i64);
            for k in (first..=last).filter(|k| k.rem_euclid(every) == 0) {
                for m in mantissas {
                    let v = k as f64 + m.log10();
                    if (lo..=hi).contains(&v) {
                        ticks.push(v);
                    }
                }
            }
        } else {
            let raw = (hi - lo) / 8.0;
            let magnitude = 10f64.powf(raw.log10().floor());
            let step = [1.0, 2.0, 5.0, 10.0]
                .into_iter()
                .map(|m| m * magnitude)
                .find(|s| *s >= raw)
                .unwrap_or(raw);
            let first = (lo / step).ceil() as i64;
            let last = (hi / step).floor() as i64;
            ticks.extend((first..=last).map(|i| i as f64 * step));
        }
        ticks
    }

    /// The value axis for plotters, with [`Scale::ticks`].
    pub(super) fn coord(self) -> TickedAxis {
        TickedAxis {
            linear: self.axis().into(),
            ticks: self.ticks(),
        }
    }

    /// The label of an axis position.
    pub(super) fn label(self, axis_value: f64) -> String {
        if self.log {
            format_value(10f64.powf(axis_value))
        } else {
            format_value(axis_value)
        }
    }

    /// Appended to an axis description.
    pub(super) fn suffix(self) -> &'static str {
        if self.log {
            ", log scale"
        } else {
            ""
        }
    }
}

/// A linear axis (in [`Scale`]'s axis units) with the ticks [`Scale::ticks`] chose, no
/// minor ones: plotters' own choice would put log axes' ticks between powers of ten.
pub(super) struct TickedAxis {
    linear: RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ranged for TickedAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.linear.map(value, limit)
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.linear.range()
    }
}

/// A short, readable number: up to 3 significant digits, `1e-7` style when very small or
/// large.
pub(super) fn format_value(v: f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        return "0".into();
    }
    if !(1e-3..1e4).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    let decimals = (2 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_spanning_decades_get_a_log_axis_and_power_of_ten_labels() {
        let s = Scale::fit([1e-12, 0.0, 3e-3, 0.2].into_iter(), true);
        assert_eq!(s.to_axis(0.0), s.range.0);
        assert!(s.log);
        assert_eq!(s.label(-7.0), "1e-7");
        assert_eq!(s.label(-1.0), "0.1");
        assert!(!Scale::fit([1e-12, 0.2].into_iter(), false).log);
        let linear = Scale::fit([-0.3, 0.3].into_iter(), true);
        assert!(!linear.log);
        assert!(linear.range.0 < -0.3 && linear.range.1 > 0.3);
        let labels: Vec<String> = linear
            .ticks()
            .into_iter()
            .map(|t| linear.label(t))
            .collect();
        assert_eq!(labels, ["-0.3", "-0.2", "-0.1", "0", "0.1", "0.2", "0.3"]);
        let ae = Scale::fit([0.028, 1.4].into_iter(), true);
        let labels: Vec<String> = ae.ticks().into_iter().map(|t| ae.label(t)).collect();
        assert_eq!(labels, ["0.05", "0.1", "0.2", "0.5", "1"]);
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(format_value(0.25), "0.25");
        assert_eq!(format_value(12.5), "12.5");
        assert_eq!(format_value(1500.0), "1500");
        assert_eq!(format_value(2e-5), "2e-5");
        assert_eq!(format_value(0.0), "0");
    }
}
