//! `--plot`: the paper's three figures of a run, and the comparison's box plot, as SVG.
//!
//! - `params.svg`: the six gains of the best individual over generations;
//! - `ae.svg`: the best AE per channel over generations, with the population's
//!   min–median–max;
//! - `step.svg`: desired against measured velocity on the train and test routes, the
//!   command on a second axis, rise time, overshoot and steady-state error marked;
//! - `margins.svg`: per channel, the Nyquist plot of the loop with the 1/Ms circle about
//!   −1, and its Bode plot with the gain and phase margins marked;
//! - `compare.svg`: per-algorithm box plots of the test AE (`tuner-host compare`);
//! - `convergence.svg`: the best train AE against evaluations per algorithm, median and
//!   interquartile band over seeds, classical rules as markers (`tuner-host compare`);
//! - `identify.svg`: measured against simulated velocity of an identified model, the
//!   held-out part shaded (`tuner-host identify --plot`).
//!
//! Every figure is rendered into a string with plotters' SVG backend and written
//! atomically. Text is measured with the DejaVu Sans the crate carries (registered with
//! plotters' `ab_glyph` text), so plotting needs no system font and no C library; the SVG
//! names the `sans-serif` family, which every viewer has. Colours are the Okabe–Ito
//! palette, which stays distinct under the common colour-vision deficiencies. No timestamp
//! or other run-time detail goes in: the same run gives the same bytes.

mod axis;
mod canvas;
mod compare;
mod convergence;
mod generations;
mod identify;
mod margins;
mod step;

pub use compare::{compare_svg, compare_svg_string};
pub use convergence::{
    convergence_svg, convergence_svg_string, ConvergenceCurve, ConvergenceMarker,
};
pub use generations::{ae_svg, params_svg};
pub use identify::identify_svg;
pub use margins::{margins_svg, MarginsPanel};
pub use step::{step_svg, StepPanel};

pub use canvas::PlotError;

use super::atomic as output;
use crate::evaluation::ClosedLoop;
use crate::run::RunResult;
use plant_model::Route;
use std::path::Path;

/// Writes `params.svg`, `ae.svg`, `step.svg` and `margins.svg` of `result` into `dir`
/// (which exists).
/// The step responses are re-run from rest on `closed_loop`, as `step_*.csv` are.
///
/// # Errors
/// The first figure that could not be drawn or written.
pub fn write_run_figures(
    dir: &Path,
    durability: output::Durability,
    closed_loop: &ClosedLoop,
    result: &RunResult,
) -> Result<(), PlotError> {
    output::write_text(
        &dir.join("params.svg"),
        durability,
        &params_svg(&result.history)?,
    )?;
    output::write_text(
        &dir.join("ae.svg"),
        durability,
        &ae_svg(&result.history, result.selection)?,
    )?;
    let (train_route, test_route) = (crate::routes::train(), crate::routes::test());
    let response = |route: &Route| {
        closed_loop
            .step_response(&result.config, route)
            .map_err(|e| PlotError::Draw(format!("the best configuration is invalid: {e}")))
    };
    let (train_report, train_samples) = response(&train_route)?;
    let (test_report, test_samples) = response(&test_route)?;
    let svg = step_svg(
        &StepPanel {
            route_name: "train",
            route: &train_route,
            report: &train_report,
            samples: &train_samples,
        },
        &StepPanel {
            route_name: "test",
            route: &test_route,
            report: &test_report,
            samples: &test_samples,
        },
    )?;
    output::write_text(&dir.join("step.svg"), durability, &svg)?;
    output::write_text(
        &dir.join("margins.svg"),
        durability,
        &run_margins_svg(closed_loop, result)?,
    )?;
    Ok(())
}

/// `margins.svg` of the result's gains on the run's plant.
fn run_margins_svg(closed_loop: &ClosedLoop, result: &RunResult) -> Result<String, PlotError> {
    use crate::genome::Channel;
    use crate::margins::{preset_form, PlantResponse};
    let plant = closed_loop.plant();
    let response = PlantResponse::new(plant).map_err(PlotError::Draw)?;
    let form = preset_form(plant);
    let config = &result.config;
    let curves = [
        (Channel::Linear, &config.linear),
        (Channel::Angular, &config.angular),
    ]
    .map(|(channel, pid)| {
        (
            channel,
            response.channel_margins(channel, pid, form),
            response.loop_response(channel, pid, form),
        )
    });
    let panels: Vec<MarginsPanel<'_>> = curves
        .iter()
        .map(|(channel, margins, curve)| MarginsPanel {
            channel: channel.name(),
            margins: *margins,
            response: curve,
        })
        .collect();
    margins_svg(&panels)
}
