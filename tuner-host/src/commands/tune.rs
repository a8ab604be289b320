//! Tuning (`tuner-host` without a subcommand): the paper's experiment presets, the flags
//! that override them, the run, and its outputs.

mod judge;
mod options;
mod plan;
mod search;
mod setup;
mod write;

use crate::evaluation::objective::ObjectiveArgs;
use crate::evaluation::plants::PlantName;
use crate::evaluation::{Objective, ScalarKind};
use crate::failure::Failure;
use crate::outputs::atomic as output;
use crate::run;
use crate::search::ep::Mutation;
use crate::search::{Algorithm, Init};
use clap::Args;
use options::Options;
use plan::Plan;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// The seed used when `--seed` is not given. Fixed, so the default run is reproducible.
pub const DEFAULT_SEED: u64 = 20_190_527;

/// Options of a tuning run. `--experiment N` sets the paper's preset; the other flags
/// override parts of it.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The paper's experiment: 1 (additive mutation, population 10), 2 (scaled, 10),
    /// 3 (scaled, 20); 100 generations each. Default: 3.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=3))]
    pub experiment: Option<u8>,
    /// The search (or rule). `ep` is the paper's; the others ignore the EP options.
    #[arg(long, value_enum, default_value_t = Algorithm::Ep)]
    pub algorithm: Algorithm,
    /// Evaluation budget (genomes scored). Default: none for `ep` (its generations are the
    /// limit), 2000 for the others (experiment 3's 100 × 20).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub budget: Option<u64>,
    /// First generation of ep-plus, ga and pso: `uniform` in the search box, or `simc`:
    /// around the SIMC gains of a step test on the plant (its 3 evaluations count against
    /// the budget). Default: uniform.
    #[arg(long, value_enum, value_name = "INIT")]
    pub init: Option<Init>,
    /// Training objective (reported AEs are always the paper's, nominal plant, from rest).
    #[command(flatten)]
    pub objective: ObjectiveArgs,
    /// Number of generations (the initial population counts as the first).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub generations: Option<u32>,
    /// Individuals per generation (at least 2).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub population: Option<u32>,
    /// Mutation operator.
    #[arg(long, value_enum)]
    pub mutation: Option<Mutation>,
    /// Plant model preset.
    #[arg(long, value_enum, default_value_t = PlantName::Husky)]
    pub plant: PlantName,
    /// TOML file with the preset's parameters (unknown keys are errors).
    #[arg(long, value_name = "FILE.toml")]
    pub plant_config: Option<PathBuf>,
    /// TOML file with a `train` and a `test` route of your own, replacing the paper's
    /// (docs/routes.md).
    #[arg(long, value_name = "FILE.toml")]
    pub routes: Option<PathBuf>,
    /// Seed of every random choice of the run.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Keep the parent in each generation ((1+λ) instead of the paper's (1,λ)).
    #[arg(long)]
    pub elitist: bool,
    /// Start each individual's run where the previous one left the robot (the paper's
    /// MORSE behaviour). Evaluations then run in order on one thread.
    #[arg(long)]
    pub carry_over: bool,
    /// Number type of the controller in the loop (and in the emitted file).
    #[arg(long, value_enum, default_value_t = ScalarKind::F32)]
    pub scalar: ScalarKind,
    /// Worker threads for evaluations (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Output directory (default: `runs/exp<N>-<plant>-seed<seed>`, or
    /// `runs/<algorithm>-<plant>-seed<seed>` for another algorithm than `ep`; with
    /// `--plant-config FILE.toml`, `-<FILE>` follows the plant).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write the winning gains: `*.rs` a Rust constants file (pid-nostd), `*.h` a C
    /// header (pid-nostd-ffi, `--scalar f32` only).
    #[arg(long, value_name = "PATH")]
    pub emit: Option<PathBuf>,
    /// Also draw the paper's figures into the output directory: `params.svg`, `ae.svg`,
    /// `step.svg` (embedded in `report.md`).
    #[arg(long)]
    pub plot: bool,
    /// No progress bar and no table on stdout (errors, warnings and notes are still
    /// printed).
    #[arg(long, short)]
    pub quiet: bool,
    /// Make any warning of the verdict an error: exit 1 and no gains file emitted (the
    /// output directory is still written, its `report.md` saying why).
    #[arg(long)]
    pub strict: bool,
    /// Robustness bound: a candidate whose sensitivity peak Ms (docs/margins.md) exceeds
    /// this is infeasible; the verdict warns above it (default 2, the bound unset).
    #[arg(long, value_name = "MS", value_parser = parse_max_ms)]
    pub max_ms: Option<f32>,
}

