//! The interface every search algorithm implements, and the per-channel best-so-far
//! record they share.
//!
//! The driver ([`super::driver::search`]) asks an optimizer for a batch, evaluates the
//! batch (in parallel, results in batch order), tells the optimizer the fitness, and
//! repeats until the generation or evaluation budget is spent or the optimizer says it is
//! done. Every random choice is drawn from the one [`TunerRng`] the driver owns.

use crate::genome::{Channel, Fitness, Genome};

/// The tuner's one random number generator: ChaCha8, seeded from the run's `u64` seed.
/// Chosen because it is portable and reproducible across platforms and versions.
pub type TunerRng = rand_chacha::ChaCha8Rng;

/// How an optimizer picks the genome it reports: the one a run emits, and the meaning of
/// the best-so-far columns and figures of the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// Per channel, the triple with that channel's lowest AE ([`BestPerChannel`]; the
    /// paper's EP): each channel's best-so-far never increases, and the emitted genome
    /// pairs the two triples (which may come from different individuals).
    PerChannel,
    /// The evaluated genome with the lowest sum of both channels ([`BestTotal`]; GA, PSO,
    /// random search, EP+): the sum never increases, and each channel's best-so-far is
    /// that genome's own AE, which may rise when the sum falls.
    Total,
}

/// A batch-oriented (ask/tell) optimizer over [`Genome`]s.
pub trait Optimizer {
    /// The next batch to evaluate.
    fn ask(&mut self, rng: &mut TunerRng) -> Vec<Genome>;
    /// The fitness of the batch last asked for, in the same order. The driver may have cut
    /// the batch short to fit the evaluation budget: `batch` is then a prefix of it.
    fn tell(&mut self, batch: &[Genome], fitness: &[Fitness]);
    /// The best genome found so far and its fitness (per channel, see [`BestPerChannel`]).
    fn best(&self) -> Option<(Genome, Fitness)>;
    /// How [`Optimizer::best`] is chosen. The default, [`Selection::Total`], is also right
    /// for an optimizer that evaluates a single genome (the classical rules).
    fn selection(&self) -> Selection {
        Selection::Total
    }
    /// `true` when the optimizer's own stopping rule holds.
    fn done(&self) -> bool {
        false
    }
    /// Plant experiments the optimizer ran on its own (the classical rules' relay and
    /// step tests), counted against the evaluation budget like evaluated genomes.
    fn experiment_evaluations(&self) -> usize {
        0
    }
}

/// The best triple ever seen for each channel, selected by that channel's AE alone
/// (SPEC reading: "the velocity and angular parameters were evaluated separately").
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BestPerChannel {
    linear: Option<([f64; 3], f32)>,
    angular: Option<([f64; 3], f32)>,
}

impl BestPerChannel {
    /// Records `genome` if it beats the best so far on either channel (strictly lower AE,
    /// so the earliest of equals is kept).
    pub fn offer(&mut self, genome: &Genome, fitness: &Fitness) {
        for channel in Channel::BOTH {
            let ae = fitness.of(channel);
            let slot = match channel {
                Channel::Linear => &mut self.linear,
                Channel::Angular => &mut self.angular,
            };
            if slot.is_none_or(|(_, best)| ae < best) {
                *slot = Some((genome.triple(channel), ae));
            }
        }
    }

    /// The best of each channel combined into one genome, with the two AEs.
    pub fn get(&self) -> Option<(Genome, Fitness)> {
        let ((lin, ae_l), (ang, ae_a)) = (self.linear?, self.angular?);
        let genome = Genome([lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]]);
        Some((
            genome,
            Fitness {
                linear: ae_l,
                angular: ae_a,
            },
        ))
    }

    /// The best of a batch (per channel), or `None` for an empty batch.
    pub fn of_batch(batch: &[Genome], fitness: &[Fitness]) -> Option<(Genome, Fitness)> {
        let mut best = Self::default();
        for (genome, fit) in batch.iter().zip(fitness) {
            best.offer(genome, fit);
        }
        best.get()
    }
}

/// The evaluated genome with the lowest total score (both channels summed): the record of
/// the algorithms that score a genome as one number (GA, PSO, random search, EP+), so
/// that what they report is a genome they actually evaluated, not a pairing of triples
/// from different genomes (which interact through the Husky's mixer when it saturates).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BestTotal {
    best: Option<(Genome, Fitness)>,
}

impl BestTotal {
    /// Records `genome` if its total is strictly lower than the best so far.
    pub fn offer(&mut self, genome: &Genome, fitness: &Fitness) {
        if self
            .best
            .is_none_or(|(_, best)| fitness.total() < best.total())
        {
            self.best = Some((*genome, *fitness));
        }
    }

    /// The best genome and its fitness.
    pub fn get(&self) -> Option<(Genome, Fitness)> {
        self.best
    }
}
