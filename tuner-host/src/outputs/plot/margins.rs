//! `margins.svg` (`--plot`): per channel, the Nyquist plot of the loop `L` near −1 with
//! the circle of radius 1/Ms about −1 (the closest approach of `L`), and the Bode plot of
//! `L` (magnitude and phase against frequency) with the gain margin marked at the phase
//! crossover and the phase margin at the gain crossover (docs/margins.md).

use super::axis::format_value;
use super::canvas::palette::{BLACK, BLUE, ORANGE, VERMILLION};
use super::canvas::{font, legend_strip, render, Key, PlotError, CAPTION_PX, LABEL_PX, TITLE_PX};
use crate::margins::complex::Complex;
use crate::margins::ChannelMargins;
use plotters::prelude::*;

const SIZE: (u32, u32) = (1400, 1100);
const LEGEND_PX: u32 = 40;
/// The Nyquist panel's window: around −1, where the margins are read.
const RE: (f64, f64) = (-3.0, 1.5);
const IM: (f64, f64) = (-2.5, 2.5);

/// One channel's figure: its name, margins and `L` on the grid (rad/s, value).
pub struct MarginsPanel<'a> {
    /// `linear` or `angular`.
    pub channel: &'a str,
    /// Its margins (the `margins` line's).
    pub margins: ChannelMargins,
    /// `L(e^{jωT})` against ω, rad/s, ascending.
    pub response: &'a [(f64, Complex)],
}

/// The runs of consecutive points inside the window (a curve leaving it is cut, not drawn
/// along its edge).
fn inside(points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (x, y) in points {
        if (RE.0..=RE.1).contains(&x) && (IM.0..=IM.1).contains(&y) {
            if let Some(run) = runs.last_mut() {
                run.push((x, y));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| r.len() > 1);
    runs
}

/// The phase of `L` in degrees, followed continuously along the grid.
fn unwrapped_phase(response: &[(f64, Complex)]) -> Vec<f64> {
    let mut out = Vec::with_capacity(response.len());
    let mut last: Option<(f64, f64)> = None;
    for (_, l) in response {
        let arg = l.arg();
        let phase = match last {
            Some((unwrapped, wrapped)) => {
                let mut d = arg - wrapped;
                while d > std::f64::consts::PI {
                    d -= std::f64::consts::TAU;
                }
                while d <= -std::f64::consts::PI {
                    d += std::f64::consts::TAU;
                }
                unwrapped + d
            }
            // Start on the branch in (−270°, 90°]: an integrator's −90° lies inside it.
            None if arg > std::f64::consts::FRAC_PI_2 => arg - std::f64::consts::TAU,
            None => arg,
        };
        last = Some((phase, arg));
        out.push(phase.to_degrees());
    }
    out
}

fn nyquist<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &MarginsPanel<'_>,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let m = &panel.margins;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{}: Nyquist of L, Ms = {} (circle: radius 1/Ms about −1)",
                panel.channel,
                format_value(f64::from(m.ms))
            ),
            font(CAPTION_PX),
        )
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(RE.0..RE.1, IM.0..IM.1)?;
    chart
        .configure_mesh()
        .x_desc("Re L")
        .y_desc("Im L")
        .x_label_formatter(&|v| format_value(*v))
        .y_label_formatter(&|v| format_value(*v))
        .label_style(font(LABEL_PX))
        .axis_desc_style(font(LABEL_PX))
        .light_line_style(TRANSPARENT)
        .draw()?;
    // L for ω ≥ 0, and its mirror image for ω ≤ 0.
    for sign in [1.0, -1.0] {
        for run in inside(panel.response.iter().map(|(_, l)| (l.re, sign * l.im))) {
            let style = if sign > 0.0 {
                BLUE.stroke_width(2)
            } else {
                BLUE.mix(0.4).stroke_width(1)
            };
            chart.draw_series(LineSeries::new(run, style))?;
        }
    }
    let circle = |centre: f64, radius: f64| {
        (0..=180).map(move |k| {
            let a = f64::from(k) * std::f64::consts::TAU / 180.0;
            (centre + radius * a.cos(), radius * a.sin())
        })
    };
    if m.ms.is_finite() && m.ms > 0.0 {
        for run in inside(circle(-1.0, 1.0 / f64::from(m.ms))) {
            chart.draw_series(LineSeries::new(run, VERMILLION.stroke_width(2)))?;
        }
    }
    for run in inside(circle(0.0, 1.0)) {
        chart.draw_series(LineSeries::new(run, BLACK.mix(0.3).stroke_width(1)))?;
    }
    chart.draw_series(std::iter::once(Cross::new(
        (-1.0, 0.0),
        7,
        BLACK.stroke_width(2),
    )))?;
    chart.draw_series(std::iter::once(Text::new(
        "−1".to_string(),
        (-1.05, 0.12),
        font(LABEL_PX),
    )))?;
    Ok(())
}

