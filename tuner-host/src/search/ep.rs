//! Evolutionary Programming as in the paper (Nyberg, §2.3), with the readings SPEC §1
//! decides where the paper is silent.

use super::optimizer::{BestPerChannel, Optimizer, Selection, TunerRng};
use crate::genome::{Fitness, Genome};
use rand_distr::{Distribution, Normal, StandardUniform};

/// The paper's stopping rule: stop once the fittest individual's AE is below 0.01 — read
/// as both channels below it.
pub const STOP_AE: f32 = 0.01;

/// Upper bounds of the paper's initial population: k_p ~ U(0,1), k_i ~ U(0,0.1),
/// k_d ~ U(0,0.01), for both channels.
pub const INITIAL_UPPER: [f64; 6] = [1.0, 0.1, 0.01, 1.0, 0.1, 0.01];

/// The two mutation operators of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mutation {
    /// Algorithm 2 (experiment 1): `add ~ N(0, 0.05)`, halved while `value + add < 0`.
    Additive,
    /// Algorithm 3 (experiments 2, 3): `add ~ value · N(0, 0.5)`, halved while negative.
    Scaled,
}

impl Mutation {
    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Mutation::Additive => "additive",
            Mutation::Scaled => "scaled",
        }
    }

    /// Mutates one gene. N(0, s) is read as standard deviation s (SPEC reading).
    pub fn apply(self, value: f64, rng: &mut TunerRng) -> f64 {
        let (sd, scale) = match self {
            Mutation::Additive => (0.05, 1.0),
            Mutation::Scaled => (0.5, value),
        };
        let z: f64 = match Normal::new(0.0, sd) {
            Ok(normal) => normal.sample(rng),
            Err(_) => 0.0,
        };
        let mut add = scale * z;
        // The paper's loop halves until non-negative; it always ends (add underflows to
        // -0.0 at worst), the bound only makes that obvious.
        for _ in 0..1100 {
            if value + add >= 0.0 {
                return value + add;
            }
            add *= 0.5;
        }
        value
    }
}

/// The settings of one EP run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpSettings {
    /// Individuals per generation (λ).
    pub population: usize,
    /// Mutation operator.
    pub mutation: Mutation,
    /// `false` (the paper): (1, λ), the next parent is the fittest of the current generation.
    /// `true`: (1 + λ), the parent is the best ever and survives unmutated in slot 0.
    pub elitist: bool,
}

/// The paper's EP: one parent, λ Gaussian mutants per generation, per-channel selection.
#[derive(Clone, Debug)]
pub struct Ep {
    settings: EpSettings,
    parent: Option<Genome>,
    best: BestPerChannel,
}

impl Ep {
    /// A new run; the first `ask` returns the paper's uniform initial population.
    pub fn new(settings: EpSettings) -> Self {
        Self {
            settings,
            parent: None,
            best: BestPerChannel::default(),
        }
    }
}

/// The paper's initial population: `n` genomes, genes drawn in order, uniform in
/// `[0, INITIAL_UPPER[i])`.
pub fn initial_population(n: usize, rng: &mut TunerRng) -> Vec<Genome> {
    (0..n)
        .map(|_| {
            let mut genes = INITIAL_UPPER;
            for gene in &mut genes {
                let u: f64 = StandardUniform.sample(rng);
                *gene *= u;
            }
            Genome(genes)
        })
        .collect()
}

impl Optimizer for Ep {
    fn selection(&self) -> Selection {
        Selection::PerChannel
    }

    fn ask(&mut self, rng: &mut TunerRng) -> Vec<Genome> {
        let Some(parent) = self.parent else {
            return initial_population(self.settings.population, rng);
        };
        let mutants = if self.settings.elitist {
            self.settings.population.saturating_sub(1)
        } else {
            self.settings.population
        };
        let mut batch = Vec::with_capacity(self.settings.population);
        if self.settings.elitist {
            batch.push(parent);
        }
        for _ in 0..mutants {
            let mut genes = parent.0;
            for gene in &mut genes {
                *gene = self.settings.mutation.apply(*gene, rng);
            }
            batch.push(Genome(genes));
        }
        batch
    }

    fn tell(&mut self, batch: &[Genome], fitness: &[Fitness]) {
        for (genome, fit) in batch.iter().zip(fitness) {
            self.best.offer(genome, fit);
        }
        self.parent = if self.settings.elitist {
            self.best.get().map(|(g, _)| g)
        } else {
            BestPerChannel::of_batch(batch, fitness).map(|(g, _)| g)
        };
    }

