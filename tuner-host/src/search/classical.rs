//! The classical tuning rules as baselines, each from an experiment on the plant model —
//! the experiments a control engineer would run on the robot — one channel at a time
//! (the other commanded 0).
//!
//! - `ziegler-nichols`: a relay-feedback experiment (Åström & Hägglund, "Automatic tuning of
//!   simple regulators with specifications on phase and amplitude margins", Automatica
//!   1984): an ideal relay of amplitude d closes the loop, the output settles into a limit
//!   cycle of amplitude a and period T_u, and the describing function gives the ultimate
//!   gain K_u ≈ 4d/(πa). Then the Ziegler–Nichols PID rules (1942): K_p = 0.6 K_u,
//!   T_i = T_u/2, T_d = T_u/8.
//! - `simc`: an open-loop step, a first-order-plus-dead-time model fitted to it (or, when
//!   the step response is a ramp, an integrating model `k′·e^{−θs}/s` and SIMC's
//!   integrating rule, see [`step_model`]), and Skogestad's SIMC rules with τ_c = θ
//!   ("Simple analytic rules for model reduction and PID controller tuning", J. Process
//!   Control 2003) with the improved-SIMC derivative
//!   (Grimholt & Skogestad, "Optimal PI and PID control of first-order plus delay
//!   processes and evaluation of the original and improved SIMC rules", J. Process Control
//!   2018): τ replaced by τ + θ/3 and τ_D = θ/3, in series form, converted to the parallel
//!   gains the controller takes.
//!
//! Each experiment counts as one evaluation; the rule's gains are then scored once on the
//! training objective, so a rule spends 3 evaluations (more on an integrating plant,
//! where the step is repeated at smaller sizes until its slope scales with it).

mod experiments;

pub use experiments::{
    relay_experiment, step_experiment, step_model, ExperimentSettings, FopdtModel,
    IntegratingModel, StepModel, UltimatePoint, INTEGRATING_TAIL_RATIO, MAX_STEP_STRETCH,
    RAMP_SLOPE_TOLERANCE, SETTLED_TAIL_RATIO,
};

use super::optimizer::{BestPerChannel, Optimizer, TunerRng};
use crate::genome::{Channel, Fitness, Genome};
use experiments::DT;
use plant_model::AnyPlant;

/// Ziegler–Nichols PID gains `[k_p, k_i, k_d]` (parallel form) from the ultimate point.
pub fn ziegler_nichols_gains(point: &UltimatePoint) -> [f64; 3] {
    let kp = 0.6 * point.gain;
    let (ti, td) = (point.period_s / 2.0, point.period_s / 8.0);
    [kp, kp / ti, kp * td]
}

/// Improved-SIMC PID gains `[k_p, k_i, k_d]` (parallel form) for `model`, τ_c = θ.
/// A dead time of 0 is raised to one sample, below which the rule's gain is unbounded.
pub fn simc_gains(model: &FopdtModel) -> [f64; 3] {
    let theta = model.dead_time_s.max(DT);
    let tau_c = theta;
    let tau = model.time_constant_s + theta / 3.0;
    let kc = tau / (model.gain * (tau_c + theta));
    let tau_i = tau.min(4.0 * (tau_c + theta));
    let tau_d = theta / 3.0;
    // Series Kc(1 + 1/(τI s))(1 + τD s) = Kc(1 + τD/τI) + Kc/(τI s) + Kc·τD·s.
    [kc * (1.0 + tau_d / tau_i), kc / tau_i, kc * tau_d]
}

/// SIMC PI gains `[k_p, k_i, 0]` (parallel form) for an integrating `model`, τ_c = θ:
/// `Kc = 1/(k′(τc + θ))`, `τI = 4(τc + θ)` (Skogestad 2003, the integrating-process rule).
/// A dead time of 0 is raised to one sample, as in [`simc_gains`].
pub fn simc_integrating_gains(model: &IntegratingModel) -> [f64; 3] {
    let theta = model.dead_time_s.max(DT);
    let tau_c = theta;
    let kc = 1.0 / (model.slope_gain * (tau_c + theta));
    let tau_i = 4.0 * (tau_c + theta);
    [kc, kc / tau_i, 0.0]
}

/// Which classical rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Relay feedback + Ziegler–Nichols.
    ZieglerNichols,
    /// Step test + FOPDT fit + improved SIMC.
    Simc,
}

/// A classical rule as an [`Optimizer`]: its experiments run at construction; its one
/// batch is the rule's genome.
#[derive(Clone, Debug)]
pub struct Classical {
    genome: Genome,
    /// Experiments run to find the gains (one per channel, more for a ramp).
    experiments: usize,
    asked: bool,
    told: bool,
    best: BestPerChannel,
}

impl Classical {
    /// Runs `rule`'s experiments on `plant` (two, one per channel) and derives the gains.
    /// Negative gains (a plant with negative gain) are clamped to 0.
    ///
    /// # Errors
    /// An experiment failed (see [`relay_experiment`], [`step_experiment`]).
    pub fn new(
        rule: Rule,
        plant: &AnyPlant,
        settings: &ExperimentSettings,
    ) -> Result<Self, String> {
        let mut genes = [0.0; 6];
        let mut experiments = 0;
        for (chunk, channel) in genes.chunks_mut(3).zip(Channel::BOTH) {
            let triple = match rule {
                Rule::ZieglerNichols => {
                    experiments += 1;
                    ziegler_nichols_gains(&relay_experiment(plant, channel, settings)?)
                }
                Rule::Simc => {
                    let (model, steps) = step_model(plant, channel, settings)?;
                    experiments += steps;
                    match model {
                        StepModel::SelfRegulating(model) => simc_gains(&model),
                        StepModel::Integrating(model) => simc_integrating_gains(&model),
                    }
                }
            };
            for (slot, g) in chunk.iter_mut().zip(triple) {
                *slot = if g.is_finite() { g.max(0.0) } else { 0.0 };
            }
        }
        Ok(Self {
            genome: Genome(genes),
            experiments,
            asked: false,
            told: false,
            best: BestPerChannel::default(),
        })
    }

    /// The rule's gains.
    pub fn genome(&self) -> Genome {
        self.genome
    }
}

impl Optimizer for Classical {
    fn ask(&mut self, _rng: &mut TunerRng) -> Vec<Genome> {
        if std::mem::replace(&mut self.asked, true) {
            Vec::new()
        } else {
            vec![self.genome]
        }
    }

    fn tell(&mut self, batch: &[Genome], fitness: &[Fitness]) {
        for (genome, fit) in batch.iter().zip(fitness) {
            self.best.offer(genome, fit);
            self.told = true;
        }
    }

    fn best(&self) -> Option<(Genome, Fitness)> {
        self.best.get()
    }

    fn done(&self) -> bool {
        self.told
    }

    fn experiment_evaluations(&self) -> usize {
        self.experiments
    }
}