fn bode<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &MarginsPanel<'_>,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let m = &panel.margins;
    let (magnitude_area, phase_area) = area.split_vertically(area.dim_in_pixel().1 / 2);
    let first = panel.response.first().map_or(0.01, |p| p.0).max(1e-3);
    let last = panel
        .response
        .last()
        .map_or(first * 10.0, |p| p.0)
        .max(first * 10.0);
    // From two decades under the crossover, so the low-frequency slope does not squeeze
    // the part where the margins are.
    let crossover = f64::from(m.crossover_rad_s);
    let start = if crossover.is_finite() {
        (crossover / 100.0).max(first)
    } else {
        (last / 1e4).max(first)
    };
    let points: Vec<(f64, f64, f64)> = panel
        .response
        .iter()
        .zip(unwrapped_phase(panel.response))
        .filter(|((w, _), _)| *w >= start)
        .map(|((w, l), phase)| (*w, 20.0 * l.abs().max(1e-12).log10(), phase))
        .collect();
    let (db_lo, db_hi) = points.iter().fold((-20.0_f64, 20.0_f64), |(lo, hi), p| {
        (lo.min(p.1.max(-80.0)), hi.max(p.1.min(80.0)))
    });
    let (ph_lo, ph_hi) = points.iter().fold((-200.0_f64, 0.0_f64), |(lo, hi), p| {
        (lo.min(p.2.max(-1080.0)), hi.max(p.2.min(180.0)))
    });
    let gm = f64::from(m.gm_db);
    let pm = f64::from(m.pm_deg);
    let mut chart = ChartBuilder::on(&magnitude_area)
        .caption(
            format!(
                "{}: Bode of L, GM = {} dB at {} rad/s",
                panel.channel,
                format_value(gm),
                format_value(f64::from(m.gm_rad_s))
            ),
            font(CAPTION_PX),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(56)
        .build_cartesian_2d((start..last).log_scale(), db_lo..db_hi)?;
    chart
        .configure_mesh()
        .y_desc("|L| (dB)")
        .x_label_formatter(&|v| format_value(*v))
        .y_label_formatter(&|v| format_value(*v))
        .label_style(font(LABEL_PX))
        .axis_desc_style(font(LABEL_PX))
        .light_line_style(TRANSPARENT)
        .draw()?;
    chart.draw_series(LineSeries::new(
        points.iter().map(|p| (p.0, p.1)),
        BLUE.stroke_width(2),
    ))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(start, 0.0), (last, 0.0)],
        BLACK.mix(0.4).stroke_width(1),
    )))?;
    let w_gm = f64::from(m.gm_rad_s);
    if gm.is_finite() && w_gm.is_finite() && w_gm >= start && w_gm <= last {
        // The gain margin: from |L| at the phase crossover up (or down) to 0 dB.
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(w_gm, -gm), (w_gm, 0.0)],
            VERMILLION.stroke_width(3),
        )))?;
    }
    let mut chart = ChartBuilder::on(&phase_area)
        .caption(
            format!(
                "PM = {}° at {} rad/s",
                format_value(pm),
                format_value(crossover)
            ),
            font(CAPTION_PX),
        )
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d((start..last).log_scale(), ph_lo..ph_hi)?;
    chart
        .configure_mesh()
        .x_desc("frequency (rad/s)")
        .y_desc("phase of L (°)")
        .x_label_formatter(&|v| format_value(*v))
        .y_label_formatter(&|v| format_value(*v))
        .label_style(font(LABEL_PX))
        .axis_desc_style(font(LABEL_PX))
        .light_line_style(TRANSPARENT)
        .draw()?;
    chart.draw_series(LineSeries::new(
        points.iter().map(|p| (p.0, p.2)),
        BLUE.stroke_width(2),
    ))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(start, -180.0), (last, -180.0)],
        BLACK.mix(0.4).stroke_width(1),
    )))?;
    if pm.is_finite() && crossover.is_finite() && crossover >= start && crossover <= last {
        // The phase margin: from −180° to the phase at the gain crossover.
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(crossover, -180.0), (crossover, -180.0 + pm)],
            ORANGE.stroke_width(3),
        )))?;
    }
    Ok(())
}

/// `margins.svg` of `panels` (one row per channel), as SVG text.
///
/// # Errors
/// Drawing failed.
pub fn margins_svg(panels: &[MarginsPanel<'_>]) -> Result<String, PlotError> {
    render(SIZE, |root| {
        let root = root.titled(
            "Margins of the loop L = C·P per channel (docs/margins.md)",
            font(TITLE_PX),
        )?;
        let (rows, legend) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_PX);
        let rows = rows.split_evenly((panels.len().max(1), 1));
        for (row, panel) in rows.iter().zip(panels) {
            let (left, right) = row.split_horizontally(row.dim_in_pixel().0 * 45 / 100);
            nyquist(&left, panel)?;
            bode(&right, panel)?;
        }
        legend_strip(
            &legend,
            &[
                (Key::Line(BLUE, 2), "L (Nyquist: ω ≥ 0, light: ω ≤ 0)"),
                (Key::Line(VERMILLION, 2), "1/Ms circle about −1; GM"),
                (Key::Line(ORANGE, 3), "PM"),
                (Key::Line(BLACK, 1), "unit circle, 0 dB, −180°"),
            ],
        )
    })
}
