//! `report.md`: a run on one page — what it found (the paper's Table 3), its figures, its
//! step metrics, and the seed, plant and command line that reproduce it.

use super::atomic as output;
use super::plot::{self, PlotError};
use super::run_files;
use crate::evaluation::ClosedLoop;
use crate::genome::{Channel, Fitness};
use crate::run::{RunResult, RunSettings};
use crate::verdict::Verdict;
use plant_model::EpisodeReport;
use std::fmt::Write as _;
use std::path::Path;

/// The figures as `report.md` embeds them: file name and alt text.
const FIGURES: [(&str, &str); 4] = [
    (
        "params.svg",
        "PID gains of the best individual over generations",
    ),
    ("ae.svg", "AE over generations"),
    ("step.svg", "Step response, train and test routes"),
    (
        "margins.svg",
        "Margins per channel: Nyquist of the loop with the 1/Ms circle, Bode with GM and PM",
    ),
];

/// What `report.md` reports on: the run, its plant, its result and the verdict on it.
#[derive(Clone, Copy, Debug)]
pub struct Run<'a> {
    /// The run's settings.
    pub settings: &'a RunSettings,
    /// The plant preset's name.
    pub plant: &'a str,
    /// The `--plant-config` file the preset's parameters came from, if any.
    pub plant_config: Option<&'a Path>,
    /// What the run found.
    pub result: &'a RunResult,
    /// The verdict on it.
    pub verdict: &'a Verdict,
    /// A live run's winner re-run on the robot (train, test): the report leads with it.
    pub live: Option<(Fitness, Fitness)>,
}

/// The lines that lead a live run's summary: the winner re-run on the robot, from rest,
/// `live route=<r> ae_linear=<v> ae_angular=<v>`.
pub fn live_lines((train, test): &(Fitness, Fitness)) -> String {
    format!(
        "live route=train ae_linear={:?} ae_angular={:?}
live route=test ae_linear={:?} ae_angular={:?}
",
        train.linear, train.angular, test.linear, test.angular
    )
}

/// The "Verdict" section of `report.md` (SPEC §9).
pub fn verdict_markdown(verdict: &Verdict) -> String {
    let mut md = String::from(
        "## Verdict\n\nThe winner re-run from rest on the train and test routes: a sustained \
         oscillation in a step's last second (at least three swings through the mean beyond ±1 % \
         of the step, at least ±0.005, a half peak-to-peak over 2 % of the step, at least 0.01, \
         not dying out and periodic), a steady-state error above 2 % of the step (at least \
         0.01) with the command not held at its limit, and an AE more than 20 % worse than the \
         SIMC rule's from its step test on the same plant are warnings.\n\n",
    );
    if !verdict.robustness.is_empty() {
        md.push_str(
            "Margins of the linear loop per channel (docs/margins.md): Ms over its bound \
             (`--max-ms`, default 2), a gain margin under 6 dB or a phase margin under 30° are \
             warnings; an unstable loop is a reason not to flash the gains.\n\n```text\n",
        );
        for line in &verdict.robustness {
            let _ = writeln!(md, "{line}");
        }
        md.push_str("```\n\n");
    }
    if verdict.warnings.is_empty() {
        md.push_str("No warning.\n");
    }
    for line in verdict.lines() {
        let _ = writeln!(md, "- {line}");
    }
    if let Some((train, test)) = verdict.baseline {
        let _ = writeln!(
            md,
            "\nSIMC baseline (step test, same plant and scalar): AE (linear + angular) {:.4} on the train route, {:.4} on the test route.",
            train.total(),
            test.total()
        );
    }
    md.push('\n');
    md
}

/// The text of `report.md`. `steps` are the step responses' metrics by route name;
/// `figures` says whether the SVGs were written beside it.
pub fn markdown(run: &Run<'_>, steps: &[(&str, &EpisodeReport)], figures: bool) -> String {
    let Run {
        settings,
        plant,
        plant_config,
        result,
        verdict,
        live: _,
    } = *run;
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
        "Reproduce with (the same seed gives the same bytes; `tuner-host` is installed by \
         `cargo install --locked --path tuner-host` from the repository, or run it as \
         `cargo run --release -p tuner-host -- ...`):\n\n```sh\n{command}\n```\n\n\
         - seed: {}\n- plant: `{plant}`{}\n- algorithm: `{}`\n- generations: {}; \
         {} evaluations{}\n\n",
        settings.seed,
        plant_config.map_or_else(String::new, |c| format!(
            ", parameters from `{}` (`--plant-config`)",
            c.display()
        )),
        settings.algorithm,
        run_files::generations_text(settings, result),
        result.evaluations,
        if result.interrupted {
            " (interrupted by Ctrl-C: the outputs cover the generations run)"
        } else {
            ""
        }
    );
    if let Some(live) = &run.live {
        let _ = write!(
            md,
            "## On the robot\n\nThe winner re-run on the robot itself, from rest (these are \
             the numbers that count; the table below is the plant model's):\n\n```text\n{}```\n\n",
            live_lines(live)
        );
    }
    md.push_str("## Result\n\nThe paper's Table 3 for this run (AE = mean |error| on the route, from rest; linear in m/s, angular in rad/s):\n\n");
    md.push_str(&run_files::summary_markdown(settings, plant, result));
    md.push('\n');
    md.push_str(&verdict_markdown(verdict));
    md.push_str("## Figures\n\n");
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
    durability: output::Durability,
    run: &Run<'_>,
    closed_loop: &ClosedLoop,
    plot: bool,
) -> Result<(), PlotError> {
    if plot {
        plot::write_run_figures(dir, durability, closed_loop, run.result)?;
    }
    let mut steps = Vec::new();
    for (name, route) in [
        ("train", crate::routes::train()),
        ("test", crate::routes::test()),
    ] {
        // An invalid best configuration cannot reach here (the run built it); its report
        // would simply have no step rows.
        if let Ok((report, _)) = closed_loop.step_response(&run.result.config, &route) {
            steps.push((name, report));
        }
    }
    let steps: Vec<(&str, &EpisodeReport)> = steps.iter().map(|(n, r)| (*n, r)).collect();
    output::write_text(
        &dir.join("report.md"),
        durability,
        &markdown(run, &steps, plot),
    )?;
    Ok(())
}
