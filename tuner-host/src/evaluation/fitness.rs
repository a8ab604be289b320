//! Evaluating a genome: the closed loop reported numbers are measured on, and the paper's
//! training evaluator behind the [`Objective`] interface the searches call.

pub use super::episode::{
    config_for, convert_config, episode, fitness_of, ScalarKind, Start, UNFIT,
};

use crate::genome::{Fitness, Genome};
use pid_nostd::{ConfigError, DualPidConfig, Twist};
use plant_model::{AnyPlant, EpisodeReport, Route, Sample};

/// Turns a batch of genomes into their fitness, in batch order. One genome scored is one
/// *evaluation*, whatever the objective runs for it (several routes, several plant
/// variants): the budget counts genomes, so every algorithm gets the same number of calls
/// on the same objective.
pub trait Objective {
    /// Fitness of every genome of `batch`, in order.
    fn evaluate(&mut self, batch: &[Genome]) -> Vec<Fitness>;

    /// `false` if the last batch could not be scored in full (a live robot stopped
    /// mid-generation, `ros2 tune`): the driver then drops that batch and stops, so the
    /// outputs cover whole generations only. A model always scores in full.
    fn complete(&self) -> bool {
        true
    }

    /// The winner `config` re-run from rest on `route` on what the candidates were scored
    /// on, when that is not the run's model (a live robot, `ros2 tune`): its AE pair, or
    /// why it could not run. `None` for a model, whose re-run is the reporter's.
    fn rerun(
        &mut self,
        _config: &pid_nostd::DualPidConfig<f32>,
        _route: &plant_model::Route,
    ) -> Option<Result<Fitness, Rerun>> {
        None
    }

    /// Each robot's AE pair from the last [`Objective::rerun`] on `route`, when the
    /// winner ran on several (`ros2 tune --fleet`): `(namespace, AE)` in the order the
    /// robots were given. Empty otherwise.
    fn rerun_robots(&self, _route: &plant_model::Route) -> Vec<(String, Fitness)> {
        Vec::new()
    }
}

/// Why the winner's re-run on the robot has no AE.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Rerun {
    /// The live safety stopped it: the gains are not to be flashed (the verdict says so).
    Stopped(String),
    /// The robot could not run it (no odometry, DDS): the run fails.
    Failed(String),
}

/// Any `FnMut(&[Genome]) -> Vec<Fitness>` is an objective (analytic test functions).
impl<F: FnMut(&[Genome]) -> Vec<Fitness>> Objective for F {
    fn evaluate(&mut self, batch: &[Genome]) -> Vec<Fitness> {
        self(batch)
    }
}

/// The closed loop a result is measured on: a plant preset (with its parameters) and the
/// controller's number type. Every reported number (the AE lines, the step files, the
/// figures) is measured here, from rest, so `tuner-host evaluate` and the firmware
/// reproduce it bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct ClosedLoop {
    plant: AnyPlant,
    scalar: ScalarKind,
}

impl ClosedLoop {
    /// `plant` (its parameters as given) under a controller running on `scalar`.
    pub fn new(plant: AnyPlant, scalar: ScalarKind) -> Self {
        Self { plant, scalar }
    }

    /// The plant preset (with its parameters).
    pub fn plant(&self) -> &AnyPlant {
        &self.plant
    }

    /// The number type of the controller.
    pub fn scalar(&self) -> ScalarKind {
        self.scalar
    }

    /// The full controller setup for `genome`: the preset's controller options with the
    /// genome's gains. This is what the emitted file's `CONFIG` holds.
    pub fn config_for(&self, genome: &Genome) -> DualPidConfig<f32> {
        config_for(&self.plant, genome)
    }

    /// Fitness of `config` from rest on `route`.
    pub fn fitness_from_rest(&self, config: &DualPidConfig<f32>, route: &Route) -> Fitness {
        match self.step_report(config, route) {
            Ok(report) => fitness_of(&report),
            Err(_) => Fitness {
                linear: UNFIT,
                angular: UNFIT,
            },
        }
    }

