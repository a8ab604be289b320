//! Stage 4 of a tuning run: the verdict on its winner (stability, step errors, the SIMC
//! baseline, the margins) and whether `--strict` refuses the gains file.

use super::plan::Plan;
use super::search::Searched;
use super::setup::baseline_command;
use super::{retune_command, TuneArgs};
use crate::verdict::{self, Verdict};

/// The verdict on a run.
pub(super) struct Judged {
    /// What the user should doubt in the result, and the closing `verdict:` line.
    pub verdict: Verdict,
    /// `--strict` with a warning: no gains file, exit 1.
    pub refused: bool,
}

/// Judges what `searched` found.
pub(super) fn judge(args: &TuneArgs, plan: &Plan, searched: &Searched) -> Judged {
    let mut baseline = baseline_command(args.plant, args.plant_config.as_deref(), args.scalar);
    // The baseline the verdict names was measured on the same routes.
    if let Some(path) = &args.routes {
        baseline.push_str(&format!(" --routes {}", path.display()));
    }
    let mut verdict = verdict::judge_with(
        &plan.reporter,
        &searched.result.config,
        &baseline,
        args.max_ms.unwrap_or(verdict::margins::DEFAULT_MAX_MS),
    );
    if let Some(routes) = &plan.own_routes {
        verdict.notes.extend(routes.notes(&plan.plant));
    }
    // A winner the live safety stopped on the robot is not to be flashed, whatever the
    // model says.
    for why in &searched.stopped_live {
        verdict.warnings.insert(0, why.clone());
        verdict.do_not_flash.push(why.clone());
    }
    verdict.conclude(&retune_command(&plan.settings.command));
    let refused = args.strict && !verdict.warnings.is_empty();
    Judged { verdict, refused }
}
