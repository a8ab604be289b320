//! A real-coded genetic algorithm as PID-tuning GAs are usually built, over the shared
//! [`SearchBox`] (unit cube, log-scaled genes).
//!
//! - Selection: binary tournament (Goldberg & Deb, "A comparative analysis of selection
//!   schemes used in genetic algorithms", FOGA 1991).
//! - Crossover: BLX-α with α = 0.5 (Eshelman & Schaffer, "Real-coded genetic algorithms and
//!   interval-schemata", FOGA 1993; α = 0.5 is their recommendation), probability 0.9.
//! - Mutation: Gaussian, each gene with probability 1/n (n = 6 genes; Deb, *Multi-Objective
//!   Optimization Using Evolutionary Algorithms*, 2001, §4.2: p_c = 0.9, p_m = 1/n), with
//!   standard deviation 0.1 of the gene's range.
//! - Elitism: the 2 best survive unchanged and are not re-evaluated (the objective is
//!   deterministic, so re-scoring them would only waste budget).
//! - Population 50: our choice inside the 20–100 range of GA-based PID tuning studies,
//!   giving 40 generations at the `compare` budget of 2000 evaluations.
//!
//! Fitness is one number, the sum of both channels' scores, as a GA over the six gains
//! ordinarily sees it; the reported best is the evaluated genome with the lowest sum
//! ([`super::optimizer::BestTotal`]).

use super::optimizer::{BestTotal, Optimizer, TunerRng};
use super::space::{standard_normal, uniform_unit, SearchBox};
use super::warm_start::WarmStart;
use crate::genome::{Fitness, Genome};
use rand_distr::{Distribution, StandardUniform};

/// The GA's settings (defaults: see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaSettings {
    /// Population size.
    pub population: usize,
    /// Individuals copied unchanged into the next generation.
    pub elites: usize,
    /// Probability that a pair is recombined.
    pub crossover_probability: f64,
    /// BLX-α's α.
    pub blend_alpha: f64,
    /// Probability that a gene is mutated.
    pub mutation_probability: f64,
    /// Standard deviation of a mutation, in unit-cube coordinates.
    pub mutation_sd: f64,
}

impl Default for GaSettings {
    fn default() -> Self {
        Self {
            population: 50,
            elites: 2,
            crossover_probability: 0.9,
            blend_alpha: 0.5,
            mutation_probability: 1.0 / 6.0,
            mutation_sd: 0.1,
        }
    }
}

/// The real-coded GA.
#[derive(Clone, Debug)]
pub struct Ga {
    settings: GaSettings,
    space: SearchBox,
    /// The current population: unit-cube point and total score, best first.
    population: Vec<([f64; 6], f32)>,
    best: BestTotal,
    warm: Option<WarmStart>,
}

impl Ga {
    /// A new run over `space`.
    pub fn new(settings: GaSettings, space: SearchBox) -> Self {
        Self {
            settings,
            space,
            population: Vec::new(),
            best: BestTotal::default(),
            warm: None,
        }
    }

    /// This run with its first population drawn around `warm` (see
    /// [`super::warm_start`]).
    #[must_use]
    pub fn with_warm_start(mut self, warm: WarmStart) -> Self {
        self.warm = Some(warm);
        self
    }

    fn tournament(&self, rng: &mut TunerRng) -> [f64; 6] {
        let n = self.population.len().max(1);
        let mut pick = || {
            let u: f64 = StandardUniform.sample(rng);
            ((u * n as f64) as usize).min(n - 1)
        };
        let (a, b) = (pick(), pick());
        // The population is sorted best first: the lower index wins.
        let winner = a.min(b);
        self.population.get(winner).map_or([0.5; 6], |(x, _)| *x)
    }

    fn mutate(&self, x: &mut [f64; 6], rng: &mut TunerRng) {
        for xi in x.iter_mut() {
            let u: f64 = StandardUniform.sample(rng);
            if u < self.settings.mutation_probability {
                *xi = (*xi + self.settings.mutation_sd * standard_normal(rng)).clamp(0.0, 1.0);
            }
        }
    }
}

/// BLX-α: each child gene uniform in the parents' interval widened by α on both sides,
/// clamped to the unit cube.
fn blend(a: &[f64; 6], b: &[f64; 6], alpha: f64, rng: &mut TunerRng) -> [f64; 6] {
    let mut child = [0.0; 6];
    for ((c, &ai), &bi) in child.iter_mut().zip(a).zip(b) {
        let (lo, hi) = (ai.min(bi), ai.max(bi));
        let d = hi - lo;
        let u: f64 = StandardUniform.sample(rng);
        *c = (lo - alpha * d + u * (1.0 + 2.0 * alpha) * d).clamp(0.0, 1.0);
    }
    child
}

impl Optimizer for Ga {
    fn ask(&mut self, rng: &mut TunerRng) -> Vec<Genome> {
        if self.population.is_empty() {
            return (0..self.settings.population)
                .map(|i| match &self.warm {
                    Some(w) => w.genome_at(i, &w.point(i, rng), &self.space),
                    None => self.space.genome(&uniform_unit(rng)),
                })
                .collect();
        }
        let wanted = self
            .settings
            .population
            .saturating_sub(self.settings.elites)
            .max(1);
        let mut children = Vec::with_capacity(wanted + 1);
        while children.len() < wanted {
            let (pa, pb) = (self.tournament(rng), self.tournament(rng));
            let u: f64 = StandardUniform.sample(rng);
            let (mut ca, mut cb) = if u < self.settings.crossover_probability {
                let alpha = self.settings.blend_alpha;
                (blend(&pa, &pb, alpha, rng), blend(&pa, &pb, alpha, rng))
            } else {
                (pa, pb)
            };
            self.mutate(&mut ca, rng);
            self.mutate(&mut cb, rng);
            children.push(ca);
            if children.len() < wanted {
                children.push(cb);
            }
        }
        children.iter().map(|x| self.space.genome(x)).collect()
    }

    fn tell(&mut self, batch: &[Genome], fitness: &[Fitness]) {
        let elites = if self.population.is_empty() {
            0
        } else {
            self.settings.elites
        };
        let mut next: Vec<([f64; 6], f32)> = self.population.iter().take(elites).copied().collect();
        for (genome, fit) in batch.iter().zip(fitness) {
            self.best.offer(genome, fit);
            next.push((self.space.unit(genome), fit.total()));
        }
        // Stable sort: ties keep elites first, then batch order — deterministic.
        next.sort_by(|a, b| a.1.total_cmp(&b.1));
        self.population = next;
    }

    fn best(&self) -> Option<(Genome, Fitness)> {
        self.best.get()
    }

    fn experiment_evaluations(&self) -> usize {
        self.warm.map_or(0, |w| w.experiments)
    }
}
