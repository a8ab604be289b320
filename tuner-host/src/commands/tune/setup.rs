//! What a tuning run sets up around the search: the paper's experiment presets, the
//! progress bar, and the SIMC baseline's command line that the verdict names.

use crate::evaluation::plants::PlantName;
use crate::evaluation::ScalarKind;
use crate::search::ep::Mutation;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::Path;

/// The command that runs the SIMC baseline on the same plant and scalar.
pub(super) fn baseline_command(
    plant: PlantName,
    plant_config: Option<&Path>,
    scalar: ScalarKind,
) -> String {
    let mut command = format!("tuner-host --algorithm simc --plant {}", plant.name());
    if let Some(config) = plant_config {
        command.push_str(&format!(" --plant-config {}", config.display()));
    }
    if scalar != ScalarKind::F32 {
        command.push_str(&format!(" --scalar {}", scalar.name()));
    }
    command
}

/// The paper's presets: (mutation, population), 100 generations.
pub(super) fn preset(experiment: u8) -> (Mutation, u32) {
    match experiment {
        1 => (Mutation::Additive, 10),
        2 => (Mutation::Scaled, 10),
        _ => (Mutation::Scaled, 20),
    }
}

/// The progress bar: on a terminal only, and not with `--quiet`.
pub(super) fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{bar:40} generation {pos}/{len} emitted now: AE train {msg} [{elapsed_precise}]",
    ) {
        bar.set_style(style);
    }
    bar
}
