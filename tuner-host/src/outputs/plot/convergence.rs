//! `convergence.svg`: how good each tuner is after N evaluations — the median over seeds
//! of the best train AE so far against evaluations (log axes), an inter-quartile band per
//! algorithm, and the classical rules (a few evaluations each) as markers.

use super::axis::Scale;
use super::canvas::palette::{
    BLACK, BLUE, BLUISH_GREEN, ORANGE, REDDISH_PURPLE, SKY_BLUE, VERMILLION,
};
use super::canvas::{font, legend_strip, render, Key, PlotError, CAPTION_PX, LABEL_PX, TITLE_PX};
use crate::outputs::atomic as output;
use plotters::prelude::*;
use std::path::Path;

const SIZE: (u32, u32) = (1100, 660);
const LEGEND_PX: u32 = 40;

/// One search's curve.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvergenceCurve {
    /// Its name in the legend.
    pub name: String,
    /// `(evaluations, first quartile, median, third quartile)` of the best train AE so
    /// far, increasing in evaluations.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// One classical rule's result.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvergenceMarker {
    /// Its name in the legend.
    pub name: String,
    /// Evaluations it spent.
    pub evaluations: f64,
    /// Its (median) train AE.
    pub ae: f64,
}

const CURVE_COLOURS: [RGBColor; 5] = [VERMILLION, ORANGE, SKY_BLUE, BLUISH_GREEN, BLUE];
const MARKER_COLOURS: [RGBColor; 2] = [REDDISH_PURPLE, BLACK];

/// `convergence.svg` as a string (see the module docs). Non-finite values are left out.
///
/// # Errors
/// Drawing failed.
pub fn convergence_svg_string(
    curves: &[ConvergenceCurve],
    markers: &[ConvergenceMarker],
) -> Result<String, PlotError> {
    let xs = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .chain(markers.iter().map(|m| m.evaluations))
        .chain([1.0, 10.0])
        .filter(|v| v.is_finite() && *v > 0.0);
    let ys = curves
        .iter()
        .flat_map(|c| c.points.iter().flat_map(|p| [p.1, p.2, p.3]))
        .chain(markers.iter().map(|m| m.ae))
        .filter(|v| v.is_finite() && *v > 0.0);
    let (xs, ys): (Vec<f64>, Vec<f64>) = (xs.collect(), ys.collect());
    render(SIZE, |root| {
        let root = root.titled("Best train AE against evaluations", font(TITLE_PX))?;
        let (area, legend) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_PX);
        let x_scale = Scale::fit(xs.iter().copied(), true);
        let y_scale = Scale::fit(ys.iter().copied(), true);
        let mut chart = ChartBuilder::on(&area)
            .caption(
                "line: median over seeds, band: interquartile range, markers: classical rules",
                font(CAPTION_PX),
            )
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(x_scale.coord(), y_scale.coord())?;
        chart
            .configure_mesh()
            .x_desc(format!("evaluations{}", x_scale.suffix()))
            .y_desc(format!(
                "best train AE so far, linear + angular{}",
                y_scale.suffix()
            ))
            .x_label_formatter(&|v| x_scale.label(*v))
            .y_label_formatter(&|v| y_scale.label(*v))
            .label_style(font(LABEL_PX))
            .axis_desc_style(font(LABEL_PX))
            .light_line_style(TRANSPARENT)
            .draw()?;
        let at = |x: f64, y: f64| (x_scale.to_axis(x), y_scale.to_axis(y));
        let mut keys: Vec<(Key, String)> = Vec::new();
        for (curve, colour) in curves.iter().zip(CURVE_COLOURS.iter().cycle()) {
            let finite: Vec<&(f64, f64, f64, f64)> = curve
                .points
                .iter()
                .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.2 > 0.0 && p.3 > 0.0)
                .filter(|p| p.1.is_finite() && p.2.is_finite() && p.3.is_finite())
                .collect();
            let mut band: Vec<(f64, f64)> = finite.iter().map(|p| at(p.0, p.3)).collect();
            band.extend(finite.iter().rev().map(|p| at(p.0, p.1)));
            if band.len() >= 3 {
                chart.draw_series([Polygon::new(band, colour.mix(0.18).filled())])?;
            }
            chart.draw_series([PathElement::new(
                finite.iter().map(|p| at(p.0, p.2)).collect::<Vec<_>>(),
                colour.stroke_width(3),
            )])?;
            keys.push((Key::Line(*colour, 3), curve.name.clone()));
        }
        for (marker, colour) in markers.iter().zip(MARKER_COLOURS.iter().cycle()) {
            if !(marker.ae > 0.0 && marker.evaluations > 0.0) {
                continue;
            }
            chart.draw_series([TriangleMarker::new(
                at(marker.evaluations, marker.ae),
                9,
                colour.filled(),
            )])?;
            keys.push((Key::Marker(*colour), marker.name.clone()));
        }
        let entries: Vec<(Key, &str)> = keys.iter().map(|(k, n)| (*k, n.as_str())).collect();
        legend_strip(&legend, &entries)
    })
}

/// Writes [`convergence_svg_string`] to `path`, atomically.
///
/// # Errors
/// Drawing failed, or the file could not be written.
pub fn convergence_svg(
    path: &Path,
    curves: &[ConvergenceCurve],
    markers: &[ConvergenceMarker],
) -> Result<(), PlotError> {
    output::write_text(
        path,
        output::Durability::Synced,
        &convergence_svg_string(curves, markers)?,
    )?;
    Ok(())
}
