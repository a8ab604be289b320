//! `--algorithm`: the searches and rules behind the one [`Optimizer`] interface.

use super::classical::{Classical, ExperimentSettings, Rule};
use super::ep::{Ep, EpSettings};
use super::ep_plus::{EpPlus, EpPlusSettings};
use super::ga::{Ga, GaSettings};
use super::optimizer::Optimizer;
use super::pso::{Pso, PsoSettings};
use super::random::RandomSearch;
use super::space::SearchBox;
use plant_model::AnyPlant;

/// Every tuner `tuner-host` knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Algorithm {
    /// The paper's EP (`--experiment N` presets).
    Ep,
    /// Real-coded GA: tournament, BLX-0.5, Gaussian mutation, elitism.
    Ga,
    /// Global-best PSO (Eberhart & Shi coefficients).
    Pso,
    /// Uniform random search in the log-scaled box.
    Random,
    /// Relay feedback + Ziegler–Nichols rules.
    ZieglerNichols,
    /// Step test + FOPDT fit + improved SIMC rules.
    Simc,
    /// The project's EP: log-space, self-adaptive, (μ+λ), restarts.
    EpPlus,
}

impl Algorithm {
    /// All of them, in the order of `compare`'s table.
    pub const ALL: [Algorithm; 7] = [
        Algorithm::Ep,
        Algorithm::Ga,
        Algorithm::Pso,
        Algorithm::Random,
        Algorithm::ZieglerNichols,
        Algorithm::Simc,
        Algorithm::EpPlus,
    ];

    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Ep => "ep",
            Algorithm::Ga => "ga",
            Algorithm::Pso => "pso",
            Algorithm::Random => "random",
            Algorithm::ZieglerNichols => "ziegler-nichols",
            Algorithm::Simc => "simc",
            Algorithm::EpPlus => "ep-plus",
        }
    }

    /// Individuals per generation of the default settings (`ep`: the given EP's).
    pub fn batch(self, ep: &EpSettings) -> usize {
        match self {
            Algorithm::Ep => ep.population,
            Algorithm::Ga => GaSettings::default().population,
            Algorithm::Pso => PsoSettings::default().particles,
            Algorithm::Random => 20,
            Algorithm::ZieglerNichols | Algorithm::Simc => 1,
            Algorithm::EpPlus => EpPlusSettings::default().offspring,
        }
    }

    /// The optimizer with its default settings (`ep` with `ep`), searching `space`; the
    /// classical rules run their experiments on `plant` now.
    ///
    /// # Errors
    /// A classical rule's experiment failed on `plant`.
    pub fn build(
        self,
        ep: EpSettings,
        space: SearchBox,
        plant: &AnyPlant,
    ) -> Result<Box<dyn Optimizer + Send>, String> {
        Ok(match self {
            Algorithm::Ep => Box::new(Ep::new(ep)),
            Algorithm::Ga => Box::new(Ga::new(GaSettings::default(), space)),
            Algorithm::Pso => Box::new(Pso::new(PsoSettings::default(), space)),
            Algorithm::Random => Box::new(RandomSearch::new(20, space)),
            Algorithm::ZieglerNichols => Box::new(Classical::new(
                Rule::ZieglerNichols,
                plant,
                &ExperimentSettings::default(),
            )?),
            Algorithm::Simc => Box::new(Classical::new(
                Rule::Simc,
                plant,
                &ExperimentSettings::default(),
            )?),
            Algorithm::EpPlus => Box::new(EpPlus::new(EpPlusSettings::default(), space)),
        })
    }
}
