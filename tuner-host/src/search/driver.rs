//! The one driver loop every algorithm runs in, and the evaluation budget it counts.
//!
//! The driver asks the optimizer for a batch, cuts the batch to what is left of the
//! evaluation budget, evaluates it (in parallel, results in batch order), tells the
//! optimizer the fitness, and repeats until the generation limit or the budget is spent,
//! the optimizer's stop rule holds, or the user interrupts. So `--algorithm X` swaps only
//! the search: objective, RNG discipline and budget are the same for all.

use super::optimizer::{Optimizer, Selection, TunerRng};
use crate::evaluation::Objective;
use crate::genome::{Fitness, Genome};
use rand_core::SeedableRng;
use std::sync::atomic::{AtomicBool, Ordering};

/// When the driver stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Most generations (batches) to run.
    pub generations: usize,
    /// Most evaluations to spend (`None`: only the generation limit). The last batch is cut
    /// so that exactly this many are spent, unless the optimizer stops first.
    pub evaluations: Option<usize>,
}

/// One generation as it was evaluated.
#[derive(Clone, Debug, PartialEq)]
pub struct Generation {
    /// The individuals and their training fitness, in evaluation order.
    pub individuals: Vec<(Genome, Fitness)>,
    /// The optimizer's best genome after this generation: what the run would emit if it
    /// stopped here.
    pub best: Genome,
    /// That genome's training fitness as the optimizer scores it (see
    /// [`Selection`]: per channel, the best of each channel over this and all earlier
    /// generations; by total, the lowest-sum genome's own AEs).
    pub best_so_far: Fitness,
}

/// What a search found.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchOutcome {
    /// Every generation evaluated.
    pub history: Vec<Generation>,
    /// The optimizer's best genome and its training fitness.
    pub best: Genome,
    /// Its training fitness.
    pub fitness: Fitness,
    /// Evaluations spent: genomes scored plus the optimizer's own plant experiments.
    pub evaluations: usize,
    /// `true` if `stop` was set before a limit or the stop rule ended the search.
    pub interrupted: bool,
    /// How the optimizer chose `best`.
    pub selection: Selection,
}

/// Runs `optimizer` on `objective` within `limits`, every random choice drawn from one
/// [`TunerRng`] seeded with `seed`. Returns `None` if not even one generation ran.
pub fn search(
    optimizer: &mut dyn Optimizer,
    objective: &mut dyn Objective,
    seed: u64,
    limits: Limits,
    stop: &AtomicBool,
    on_generation: &mut dyn FnMut(usize, &Generation),
) -> Option<SearchOutcome> {
    let mut rng = TunerRng::seed_from_u64(seed);
    let mut history = Vec::with_capacity(limits.generations.min(100_000));
    let mut interrupted = false;
    let mut evaluations = optimizer.experiment_evaluations();
    for index in 0..limits.generations {
        if stop.load(Ordering::SeqCst) {
            interrupted = true;
            break;
        }
        let left = limits
            .evaluations
            .map_or(usize::MAX, |b| b.saturating_sub(evaluations));
        if left == 0 {
            break;
        }
        let mut batch = optimizer.ask(&mut rng);
        batch.truncate(left);
        if batch.is_empty() {
            break;
        }
        let fitness = objective.evaluate(&batch);
        if !objective.complete() {
            interrupted = true;
            break;
        }
        evaluations += batch.len();
        optimizer.tell(&batch, &fitness);
        let (best, best_so_far) = optimizer.best()?;
        let generation = Generation {
            individuals: batch.into_iter().zip(fitness).collect(),
            best,
            best_so_far,
        };
        on_generation(index, &generation);
        history.push(generation);
        if optimizer.done() {
            break;
        }
    }
    let (best, fitness) = optimizer.best()?;
    Some(SearchOutcome {
        history,
        best,
        fitness,
        evaluations,
        interrupted,
        selection: optimizer.selection(),
    })
}
