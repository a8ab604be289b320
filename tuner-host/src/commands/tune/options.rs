//! Stage 1 of a tuning run: the flags checked against each other, the experiment preset
//! applied. Nothing is read or written yet.

use super::setup::preset;
use super::TuneArgs;
use crate::evaluation::ScalarKind;
use crate::failure::Failure;
use crate::outputs::emit;
use crate::search::ep::EpSettings;
use crate::search::{Algorithm, Init};

/// What the flags ask for, once checked: the run's search and its limits.
pub(super) struct Options {
    /// The paper's experiment preset (default 3).
    pub experiment: u8,
    /// The search (or rule).
    pub algorithm: Algorithm,
    /// How its first generation is drawn.
    pub init: Init,
    /// Generation limit (`usize::MAX`: only the budget).
    pub generations: usize,
    /// Evaluation budget (`None` for `ep` without `--budget`: its generations are it).
    pub budget: Option<usize>,
    /// The EP settings: the preset's, overridden by the flags (`ep` only).
    pub ep: EpSettings,
}

impl Options {
    /// `true` for the paper's EP.
    pub fn is_ep(&self) -> bool {
        self.algorithm == Algorithm::Ep
    }

    /// Checks `args`' flags against each other (usage errors naming the flag) and
    /// applies the experiment preset.
    pub fn from_args(args: &TuneArgs) -> Result<Self, Failure> {
        let experiment = args.experiment.unwrap_or(3);
        let (preset_mutation, preset_population) = preset(experiment);
        let algorithm = args.algorithm;
        let is_ep = algorithm == Algorithm::Ep;
        if !is_ep && (args.population.is_some() || args.mutation.is_some() || args.elitist) {
            return Err(Failure::usage(format!(
                "--population, --mutation and --elitist apply to --algorithm ep, not {}",
                algorithm.name()
            )));
        }
        if args.init.is_some() && !algorithm.takes_init() {
            return Err(Failure::usage(format!(
                "--init applies to --algorithm ep-plus, ga and pso, not {}",
                algorithm.name()
            )));
        }
        if args.carry_over && !args.objective.is_paper() {
            return Err(Failure::usage(
                "--carry-over works with the paper's objective only (--fitness ae, no --robust, --route-set train)",
            ));
        }
        let generations = match (args.generations, is_ep) {
            (Some(n), _) => n as usize,
            (None, true) => 100,
            (None, false) => usize::MAX,
        };
        let budget = match (args.budget, is_ep) {
            (Some(n), _) => Some(usize::try_from(n).unwrap_or(usize::MAX)),
            (None, true) => None,
            (None, false) => Some(2000),
        };
        check_emit(args)?;
        Ok(Self {
            experiment,
            algorithm,
            init: args.init.unwrap_or(algorithm.default_init()),
            generations,
            budget,
            ep: EpSettings {
                population: args.population.unwrap_or(preset_population) as usize,
                mutation: args.mutation.unwrap_or(preset_mutation),
                elitist: args.elitist,
            },
        })
    }
}

/// `--emit`: a form the name asks for, and one that can hold the scalar.
fn check_emit(args: &TuneArgs) -> Result<(), Failure> {
    let Some(path) = &args.emit else {
        return Ok(());
    };
    let form = emit::Form::for_output(path).map_err(|e| Failure::usage(format!("--emit {e}")))?;
    // The C library runs DualPid<f32>: a header cannot hold fixed-point gains.
    if form == emit::Form::C && args.scalar != ScalarKind::F32 {
        return Err(Failure::usage(format!(
            "--emit {}: a C header holds an f32 configuration (pid-nostd-ffi); use --scalar f32, or a .rs file for {}",
            path.display(),
            args.scalar.name()
        )));
    }
    Ok(())
}
