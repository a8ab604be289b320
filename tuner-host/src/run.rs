//! A tuning run: the search, then its winner re-measured from rest on the paper's train
//! and test routes — the numbers every output reports.

use crate::evaluation::{ClosedLoop, Evaluator, Objective, ScalarKind};
use crate::genome::{Fitness, Genome};
use crate::search::{self, Generation, Limits, Optimizer, SearchOutcome, Selection};
use pid_nostd::DualPidConfig;

use std::sync::atomic::AtomicBool;

/// Everything that determines a run's result (and nothing that does not, such as the
/// thread count).
#[derive(Clone, Debug)]
pub struct RunSettings {
    /// The paper's experiment preset this run started from.
    pub experiment: u8,
    /// Generation budget (the initial population is generation 0).
    pub generations: usize,
    /// Individuals per generation.
    pub population: usize,
    /// Algorithm description for provenance, e.g. `ep mutation=scaled elitist=false`.
    pub algorithm: String,
    /// The run's one seed.
    pub seed: u64,
    /// The command line, for provenance.
    pub command: String,
    /// The controller's number type.
    pub scalar: ScalarKind,
}

/// What a run found.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Every generation evaluated.
    pub history: Vec<Generation>,
    /// The best genome, chosen as `selection` says: the gains the run emits.
    pub best: Genome,
    /// The controller setup with the best genome's gains.
    pub config: DualPidConfig<f32>,
    /// AE of `config` on the training route, from rest.
    pub ae_train: Fitness,
    /// AE of `config` on the test route, from rest.
    pub ae_test: Fitness,
    /// `true` if the run was stopped (Ctrl-C) before its budget or stop rule.
    pub interrupted: bool,
    /// Evaluations spent (genomes scored plus the optimizer's own plant experiments).
    pub evaluations: usize,
    /// How the optimizer chose `best` (what `best_so_far` means in `history`).
    pub selection: Selection,
}

/// Runs `optimizer` for at most `settings.generations` generations (fewer if its stop rule
/// holds or `stop` is set), evaluating on `evaluator`'s plant and training route, then
/// scores the best on the train and test routes from rest.
///
/// Returns `None` if not even one generation was evaluated.
pub fn run(
    settings: &RunSettings,
    optimizer: &mut dyn Optimizer,
    evaluator: &mut Evaluator,
    stop: &AtomicBool,
    on_generation: &mut dyn FnMut(usize, &Generation),
) -> Option<RunResult> {
    let limits = Limits {
        generations: settings.generations,
        evaluations: None,
    };
    let closed_loop = *evaluator.closed_loop();
    let outcome = search::search(
        optimizer,
        evaluator,
        settings.seed,
        limits,
        stop,
        on_generation,
    )?;
    Some(report(&closed_loop, outcome))
}

/// Like [`run`], on any training `objective` (fitness choice, plant variants, route set)
/// and within `limits`; `reporter` (the nominal plant) scores the result on the paper's
/// train and test routes from rest, the numbers `tuner-host evaluate` reproduces.
pub fn run_with(
    settings: &RunSettings,
    limits: Limits,
    optimizer: &mut dyn Optimizer,
    objective: &mut dyn Objective,
    reporter: &ClosedLoop,
    stop: &AtomicBool,
    on_generation: &mut dyn FnMut(usize, &Generation),
) -> Option<RunResult> {
    let outcome = search::search(
        optimizer,
        objective,
        settings.seed,
        limits,
        stop,
        on_generation,
    )?;
    Some(report(reporter, outcome))
}

fn report(closed_loop: &ClosedLoop, outcome: SearchOutcome) -> RunResult {
    let config = closed_loop.config_for(&outcome.best);
    // Reported AEs are always from rest, so `tuner-host evaluate` and the firmware
    // reproduce them bit for bit, whatever `--carry-over` did during training.
    let ae_train = closed_loop.fitness_from_rest(&config, &crate::routes::train());
    let ae_test = closed_loop.fitness_from_rest(&config, &crate::routes::test());
    RunResult {
        history: outcome.history,
        best: outcome.best,
        config,
        ae_train,
        ae_test,
        interrupted: outcome.interrupted,
        evaluations: outcome.evaluations,
        selection: outcome.selection,
    }
}
