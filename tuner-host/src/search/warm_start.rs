//! `--init simc`: start a search where a model-based rule already is, instead of
//! uniformly in a box six decades wide.
//!
//! On a robot an evaluation is a 6 s episode; a step test per channel gives a FOPDT model
//! and the SIMC rule's gains ([`super::classical`]), within a few per cent of the best any
//! search finds on the Husky. So the warm start spends the rule's budget (its two step
//! tests, then its gains as the first individual evaluated: 3 evaluations, counted like
//! any other) and draws the rest of the first generation around those gains, Gaussian in
//! the shared unit cube with standard deviation [`WarmStart::SPREAD`]. Since the rule's own
//! gains are evaluated first and every search keeps its best evaluated genome, a warm
//! search's best *training score* (the objective it selects by, on the training route) is
//! never worse than the rule's once the step tests are paid for. That is all it promises:
//! on the test route, or scored by another measure than the one it selects by, the search's
//! pick can be worse than the rule's. The step tests cost 3 evaluations on a plant whose
//! step settles within the experiment; more on a slow lag (the step is stretched) or an
//! integrating plant (the step is repeated at smaller sizes until the slope is linear).

use super::classical::{Classical, ExperimentSettings, Rule};
use super::optimizer::TunerRng;
use super::space::{reflect, standard_normal, SearchBox};
use crate::genome::Genome;
use plant_model::AnyPlant;

/// How a search draws its first generation (`--init`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Init {
    /// Uniform in the search box.
    Uniform,
    /// Around the SIMC gains of a step test on the plant (3 evaluations of the budget).
    Simc,
}

impl Init {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Init::Uniform => "uniform",
            Init::Simc => "simc",
        }
    }
}

/// A first generation around known gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WarmStart {
    /// The gains to start from: the first individual of the first generation, exactly.
    pub genome: Genome,
    /// Their unit-cube point in the search box.
    pub centre: [f64; 6],
    /// Standard deviation of the others around `centre`, unit-cube coordinates.
    pub spread: f64,
    /// Plant experiments spent to find `genome` (counted against the budget).
    pub experiments: usize,
}

impl WarmStart {
    /// Default spread: 0.02 of the box's six decades is 0.12 decade, a factor of 1.3 — the
    /// size of the gap between SIMC's gains and the searched optimum on the Husky.
    pub const SPREAD: f64 = 0.02;

    /// Around `genome` (already known: no experiments).
    pub fn around(genome: Genome, space: &SearchBox) -> Self {
        Self {
            genome,
            centre: space.unit(&genome),
            spread: Self::SPREAD,
            experiments: 0,
        }
    }

    /// Around the SIMC gains of a step test per channel on `plant` (2 experiments).
    ///
    /// # Errors
    /// The step test cannot be fitted on `plant`.
    pub fn simc(plant: &AnyPlant, space: &SearchBox) -> Result<Self, String> {
        let rule = Classical::new(Rule::Simc, plant, &ExperimentSettings::default())?;
        Ok(Self {
            experiments: 2,
            ..Self::around(rule.genome(), space)
        })
    }

    /// The `index`-th unit-cube point of a first generation: `centre` itself for index 0,
    /// else `centre` plus `spread · N(0, 1)` per coordinate, mirrored into the cube (six
    /// draws, in coordinate order).
    pub fn point(&self, index: usize, rng: &mut TunerRng) -> [f64; 6] {
        let mut x = self.centre;
        if index > 0 {
            for xi in &mut x {
                *xi = reflect(*xi + self.spread * standard_normal(rng));
            }
        }
        x
    }

    /// The genome of a first generation's `index`-th point `x` in `space`: exactly
    /// [`Self::genome`] for index 0 (no round trip through the logarithm).
    pub fn genome_at(&self, index: usize, x: &[f64; 6], space: &SearchBox) -> Genome {
        if index == 0 {
            self.genome
        } else {
            space.genome(x)
        }
    }
}
