//! The step-response figure: desired against measured velocity, train and test routes.

use super::axis::{format_value, Scale};
use super::canvas::palette::{BLACK, BLUE, BLUISH_GREEN, ORANGE, REDDISH_PURPLE, VERMILLION};
use super::canvas::{
    font, legend_strip, render, Key, PlotError, CAPTION_PX, LABEL_PX, NOTE_PX, TITLE_PX,
};
use crate::genome::Channel;
use plant_model::{ChannelMetrics, EpisodeReport, Route, Sample, StepMetrics, SAMPLE_TIME_S};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

const SIZE: (u32, u32) = (1400, 920);
const LEGEND_PX: u32 = 40;
/// The steady-state error is the mean |e| over a segment's last 0.5 s (plant-model).
const STEADY_STATE_SAMPLES: usize = 25;

/// One route's step response, as [`crate::evaluation::ClosedLoop::step_response`] returns it.
#[derive(Clone, Copy, Debug)]
pub struct StepPanel<'a> {
    /// `train` or `test`, for the panel titles.
    pub route_name: &'a str,
    /// The route that was run.
    pub route: &'a Route,
    /// Its metrics (the marked rise time, overshoot and steady-state error).
    pub report: &'a EpisodeReport,
    /// One sample per 50 Hz period.
    pub samples: &'a [Sample],
}

impl StepPanel<'_> {
    fn setpoint(&self, channel: Channel, s: &Sample) -> f64 {
        f64::from(match channel {
            Channel::Linear => s.setpoint.linear,
            Channel::Angular => s.setpoint.angular,
        })
    }

    fn measured(&self, channel: Channel, s: &Sample) -> f64 {
        f64::from(match channel {
            Channel::Linear => s.measurement.linear,
            Channel::Angular => s.measurement.angular,
        })
    }

    fn command(&self, channel: Channel, s: &Sample) -> f64 {
        f64::from(match channel {
            Channel::Linear => s.command.linear,
            Channel::Angular => s.command.angular,
        })
    }

    fn metrics(&self, channel: Channel) -> &ChannelMetrics {
        match channel {
            Channel::Linear => &self.report.linear,
            Channel::Angular => &self.report.angular,
        }
    }

    fn segment_setpoint(&self, channel: Channel, segment: usize) -> f64 {
        self.route.segments().get(segment).map_or(0.0, |s| {
            f64::from(match channel {
                Channel::Linear => s.linear,
                Channel::Angular => s.angular,
            })
        })
    }
}

/// Where a step's marks go, from its samples.
struct StepMarks {
    /// Segment start and end, s.
    start_s: f64,
    end_s: f64,
    base: f64,
    target: f64,
    /// 10 % crossing, s (interpolated as plant-model does).
    t10_s: Option<f64>,
    /// The sample furthest beyond the setpoint in the step's direction.
    peak: (f64, f64),
}

fn step_marks(panel: &StepPanel<'_>, channel: Channel, step: &StepMetrics) -> Option<StepMarks> {
    let first: usize = (0..step.segment)
        .map(|i| panel.route.segment_samples(i))
        .sum();
    let n = panel.route.segment_samples(step.segment);
    let samples = panel.samples.get(first..first + n)?;
    let base = match step.segment {
        0 => 0.0,
        s => panel.segment_setpoint(channel, s - 1),
    };
    let target = panel.segment_setpoint(channel, step.segment);
    let amplitude = target - base;
    let start_s = f64::from(samples.first()?.t_s);
    let progress = |s: &Sample| (panel.measured(channel, s) - base) / amplitude;
    let mut t10_s = None;
    let mut previous = 0.0;
    let mut peak = (start_s, f64::NEG_INFINITY, base);
    for (j, s) in samples.iter().enumerate() {
        let p = progress(s);
        if t10_s.is_none() && j > 0 && p >= 0.1 {
            let frac = if p > previous {
                (0.1 - previous) / (p - previous)
            } else {
                1.0
            };
            t10_s = Some(start_s + ((j - 1) as f64 + frac) * f64::from(SAMPLE_TIME_S));
        }
        if p > peak.1 {
            peak = (f64::from(s.t_s), p, panel.measured(channel, s));
        }
        previous = p;
    }
    Some(StepMarks {
        start_s,
        end_s: start_s + n as f64 * f64::from(SAMPLE_TIME_S),
        base,
        target,
        t10_s,
        peak: (peak.0, peak.2),
    })
}

fn unit(channel: Channel) -> &'static str {
    match channel {
        Channel::Linear => "m/s",
        Channel::Angular => "rad/s",
    }
}

fn channel_name(channel: Channel) -> &'static str {
    match channel {
        Channel::Linear => "Linear",
        Channel::Angular => "Angular",
    }
}