/// `--max-ms`: a number above 1 (every loop here has Ms >= 1), `inf` for no bound.
pub fn parse_max_ms(text: &str) -> Result<f32, String> {
    match text.parse::<f32>() {
        Ok(v) if v > 1.0 => Ok(v),
        _ => Err(format!(
            "{text:?}: a sensitivity peak bound is a number above 1"
        )),
    }
}

/// Runs a tuning run and writes its outputs; the exit code (0, or 130 when interrupted).
///
/// # Errors
/// Bad flags (usage), unreadable plant parameters, or an output that cannot be written.
pub fn command(args: &TuneArgs, command_line: &str) -> Result<u8, Failure> {
    command_with(args, command_line, None).map(|(code, _)| code)
}

/// Episodes scored elsewhere than on the plant model: a live robot (`ros2 tune`). The
/// plant model (`--plant`) still sets the controller setup and the reported AE lines,
/// so the gains file stays reproducible by `evaluate` and the firmware.
pub struct External<'a> {
    /// Scores each genome (in order, one episode at a time).
    pub objective: &'a mut (dyn Objective + Send),
    /// The stop flag the caller's Ctrl-C handler sets (a process has one handler).
    pub stop: Arc<AtomicBool>,
    /// With `--init simc`: the warm start found on the robot (its step test counted in
    /// `experiments`), used instead of a step test on the plant model.
    pub warm_start: Option<crate::search::warm_start::WarmStart>,
}

/// [`command`], optionally on an [`External`] objective; also returns the run's result
/// (`None` if not even one generation was scored).
///
/// The run is a pipeline of stages, each a value handed to the next (hyperfine's `main`
/// reads this way): the checked `options`, the `plan` (plant, routes, output paths,
/// threads, settings), the `search`, the `judge`ment (the verdict), and the
/// `write` of every output.
///
/// # Errors
/// As [`command`].
pub fn command_with(
    args: &TuneArgs,
    command_line: &str,
    external: Option<External<'_>>,
) -> Result<(u8, Option<run::RunResult>), Failure> {
    let options = Options::from_args(args)?;
    let plan = Plan::new(args, options, command_line)?;
    plan.announce(args)?;
    let searched = search::run(args, &plan, external)?;
    let judged = judge::judge(args, &plan, &searched);
    write::write(args, &plan, searched, &judged)
}

/// The command line a `try:` extends: the run's own, or its general form if unknown.
fn retune_command(command: &str) -> String {
    if command.is_empty() {
        "tuner-host ...".to_string()
    } else {
        command.to_string()
    }
}

/// Checks, before any work, that the run's folder `out` and its gains file `emit` can be
/// written (the gains file may go into the folder the run makes): usage errors naming
/// the option. Shared by `tune` and `ros2 tune`.
pub(crate) fn probe_run_outputs(out: &Path, emit: Option<&Path>) -> Result<(), Failure> {
    output::probe_output_dir(out).map_err(|e| Failure::usage(format!("--out {e}")))?;
    if let Some(path) = emit {
        output::probe_file_of_run(path, out).map_err(|e| Failure::usage(format!("--emit {e}")))?;
    }
    Ok(())
}
