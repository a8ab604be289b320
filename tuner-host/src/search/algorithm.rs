//! `--algorithm`: the searches and rules behind the one [`Optimizer`] interface.

use super::classical::{Classical, ExperimentSettings, Rule};
use super::ep::{Ep, EpSettings};
use super::ep_plus::{EpPlus, EpPlusSettings};
use super::ga::{Ga, GaSettings};
use super::optimizer::Optimizer;
use super::pso::{Pso, PsoSettings};
use super::random::RandomSearch;
use super::space::SearchBox;
use super::warm_start::{Init, WarmStart};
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

    /// `true` for the searches `--init` applies to (ep-plus, ga, pso).
    pub fn takes_init(self) -> bool {
        matches!(self, Algorithm::EpPlus | Algorithm::Ga | Algorithm::Pso)
    }

    /// The first generation when `--init` is not given: uniform for every search.
    pub fn default_init(self) -> Init {
        Init::Uniform
    }

    /// The optimizer with its default settings and [`Self::default_init`] (see
    /// [`Self::build_with`]).
    ///
    /// # Errors
    /// See [`Self::build_with`].
    pub fn build(
        self,
        ep: EpSettings,
        space: SearchBox,
        plant: &AnyPlant,
    ) -> Result<Box<dyn Optimizer + Send>, String> {
        self.build_with(ep, space, plant, self.default_init())
    }

    /// The optimizer with its default settings (`ep` with `ep`), searching `space`, its
    /// first generation drawn as `init` says; the classical rules (and `--init simc`) run
    /// their experiments on `plant` now.
    ///
    /// # Errors
    /// A classical rule's experiment failed on `plant`, or `init` is not uniform for an
    /// algorithm that does not take it.
    pub fn build_with(
        self,
        ep: EpSettings,
        space: SearchBox,
        plant: &AnyPlant,
        init: Init,
    ) -> Result<Box<dyn Optimizer + Send>, String> {
        let warm = match init {
            Init::Uniform => None,
            Init::Simc if self.takes_init() => Some(WarmStart::simc(plant, &space)?),
            Init::Simc => {
                return Err(format!(
                    "--init simc applies to ep-plus, ga and pso, not {}",
                    self.name()
                ))
            }
        };
        self.build_warm(ep, space, plant, warm)
    }

    /// The optimizer as [`Self::build_with`] builds it, its first generation around
    /// `warm` when given (a warm start found elsewhere: `ros2 tune --init simc`'s step
    /// test on the robot), else uniform.
    ///
    /// # Errors
    /// A classical rule's experiment failed on `plant`, or a warm start for an algorithm
    /// that does not take one.
    pub fn build_warm(
        self,
        ep: EpSettings,
        space: SearchBox,
        plant: &AnyPlant,
        warm: Option<WarmStart>,
    ) -> Result<Box<dyn Optimizer + Send>, String> {
        if warm.is_some() && !self.takes_init() {
            return Err(format!(
                "--init simc applies to ep-plus, ga and pso, not {}",
                self.name()
            ));
        }
        Ok(match self {
            Algorithm::Ep => Box::new(Ep::new(ep)),
            Algorithm::Ga => {
                let ga = Ga::new(GaSettings::default(), space);
                Box::new(match warm {
                    Some(w) => ga.with_warm_start(w),
                    None => ga,
                })
            }
            Algorithm::Pso => {
                let pso = Pso::new(PsoSettings::default(), space);
                Box::new(match warm {
                    Some(w) => pso.with_warm_start(w),
                    None => pso,
                })
            }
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
            Algorithm::EpPlus => {
                let ep_plus = EpPlus::new(EpPlusSettings::default(), space);
                Box::new(match warm {
                    Some(w) => ep_plus.with_warm_start(w),
                    None => ep_plus,
                })
            }
        })
    }
}
