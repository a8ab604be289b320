//! `identify --plot`: `identify.svg`, per channel: measured against simulated velocity
//! over the whole log, the held-out part (where `fit_percent` is scored) shaded; under it
//! the residual (measured − model) and the command trace.

use super::axis::{format_value, Scale};
use super::canvas::palette::{BLACK, BLUE, BLUISH_GREEN, SKY_BLUE, VERMILLION};
use super::canvas::{font, legend_strip, render, Key, PlotError, CAPTION_PX, LABEL_PX, TITLE_PX};
use crate::identify::log::Log;
use crate::identify::Identification;
use plotters::prelude::*;

const SIZE: (u32, u32) = (1400, 1300);
const LEGEND_PX: u32 = 40;

/// The figure of `id` on `log`, as SVG text.
///
/// # Errors
/// Drawing failed.
pub fn identify_svg(log: &Log, id: &Identification) -> Result<String, PlotError> {
    render(SIZE, |root| {
        let root = root.titled(
            &format!(
                "Identified `{}` model: measured against simulated from rest",
                id.model.name()
            ),
            font(TITLE_PX),
        )?;
        let (panels, legend) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_PX);
        let areas = panels.split_evenly((2, 1));
        let t0 = log.t_s.first().copied().unwrap_or(0.0);
        let times: Vec<f64> = log.t_s.iter().map(|t| t - t0).collect();
        let split_s = times.get(id.split).copied().unwrap_or(0.0);
        let channels = [
            (
                "linear",
                "m/s",
                &log.linear.measured,
                id.simulated
                    .iter()
                    .map(|s| f64::from(s.linear))
                    .collect::<Vec<_>>(),
                id.fit_percent.linear,
            ),
            (
                "angular",
                "rad/s",
                &log.angular.measured,
                id.simulated.iter().map(|s| f64::from(s.angular)).collect(),
                id.fit_percent.angular,
            ),
        ];
        let commands = [&log.linear.command, &log.angular.command];
        for ((area, (name, unit, measured, simulated, fit)), command) in
            areas.iter().zip(channels).zip(commands)
        {
            let end = times.last().copied().unwrap_or(1.0).max(1e-3);
            let height = area.dim_in_pixel().1;
            let (area, lower) = area.split_vertically(height * 3 / 5);
            let (residual_area, command_area) = lower.split_vertically(height / 5);
            let residual: Vec<f64> = measured
                .iter()
                .zip(&simulated)
                .map(|(m, s)| m - s)
                .collect();
            trace(
                &residual_area,
                &times,
                &residual,
                &format!("{name}: residual, measured − model ({unit})"),
                BLUISH_GREEN,
            )?;
            trace(
                &command_area,
                &times,
                command,
                &format!("{name}: command"),
                BLACK,
            )?;
            let area = &area;
            let y = Scale::fit(measured.iter().chain(&simulated).copied(), false);
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!(
                        "{name} velocity; held out from {} s: fit {} %",
                        format_value(split_s),
                        format_value(fit)
                    ),
                    font(CAPTION_PX),
                )
                .margin(10)
                .x_label_area_size(42)
                .y_label_area_size(64)
                .build_cartesian_2d(0.0..end, y.axis())?;
            chart
                .configure_mesh()
                .x_desc("time from the log's start (s)")
                .y_desc(format!("velocity ({unit})"))
                .y_label_formatter(&|v| format_value(*v))
                .x_label_formatter(&|v| format_value(*v))
                .label_style(font(LABEL_PX))
                .axis_desc_style(font(LABEL_PX))
                .light_line_style(TRANSPARENT)
                .draw()?;
            let (lo, hi) = (y.axis().start, y.axis().end);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(split_s, lo), (end, hi)],
                SKY_BLUE.mix(0.15).filled(),
            )))?;
            chart.draw_series(LineSeries::new(
                times.iter().copied().zip(measured.iter().copied()),
                BLUE.stroke_width(3),
            ))?;
            chart.draw_series(LineSeries::new(
                times.iter().copied().zip(simulated),
                VERMILLION.stroke_width(1),
            ))?;
        }
        legend_strip(
            &legend,
            &[
                (Key::Line(BLUE, 3), "measured"),
                (Key::Line(VERMILLION, 1), "model, simulated from rest"),
                (
                    Key::Band(SKY_BLUE, 0.15),
                    "held out (fit_percent scored here)",
                ),
            ],
        )
    })
}

/// A small panel: `values` over `times`, titled `caption`.
fn trace<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    times: &[f64],
    values: &[f64],
    caption: &str,
    color: RGBColor,
) -> Result<(), PlotError>
where
    PlotError: From<DrawingAreaErrorKind<DB::ErrorType>>,
{
    let end = times.last().copied().unwrap_or(1.0).max(1e-3);
    let y = Scale::fit(values.iter().copied(), false);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(LABEL_PX))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..end, y.axis())?;
    chart
        .configure_mesh()
        .y_label_formatter(&|v| format_value(*v))
        .x_label_formatter(&|v| format_value(*v))
        .label_style(font(LABEL_PX))
        .light_line_style(TRANSPARENT)
        .y_labels(4)
        .draw()?;
    chart.draw_series(LineSeries::new(
        times.iter().copied().zip(values.iter().copied()),
        color.stroke_width(1),
    ))?;
    Ok(())
}