    fn best(&self) -> Option<(Genome, Fitness)> {
        self.best.get()
    }

    fn done(&self) -> bool {
        self.best
            .get()
            .is_some_and(|(_, f)| f.linear < STOP_AE && f.angular < STOP_AE)
    }
}

#[cfg(test)]
#[allow(clippy::expect_used, clippy::unwrap_used)]
mod tests {
    use super::*;
    use rand_core::SeedableRng;

    #[test]
    fn mutation_never_returns_a_negative_gain() {
        let mut rng = TunerRng::seed_from_u64(7);
        for m in [Mutation::Additive, Mutation::Scaled] {
            for &v in &[0.0, 1e-9, 0.01, 0.3, 2.0] {
                for _ in 0..2000 {
                    let out = m.apply(v, &mut rng);
                    assert!(out >= 0.0 && out.is_finite(), "{m:?} {v} -> {out}");
                }
            }
        }
    }

    #[test]
    fn scaled_mutation_keeps_zero_at_zero_and_is_relative() {
        let mut rng = TunerRng::seed_from_u64(1);
        assert_eq!(Mutation::Scaled.apply(0.0, &mut rng), 0.0);
        // The relative spread is the same at 1e-6 and at 1: scale-free.
        let spread = |v: f64, rng: &mut TunerRng| {
            let n = 4000;
            let mean_abs: f64 = (0..n)
                .map(|_| (Mutation::Scaled.apply(v, rng) - v).abs() / v)
                .sum::<f64>()
                / n as f64;
            mean_abs
        };
        let (small, large) = (spread(1e-6, &mut rng), spread(1.0, &mut rng));
        assert!((small - large).abs() < 0.05, "{small} vs {large}");
    }

    #[test]
    fn initial_population_is_inside_the_papers_box() {
        let mut rng = TunerRng::seed_from_u64(3);
        let pop = initial_population(500, &mut rng);
        for g in &pop {
            for (gene, upper) in g.0.iter().zip(INITIAL_UPPER) {
                assert!((0.0..upper).contains(gene));
            }
        }
        // and fills it: some k_d above 0.009, some k_p below 0.01
        assert!(pop.iter().any(|g| g.0[2] > 0.009));
        assert!(pop.iter().any(|g| g.0[0] < 0.01));
    }

    #[test]
    fn per_channel_selection_combines_the_best_of_each() {
        let mut ep = Ep::new(EpSettings {
            population: 2,
            mutation: Mutation::Scaled,
            elitist: false,
        });
        let a = Genome([1.0, 0.0, 0.0, 9.0, 0.0, 0.0]);
        let b = Genome([2.0, 0.0, 0.0, 8.0, 0.0, 0.0]);
        let fit = [
            Fitness {
                linear: 0.1,
                angular: 0.5,
            },
            Fitness {
                linear: 0.3,
                angular: 0.2,
            },
        ];
        ep.tell(&[a, b], &fit);
        let (best, f) = ep.best().expect("best after a tell");
        assert_eq!(best.0, [1.0, 0.0, 0.0, 8.0, 0.0, 0.0]);
        assert_eq!(
            f,
            Fitness {
                linear: 0.1,
                angular: 0.2
            }
        );
        let mut rng = TunerRng::seed_from_u64(0);
        let next = ep.ask(&mut rng);
        assert_eq!(next.len(), 2);
        // (1, λ): all mutants of the combined parent; k_i = k_d = 0 stay 0 under scaling.
        for g in next {
            assert_eq!([g.0[1], g.0[2], g.0[4], g.0[5]], [0.0; 4]);
        }
    }

    #[test]
    fn stops_only_when_both_channels_are_below_the_threshold() {
        let mut ep = Ep::new(EpSettings {
            population: 1,
            mutation: Mutation::Scaled,
            elitist: true,
        });
        let g = Genome([0.5; 6]);
        ep.tell(
            &[g],
            &[Fitness {
                linear: 0.005,
                angular: 0.02,
            }],
        );
        assert!(!ep.done());
        ep.tell(
            &[g],
            &[Fitness {
                linear: 0.005,
                angular: 0.009,
            }],
        );
        assert!(ep.done());
    }
}