/// `step.svg`: for each channel (rows) and route (columns), the desired and measured
/// velocity and, on the right axis, the controller's command; each step's rise time
/// (10–90 %), overshoot peak and steady-state window marked and their values written.
///
/// # Errors
/// Drawing failed.
pub fn step_svg(train: &StepPanel<'_>, test: &StepPanel<'_>) -> Result<String, PlotError> {
    render(SIZE, |root| {
        let root = root.titled(
            "Step response of the best gains, train and test routes",
            font(TITLE_PX),
        )?;
        let (panels, legend) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_PX);
        let areas = panels.split_evenly((2, 2));
        let cells = [
            (Channel::Linear, train),
            (Channel::Linear, test),
            (Channel::Angular, train),
            (Channel::Angular, test),
        ];
        for (area, (channel, panel)) in areas.iter().zip(cells) {
            draw_panel(area, channel, panel)?;
        }
        legend_strip(
            &legend,
            &[
                (Key::Line(BLACK, 1), "desired"),
                (Key::Line(BLUE, 3), "measured"),
                (Key::Line(REDDISH_PURPLE, 1), "command u (right axis)"),
                (Key::Line(VERMILLION, 4), "rise time, 10–90 %"),
                (Key::Marker(ORANGE), "overshoot peak"),
                (
                    Key::Line(BLUISH_GREEN, 4),
                    "steady-state window (last 0.5 s)",
                ),
            ],
        )
    })
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    channel: Channel,
    panel: &StepPanel<'_>,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let samples = panel.samples;
    let duration = f64::from(panel.route.duration_s()).max(f64::from(SAMPLE_TIME_S));
    let values = samples
        .iter()
        .flat_map(|s| [panel.setpoint(channel, s), panel.measured(channel, s)]);
    let fitted = Scale::fit(values, false);
    // Headroom above and below for the step notes.
    let span = fitted.range.1 - fitted.range.0;
    let y = Scale {
        log: false,
        range: (fitted.range.0 - 0.3 * span, fitted.range.1 + 0.3 * span),
    };
    let u = Scale::fit(samples.iter().map(|s| panel.command(channel, s)), false);
    let levels: Vec<String> = panel
        .route
        .segments()
        .iter()
        .enumerate()
        .map(|(i, _)| format_value(panel.segment_setpoint(channel, i)))
        .collect();
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{} velocity, {} route ({} {})",
                channel_name(channel),
                panel.route_name,
                levels.join(" → "),
                unit(channel)
            ),
            font(CAPTION_PX),
        )
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .right_y_label_area_size(64)
        .build_cartesian_2d(0.0..duration, y.axis())?
        .set_secondary_coord(0.0..duration, u.axis());
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(format!("velocity ({})", unit(channel)))
        .y_label_formatter(&|v| format_value(*v))
        .x_label_formatter(&|v| format_value(*v))
        .label_style(font(LABEL_PX))
        .axis_desc_style(font(LABEL_PX))
        .light_line_style(TRANSPARENT)
        .draw()?;
    chart
        .configure_secondary_axes()
        .y_desc("command u (controller output)")
        .y_label_formatter(&|v| format_value(*v))
        .label_style(font(LABEL_PX))
        .axis_desc_style(font(LABEL_PX))
        .draw()?;
    let t = |s: &Sample| f64::from(s.t_s);
    chart.draw_secondary_series(LineSeries::new(
        samples.iter().map(|s| (t(s), panel.command(channel, s))),
        REDDISH_PURPLE.mix(0.8).stroke_width(1),
    ))?;
    // Desired thin on top of measured thick, so both show where they coincide.
    chart.draw_series(LineSeries::new(
        samples.iter().map(|s| (t(s), panel.measured(channel, s))),
        BLUE.stroke_width(3),
    ))?;
    chart.draw_series(LineSeries::new(
        samples.iter().map(|s| (t(s), panel.setpoint(channel, s))),
        BLACK.stroke_width(1),
    ))?;
    for step in &panel.metrics(channel).steps {
        if let Some(marks) = step_marks(panel, channel, step) {
            mark_step(&mut chart, channel, step, &marks, y.range)?;
        }
    }
    Ok(())
}

/// One step's marks on its panel: the rise time, the overshoot peak, the steady-state
/// window, and a note with their values on the side away from where the response
/// settles (`y_range`: the panel's velocity axis).
fn mark_step<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    channel: Channel,
    step: &StepMetrics,
    marks: &StepMarks,
    y_range: (f64, f64),
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    if let (Some(t10), Some(rise)) = (marks.t10_s, step.rise_time_s) {
        let level = marks.base + 0.5 * (marks.target - marks.base);
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(t10, level), (t10 + f64::from(rise), level)],
            VERMILLION.stroke_width(4),
        )))?;
    }
    if step.overshoot_pct > 0.0 {
        chart.draw_series(std::iter::once(TriangleMarker::new(
            marks.peak,
            6,
            ORANGE.filled(),
        )))?;
    }
    let window_s = STEADY_STATE_SAMPLES as f64 * f64::from(SAMPLE_TIME_S);
    chart.draw_series(std::iter::once(PathElement::new(
        vec![
            ((marks.end_s - window_s).max(marks.start_s), marks.target),
            (marks.end_s, marks.target),
        ],
        BLUISH_GREEN.stroke_width(4),
    )))?;
    // The note sits on the side of the plot away from where the response settles.
    let (lo, hi) = y_range;
    let note_y = if marks.target > (lo + hi) / 2.0 {
        lo + 0.22 * (hi - lo)
    } else {
        hi - 0.03 * (hi - lo)
    };
    let note_x = marks.start_s + 0.3 * (marks.end_s - marks.start_s);
    let mut note = MultiLineText::<_, String>::new((note_x, note_y), font(NOTE_PX));
    note.push_line(match step.rise_time_s {
        Some(r) => format!("rise {} s", format_value(f64::from(r))),
        None => "rise: 90 % not reached".to_string(),
    });
    note.push_line(format!(
        "overshoot {} %",
        format_value(f64::from(step.overshoot_pct))
    ));
    note.push_line(format!(
        "steady-state error {} {}",
        format_value(f64::from(step.steady_state_error)),
        unit(channel)
    ));
    chart.draw_series(std::iter::once(note))?;
    Ok(())
}
