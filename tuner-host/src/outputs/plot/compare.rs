//! `compare.svg`: one box plot of the test AE per algorithm.

use super::axis::{format_value, Scale};
use super::canvas::palette::{BLACK, BLUE, SKY_BLUE};
use super::canvas::{font, legend_strip, render, Key, PlotError, CAPTION_PX, LABEL_PX, TITLE_PX};
use crate::outputs::atomic as output;
use plotters::prelude::*;
use std::path::Path;

const SIZE: (u32, u32) = (1100, 620);
const LEGEND_PX: u32 = 40;

/// The `q`-quantile of sorted `v` with linear interpolation (as `compare.md`'s).
fn quantile(v: &[f64], q: f64) -> f64 {
    let Some(last) = v.len().checked_sub(1) else {
        return f64::NAN;
    };
    let pos = q * last as f64;
    let i = pos.floor() as usize;
    let a = v.get(i).copied().unwrap_or(f64::NAN);
    let b = v.get(i + 1).copied().unwrap_or(a);
    a + (pos - pos.floor()) * (b - a)
}

/// The algorithms in the order of their first row, each with its finite values sorted.
fn groups(rows: &[(String, f32)]) -> Vec<(&str, Vec<f64>)> {
    let mut out: Vec<(&str, Vec<f64>)> = Vec::new();
    for (name, value) in rows {
        let at = match out.iter().position(|(n, _)| n == name) {
            Some(i) => i,
            None => {
                out.push((name.as_str(), Vec::new()));
                out.len() - 1
            }
        };
        if let Some((_, values)) = out.get_mut(at) {
            if value.is_finite() {
                values.push(f64::from(*value));
            }
        }
    }
    for (_, values) in &mut out {
        values.sort_by(f64::total_cmp);
    }
    out
}

/// `compare.svg` as a string: for each algorithm (in the order of `rows`), a box from the
/// first to the third quartile of its test AE with the median marked, whiskers to the
/// smallest and largest run, and every run as a dot. `rows` are (algorithm, test AE
/// linear + angular), one per run; non-finite values (failed runs) are left out.
///
/// # Errors
/// Drawing failed.
pub fn compare_svg_string(rows: &[(String, f32)]) -> Result<String, PlotError> {
    let groups = groups(rows);
    render(SIZE, |root| {
        let root = root.titled(
            "Test AE per algorithm, same evaluation budget",
            font(TITLE_PX),
        )?;
        let (area, legend) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_PX);
        let scale = Scale::fit(groups.iter().flat_map(|(_, v)| v.iter().copied()), true);
        // A segmented range `0..k` has k + 1 categories.
        let n = i32::try_from(groups.len()).unwrap_or(i32::MAX).max(1);
        let names: Vec<&str> = groups.iter().map(|(name, _)| *name).collect();
        let mut chart = ChartBuilder::on(&area)
            .caption(
                "box: quartiles, bar: median, whiskers: min–max, dots: runs (seeds)",
                font(CAPTION_PX),
            )
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d((0..n - 1).into_segmented(), scale.coord())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("algorithm")
            .y_desc(format!(
                "test AE, linear + angular (m/s + rad/s{})",
                scale.suffix()
            ))
            .x_labels(names.len().max(1))
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => usize::try_from(*i)
                    .ok()
                    .and_then(|i| names.get(i))
                    .map_or(String::new(), |s| s.to_string()),
                SegmentValue::Last => String::new(),
            })
            .y_label_formatter(&|v| scale.label(*v))
            .label_style(font(LABEL_PX))
            .axis_desc_style(font(LABEL_PX))
            .light_line_style(TRANSPARENT)
            .draw()?;
        for (i, (_, values)) in groups.iter().enumerate() {
            let Ok(i) = i32::try_from(i) else { break };
            let (Some(&min), Some(&max)) = (values.first(), values.last()) else {
                continue;
            };
            let at = |v: f64| scale.to_axis(v);
            let (q1, median, q3) = (
                quantile(values, 0.25),
                quantile(values, 0.5),
                quantile(values, 0.75),
            );
            let centre = SegmentValue::CenterOf(i);
            // Boxes are drawn in pixels around their category's centre, anchored at data
            // points: a segmented axis has no positions between categories.
            let px = |v: f64| chart.backend_coord(&(centre.clone(), at(v))).1;
            let (y1, y3, ym, ylo, yhi) = (px(q1), px(q3), px(median), px(min), px(max));
            let anchor = |v: f64| EmptyElement::at((centre.clone(), at(v)));
            const HALF: i32 = 24;
            chart.draw_series([anchor(q3)
                + Rectangle::new([(-HALF, 0), (HALF, y1 - y3)], SKY_BLUE.mix(0.6).filled())
                + Rectangle::new([(-HALF, 0), (HALF, y1 - y3)], BLUE.stroke_width(2))
                + PathElement::new(vec![(0, 0), (0, yhi - y3)], BLUE.stroke_width(2))
                + PathElement::new(
                    vec![(-HALF / 2, yhi - y3), (HALF / 2, yhi - y3)],
                    BLUE.stroke_width(2),
                )
                + PathElement::new(vec![(0, y1 - y3), (0, ylo - y3)], BLUE.stroke_width(2))
                + PathElement::new(
                    vec![(-HALF / 2, ylo - y3), (HALF / 2, ylo - y3)],
                    BLUE.stroke_width(2),
                )
                + PathElement::new(
                    vec![(-HALF, ym - y3), (HALF, ym - y3)],
                    BLACK.stroke_width(3),
                )
                + Text::new(
                    format!("median {}", format_value(median)),
                    (-HALF, (yhi - y3).min(0) - 22),
                    font(LABEL_PX),
                )])?;
            chart.draw_series(
                values
                    .iter()
                    .map(|v| anchor(*v) + Circle::new((HALF + 10, 0), 3, BLACK.filled())),
            )?;
        }
        legend_strip(
            &legend,
            &[
                (Key::Band(SKY_BLUE, 0.6), "interquartile range"),
                (Key::Line(BLACK, 3), "median"),
                (Key::Line(BLUE, 2), "min–max"),
            ],
        )
    })
}

/// Writes [`compare_svg_string`] of `rows` to `path`, atomically.
///
/// # Errors
/// Drawing failed, or the file could not be written.
pub fn compare_svg(path: &Path, rows: &[(String, f32)]) -> Result<(), PlotError> {
    output::write_text(path, output::Durability::Synced, &compare_svg_string(rows)?)?;
    Ok(())
}
