//! Uniform random search over the shared [`SearchBox`]: the honest floor every other
//! algorithm has to beat at the same budget.

use super::optimizer::{BestTotal, Optimizer, TunerRng};
use super::space::{uniform_unit, SearchBox};
use crate::genome::{Fitness, Genome};

/// Draws `batch` independent points per generation, uniform in the unit cube (log-uniform
/// gains), and keeps the evaluated genome with the lowest sum of both channels' scores.
#[derive(Clone, Debug)]
pub struct RandomSearch {
    batch: usize,
    space: SearchBox,
    best: BestTotal,
}

impl RandomSearch {
    /// A new run drawing `batch` points per generation (at least 1) in `space`.
    pub fn new(batch: usize, space: SearchBox) -> Self {
        Self {
            batch: batch.max(1),
            space,
            best: BestTotal::default(),
        }
    }
}

impl Optimizer for RandomSearch {
    fn ask(&mut self, rng: &mut TunerRng) -> Vec<Genome> {
        (0..self.batch)
            .map(|_| self.space.genome(&uniform_unit(rng)))
            .collect()
    }

    fn tell(&mut self, batch: &[Genome], fitness: &[Fitness]) {
        for (genome, fit) in batch.iter().zip(fitness) {
            self.best.offer(genome, fit);
        }
    }

    fn best(&self) -> Option<(Genome, Fitness)> {
        self.best.get()
    }
}
