//! One closed-loop episode: the firmware's controller (on `f32` or `I16F16`) built from a
//! configuration, run against a plant on a route, and the AE pair it scores. The base the
//! evaluators ([`super::fitness`], [`super::lanes`]) and objectives build on.

use crate::genome::{Channel, Fitness, Genome};
use pid_nostd::fixed::types::I16F16;
use pid_nostd::{ConfigError, DualPid, DualPidConfig, PidConfig, Scalar, Twist};
use plant_model::{AnyPlant, EpisodeReport, Observer, Route};

/// The number type the controller runs on, in the tuner exactly as in the firmware.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ScalarKind {
    /// `f32` (Cortex-M4F and up).
    F32,
    /// Saturating `I16F16` fixed point (Cortex-M0, no FPU).
    I16f16,
}

impl ScalarKind {
    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            ScalarKind::F32 => "f32",
            ScalarKind::I16f16 => "i16f16",
        }
    }
}

/// The score of an individual whose controller could not even be built or whose episode
/// produced no finite AE: worse than any real episode, still comparable.
pub const UNFIT: f32 = f32::MAX;

/// `config` with every value converted to `T` (rounding, saturating for fixed point).
pub fn convert_config<T: Scalar>(config: &PidConfig<f32>) -> PidConfig<T> {
    config.map(T::from_f32)
}

fn dual<T: Scalar>(config: &DualPidConfig<f32>) -> Result<DualPid<T>, ConfigError> {
    DualPid::new(DualPidConfig {
        linear: convert_config(&config.linear),
        angular: convert_config(&config.angular),
    })
}

/// The full controller setup for `genome` on `plant`: the preset's controller options
/// (`plant_model::controller_setup`) with the genome's gains.
pub fn config_for(plant: &AnyPlant, genome: &Genome) -> DualPidConfig<f32> {
    plant_model::controller_setup::default_controller(
        plant,
        genome.gains(Channel::Linear),
        genome.gains(Channel::Angular),
    )
}

/// Where an episode starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// Plant at rest (the default, and always for reported results).
    Rest,
    /// Plant as the previous episode left it, measuring this (the paper's MORSE artefact).
    CarryOver(Twist<f32>),
}

/// One closed-loop episode of `config` (run on `scalar`) against `plant` on `route`.
///
/// # Errors
/// The controller configuration is invalid for the scalar type.
pub fn episode<O: Observer>(
    scalar: ScalarKind,
    config: &DualPidConfig<f32>,
    plant: &mut AnyPlant,
    route: &Route,
    start: Start,
    observer: &mut O,
) -> Result<EpisodeReport, ConfigError> {
    fn run<T: Scalar, O: Observer>(
        mut pid: DualPid<T>,
        plant: &mut AnyPlant,
        route: &Route,
        start: Start,
        observer: &mut O,
    ) -> EpisodeReport {
        match start {
            Start::Rest => plant_model::run_episode_observed(&mut pid, plant, route, observer),
            Start::CarryOver(y0) => {
                plant_model::run_episode_carry_over(&mut pid, plant, route, y0, observer)
            }
        }
    }
    Ok(match scalar {
        ScalarKind::F32 => run(dual::<f32>(config)?, plant, route, start, observer),
        ScalarKind::I16f16 => run(dual::<I16F16>(config)?, plant, route, start, observer),
    })
}

/// The AE pair of a report, as `ChannelMetrics::reported_ae` gives it ([`UNFIT`] for a
/// non-finite AE).
pub fn fitness_of(report: &EpisodeReport) -> Fitness {
    Fitness {
        linear: report.linear.reported_ae(),
        angular: report.angular.reported_ae(),
    }
}