    /// The episode report of `config` on `route` from rest.
    ///
    /// # Errors
    /// The controller configuration is invalid for the scalar type.
    pub fn step_report(
        &self,
        config: &DualPidConfig<f32>,
        route: &Route,
    ) -> Result<EpisodeReport, ConfigError> {
        let mut plant = self.plant;
        episode(self.scalar, config, &mut plant, route, Start::Rest, &mut ())
    }

    /// The step response of `config` on `route` from rest, one sample per 50 Hz period.
    ///
    /// # Errors
    /// The controller configuration is invalid for the scalar type.
    pub fn step_response(
        &self,
        config: &DualPidConfig<f32>,
        route: &Route,
    ) -> Result<(EpisodeReport, Vec<Sample>), ConfigError> {
        let mut samples = Vec::with_capacity(route.len());
        let mut plant = self.plant;
        let report = episode(
            self.scalar,
            config,
            &mut plant,
            route,
            Start::Rest,
            &mut |s: &Sample| samples.push(*s),
        )?;
        Ok((report, samples))
    }
}

/// The training objective of the paper: genomes scored on one plant preset and route, the
/// same way every time (from rest, or with `--carry-over` where the previous individual
/// left the robot).
#[derive(Clone, Debug)]
pub struct Evaluator {
    closed_loop: ClosedLoop,
    route: Route,
    /// With carry-over: the plant as the last individual left it, and its measurement.
    carry: Option<(AnyPlant, Twist<f32>)>,
}

impl Evaluator {
    /// An evaluator on `plant` (its parameters as given) and `route`. With `carry_over`,
    /// each individual starts where the previous one left the robot, so a batch is
    /// evaluated in order on one thread.
    pub fn new(plant: AnyPlant, route: Route, scalar: ScalarKind, carry_over: bool) -> Self {
        let carry = carry_over.then(|| {
            let mut rest = plant;
            plant_model::Plant::reset(&mut rest);
            (rest, Twist::new(0.0, 0.0))
        });
        Self {
            closed_loop: ClosedLoop::new(plant, scalar),
            route,
            carry,
        }
    }

    /// The plant and number type the genomes are scored on.
    pub fn closed_loop(&self) -> &ClosedLoop {
        &self.closed_loop
    }

    /// Fitness of every genome of `batch` on the training route, in batch order. From
    /// rest, the evaluations are independent and run on the current rayon pool; the result
    /// does not depend on the number of threads.
    pub fn evaluate(&mut self, batch: &[Genome]) -> Vec<Fitness> {
        let closed_loop = self.closed_loop;
        if let Some((plant, measurement)) = &mut self.carry {
            let mut out = Vec::with_capacity(batch.len());
            for genome in batch {
                let config = closed_loop.config_for(genome);
                let start = Start::CarryOver(*measurement);
                match episode(
                    closed_loop.scalar,
                    &config,
                    plant,
                    &self.route,
                    start,
                    &mut (),
                ) {
                    Ok(report) => {
                        *measurement = report.final_measurement;
                        if report.diverged {
                            // A blown-up robot is not a state to start the next one from:
                            // the experimenter would restart the simulation.
                            plant_model::Plant::reset(plant);
                            *measurement = Twist::new(0.0, 0.0);
                        }
                        out.push(fitness_of(&report));
                    }
                    Err(_) => out.push(Fitness {
                        linear: UNFIT,
                        angular: UNFIT,
                    }),
                }
            }
            return out;
        }
        let configs: Vec<DualPidConfig<f32>> = batch
            .iter()
            .map(|genome| closed_loop.config_for(genome))
            .collect();
        let (plant, scalar) = (closed_loop.plant(), closed_loop.scalar());
        super::lanes::fitness_from_rest(scalar, plant, &configs, &self.route)
    }
}

impl Objective for Evaluator {
    fn evaluate(&mut self, batch: &[Genome]) -> Vec<Fitness> {
        Evaluator::evaluate(self, batch)
    }
}
