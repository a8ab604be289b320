//! Stage 5 of a tuning run: its folder (SPEC §5 files and `report.md`), the gains file,
//! the summary on stdout, the verdict closing stdout, and the exit code.

use super::judge::Judged;
use super::plan::Plan;
use super::search::Searched;
use super::TuneArgs;
use crate::failure::{print_stdout, Failure};
use crate::outputs::atomic::Durability;
use crate::outputs::{report, run_files};
use crate::routes::Routes;
use crate::run::RunResult;

/// Writes every output of the run; the exit code (0, or 130 when interrupted) and the
/// result.
pub(super) fn write(
    args: &TuneArgs,
    plan: &Plan,
    searched: Searched,
    judged: &Judged,
) -> Result<(u8, Option<RunResult>), Failure> {
    let durability = durability(&searched);
    let result = &searched.result;
    run_files::write_outputs(
        &plan.out,
        durability,
        &plan.settings,
        &plan.reporter,
        result,
    )
    .map_err(Failure::new)?;
    let run = report::Run {
        settings: &plan.settings,
        plant: args.plant.name(),
        plant_config: args.plant_config.as_deref(),
        result,
        verdict: &judged.verdict,
        live: searched.ae_live,
    };
    report::write(&plan.out, durability, &run, &plan.reporter, args.plot).map_err(Failure::new)?;
    // An interrupted run's best is not the run's result: never let it replace a gains file.
    if !result.interrupted && !judged.refused {
        emit_gains(args, plan, &searched, judged)?;
    }
    print_summary(args, plan, &searched, judged)?;
    for line in judged.verdict.lines() {
        eprintln!("{line}");
    }
    // The margins and the verdict close stdout, --quiet or not: its last line is the
    // verdict (SPEC §10).
    print_stdout(&format!("{}\n", judged.verdict.robustness.join("\n")))?;
    exit(args, searched.result, judged)
}

/// An offline run that ran to its end is written again byte for byte by its command and
/// seed (in report.md): its files are renamed into place unsynced, unless it took a
/// second or more to compute, against milliseconds for the syncs. A live run, an
/// interrupted one (the command line would run it to its end) and a long one are synced.
fn durability(searched: &Searched) -> Durability {
    if searched.live
        || searched.result.interrupted
        || searched.started.elapsed().as_secs_f64() >= 1.0
    {
        Durability::Synced
    } else {
        Durability::Reproducible
    }
}

/// `--emit`: the gains file, with what `evaluate` and the firmware need to rebuild the run's
/// plant and routes.
fn emit_gains(
    args: &TuneArgs,
    plan: &Plan,
    searched: &Searched,
    judged: &Judged,
) -> Result<(), Failure> {
    let Some(path) = &args.emit else {
        return Ok(());
    };
    let mut file = run_files::gains_file(
        &plan.settings,
        args.plant.name(),
        &searched.result,
        &judged.verdict,
    );
    file.ae_live = searched.ae_live;
    // `ros2 tune --fleet`: each robot's AE too (the live lines are the fleet's score).
    file.ae_live_robots = searched.ae_live_robots.clone();
    // Firmware cannot read TOML: a plant from --plant-config rides along as words
    // (`PLANT_PARAMS`), so `evaluate` and the firmware rebuild the very plant.
    if args.plant_config.is_some() {
        file.plant_params = plan.plant.to_words().to_vec();
    }
    // Likewise the routes of the user's own (`ROUTES`), which `evaluate` replays.
    file.routes = plan
        .own_routes
        .as_ref()
        .map_or_else(Vec::new, Routes::to_words);
    run_files::write_gains(path, &file).map_err(Failure::new)
}

/// The table, the output folder and what became of the gains file (not with `--quiet`).
fn print_summary(
    args: &TuneArgs,
    plan: &Plan,
    searched: &Searched,
    judged: &Judged,
) -> Result<(), Failure> {
    if args.quiet {
        return Ok(());
    }
    let result = &searched.result;
    let mut text = searched
        .ae_live
        .as_ref()
        .map_or_else(String::new, report::live_lines);
    text.push_str(&run_files::summary_markdown(
        &plan.settings,
        args.plant.name(),
        result,
    ));
    text.push_str(&format!("outputs in {}\n", plan.out.display()));
    match &args.emit {
        Some(path) if result.interrupted => {
            text.push_str(&format!("interrupted: {} not written\n", path.display()));
        }
        Some(path) if judged.refused => {
            text.push_str(&format!("--strict: {} not written\n", path.display()));
        }
        Some(path) => text.push_str(&format!("gains written to {}\n", path.display())),
        None => {}
    }
    print_stdout(&text)
}

/// The exit: `--strict`'s refusal, an interruption (130), or 0.
fn exit(
    args: &TuneArgs,
    result: RunResult,
    judged: &Judged,
) -> Result<(u8, Option<RunResult>), Failure> {
    let warnings = judged.verdict.warnings.len();
    if judged.refused {
        return Err(Failure::new(format!(
            "--strict: {warnings} warning{} on the result{}",
            if warnings == 1 { "" } else { "s" },
            args.emit
                .as_ref()
                .map_or_else(String::new, |p| format!("; {} not written", p.display()))
        )));
    }
    if result.interrupted {
        eprintln!(
            "tuner-host: interrupted after {} generations; the outputs cover those{}",
            result.history.len(),
            args.emit.as_ref().map_or_else(String::new, |p| format!(
                "; --emit skipped ({} not written): an interrupted run's best is not its result",
                p.display()
            ))
        );
        return Ok((130, Some(result)));
    }
    Ok((0, Some(result)))
}
