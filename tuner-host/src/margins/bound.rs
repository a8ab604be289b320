//! `--max-ms`: tuning under a robustness bound. A candidate channel whose sensitivity
//! peak Ms exceeds the bound is infeasible: its fitness becomes [`INFEASIBLE`] plus its
//! Ms, above any AE a feasible channel can have (so no infeasible candidate wins while a
//! feasible one exists) and still ordered, so a population with none feasible moves
//! towards the bound. The plant's response is computed once; each candidate's Ms is its
//! controller on that grid, strided then refined ([`super::analysis::quick_ms`]).

use super::{preset_form, LoopForm, PlantResponse};
use crate::evaluation::episode::config_for;
use crate::evaluation::Objective;
use crate::genome::{Channel, Fitness, Genome};
use plant_model::AnyPlant;
use rayon::prelude::*;

/// The fitness floor of an infeasible channel (AE is a mean of |error| in m/s or rad/s:
/// far below this for any loop that is not diverging, and a diverging one is unstable,
/// hence infeasible too).
pub const INFEASIBLE: f32 = 1.0e3;

/// An objective whose channels above the Ms bound are infeasible.
pub struct MsBounded<'a> {
    inner: &'a mut (dyn Objective + Send),
    plant: AnyPlant,
    response: PlantResponse,
    form: LoopForm,
    max_ms: f32,
}

impl<'a> MsBounded<'a> {
    /// `inner` under the bound `max_ms` on `plant`.
    ///
    /// # Errors
    /// The plant's response cannot be computed (the Husky's linearisation failed).
    pub fn new(
        inner: &'a mut (dyn Objective + Send),
        plant: &AnyPlant,
        max_ms: f32,
    ) -> Result<Self, String> {
        Ok(Self {
            inner,
            plant: *plant,
            response: PlantResponse::new(plant)?,
            form: preset_form(plant),
            max_ms,
        })
    }
}

/// Each channel's Ms of `genome`'s controller on `plant` (`inf` if unstable; past
/// `max_ms`, the first operating point's that exceeds it).
fn ms(
    plant: &AnyPlant,
    r: &PlantResponse,
    form: LoopForm,
    genome: &Genome,
    max_ms: f32,
) -> (f32, f32) {
    let config = config_for(plant, genome);
    (
        r.channel_ms(Channel::Linear, &config.linear, form, max_ms),
        r.channel_ms(Channel::Angular, &config.angular, form, max_ms),
    )
}

/// `ae`, or the infeasible fitness of a channel of peak `ms` over `max_ms`.
fn bounded(ae: f32, ms: f32, max_ms: f32) -> f32 {
    if ms <= max_ms {
        ae
    } else if ms.is_finite() {
        INFEASIBLE + ms
    } else {
        2.0 * INFEASIBLE
    }
}

impl Objective for MsBounded<'_> {
    fn evaluate(&mut self, batch: &[Genome]) -> Vec<Fitness> {
        let fitness = self.inner.evaluate(batch);
        let (plant, response, form) = (&self.plant, &self.response, self.form);
        let max_ms = self.max_ms;
        let peaks: Vec<(f32, f32)> = batch
            .par_iter()
            .map(|g| ms(plant, response, form, g, max_ms))
            .collect();
        fitness
            .into_iter()
            .zip(peaks)
            .map(|(f, (linear, angular))| Fitness {
                linear: bounded(f.linear, linear, self.max_ms),
                angular: bounded(f.angular, angular, self.max_ms),
            })
            .collect()
    }

    fn complete(&self) -> bool {
        self.inner.complete()
    }

    // A live run's re-runs are the robots', bound or not.
    fn rerun(
        &mut self,
        config: &pid_nostd::DualPidConfig<f32>,
        route: &plant_model::Route,
    ) -> Option<Result<Fitness, crate::evaluation::fitness::Rerun>> {
        self.inner.rerun(config, route)
    }

    fn rerun_robots(&self, route: &plant_model::Route) -> Vec<(String, Fitness)> {
        self.inner.rerun_robots(route)
    }
}
