//! `report.md`: a run on one page — what it found (the paper's Table 3), its figures, its
//! step metrics, and the seed, plant and command line that reproduce it.

use super::atomic as output;
use super::plot::{self, PlotError};
use super::run_files;
use crate::evaluation::ClosedLoop;
use crate::genome::Channel;
use crate::run::{RunResult, RunSettings};
use plant_model::{EpisodeReport, Route};
use std::fmt::Write as _;
use std::path::Path;

/// The figures as `report.md` embeds them: file name and alt text.
const FIGURES: [(&str, &str); 3] = [
    (
        "params.svg",
        "PID gains of the best individual over generations",
    ),
    ("ae.svg", "AE over generations"),
    ("step.svg", "Step response, train and test routes"),
];

/// The text of `report.md`. `steps` are the step responses' metrics by route name;
/// `figures` says whether the SVGs were written beside it.
pub fn markdown(
    settings: &RunSettings,
    plant: &str,
    result: &RunResult,
    steps: &[(&str, &EpisodeReport)],
    figures: bool,
) -> String {
    // The paper's EP runs an experiment preset; the other searches only borrow its number.
    let what = match settings.algorithm.split_whitespace().next() {
        Some("ep") | None => format!("experiment {}", settings.experiment),
        Some(algorithm) => algorithm.to_string(),
    };
    let mut md = format!(
        "# Tuning run: {what}, plant `{plant}`, seed {}\n\n",
        settings.seed
    );
    let command = if settings.command.is_empty() {
        "(not recorded)"
    } else {
        settings.command.as_str()
    };
    let _ = write!(
        md,
        "Reproduce with (the same seed gives the same bytes):\n\n```sh\n{command}\n```\n\n\
         - seed: {}\n- plant: `{plant}`\n- algorithm: `{}`\n- generations: {} of {} \
         individuals, {} evaluations{}\n\n",
        settings.seed,
        settings.algorithm,
        result.history.len(),
        settings.population,
        result.evaluations,
        if result.interrupted {
            " (interrupted by Ctrl-C: the outputs cover the generations run)"
        } else {
            ""
        }
    );
    md.push_str("## Result\n\nThe paper's Table 3 for this run (AE = mean |error| on the route, from rest; linear in m/s, angular in rad/s):\n\n");
    md.push_str(&run_files::summary_markdown(settings.experiment, result));
    md.push_str("\n## Figures\n\n");
    if figures {
        for (file, alt) in FIGURES {
            let _ = writeln!(md, "![{alt}]({file})\n");
        }
    } else {
        md.push_str("Not drawn: run the command above with `--plot`.\n\n");
    }
    md.push_str(
        "## Step metrics\n\nRise time 10–90 %, overshoot in % of the step, settling into ±2 %, \
         steady-state error = mean |error| over the segment's last 0.5 s.\n\n\
         | route | channel | segment | rise time (s) | overshoot (%) | settling time (s) | steady-state error |\n\
         |---|---|---|---|---|---|---|\n",
    );
    let opt = |v: Option<f32>| v.map_or_else(|| "not reached".to_string(), |s| format!("{s:.3}"));
    for (route, report) in steps {
        for (channel, metrics) in [
            (Channel::Linear, &report.linear),
            (Channel::Angular, &report.angular),
        ] {
            for step in &metrics.steps {
                let _ = writeln!(
                    md,
                    "| {route} | {} | {} | {} | {:.2} | {} | {:.2e} {} |",
                    channel.name(),
                    step.segment + 1,
                    opt(step.rise_time_s),
                    step.overshoot_pct,
                    opt(step.settling_time_s),
                    step.steady_state_error,
                    match channel {
                        Channel::Linear => "m/s",
                        Channel::Angular => "rad/s",
                    }
                );
            }
        }
    }
    md
}

/// Writes `report.md` into `dir` (which exists) and, with `plot`, the figures it embeds
/// (see [`plot::write_run_figures`]) before it.
///
/// # Errors
/// The first file that could not be drawn or written.
pub fn write(
    dir: &Path,
    settings: &RunSettings,
    plant: &str,
    closed_loop: &ClosedLoop,
    result: &RunResult,
    plot: bool,
) -> Result<(), PlotError> {
    if plot {
        plot::write_run_figures(dir, closed_loop, result)?;
    }
    let mut steps = Vec::new();
    for (name, route) in [("train", Route::train()), ("test", Route::test())] {
        // An invalid best configuration cannot reach here (the run built it); its report
        // would simply have no step rows.
        if let Ok((report, _)) = closed_loop.step_response(&result.config, &route) {
            steps.push((name, report));
        }
    }
    let steps: Vec<(&str, &EpisodeReport)> = steps.iter().map(|(n, r)| (*n, r)).collect();
    output::write_text(
        &dir.join("report.md"),
        &markdown(settings, plant, result, &steps, plot),
    )?;
    Ok(())
}
