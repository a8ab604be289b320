//! `--max-ms`: tuning under a robustness bound. A candidate channel whose sensitivity
//! peak Ms exceeds the bound is infeasible: its fitness becomes [`INFEASIBLE`] times its
//! Ms, above any score a feasible channel can have (AE, ITAE on a long route, a diverged
//! episode's: so no infeasible candidate wins while a feasible one exists) and still
//! ordered, so a population with none feasible moves towards the bound. The plant's response is computed once; each candidate's Ms is its
//! controller on that grid, strided then refined ([`super::analysis::quick_ms`]).

use super::{preset_form, LoopForm, PlantResponse};
use crate::evaluation::episode::config_for;
use crate::evaluation::Objective;
use crate::genome::{Channel, Fitness, Genome};
use plant_model::AnyPlant;
use rayon::prelude::*;

/// The scale of an infeasible channel's fitness, `INFEASIBLE × Ms`. Every feasible score
/// is far below it: a diverged episode scores an error of 1e6 on each remaining sample
/// (`plant_model::DIVERGED_ERROR`), so even its ITAE on a 32-segment route of 30 s each,
/// 1e6 × 960² / 2 ≈ 5e11, is under 1e30 (an additive floor such as 1000 + Ms was not:
/// a feasible ITAE of 1152 on a 96 s route outranked it).
pub const INFEASIBLE: f32 = 1.0e30;

/// Ms is capped here in the infeasible fitness (so that `INFEASIBLE × Ms` stays finite);
/// an unstable loop scores `INFEASIBLE × MS_CAP`, the worst of all.
const MS_CAP: f32 = 1.0e6;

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
/// An infeasible channel never scores better than its own episode did (an aborted one's
/// score stays the worse).
fn bounded(ae: f32, ms: f32, max_ms: f32) -> f32 {
    if ms <= max_ms {
        ae
    } else {
        // `min` of NaN is the cap: a NaN peak counts as unstable.
        ae.max(INFEASIBLE * ms.min(MS_CAP))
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

#[cfg(test)]
mod order_tests {
    use super::bounded;

    #[test]
    fn an_infeasible_channel_ranks_below_every_feasible_score_and_by_its_ms() {
        let max_ms = 1.6;
        // A feasible loop's ITAE on a 96 s route (the review's counterexample to 1000 + Ms)
        // and a diverged episode's ITAE on a long route both beat any infeasible one.
        for feasible in [0.01, 1152.0, 5.0e11] {
            assert!(bounded(feasible, 1.5, max_ms) < bounded(0.01, 1.7, max_ms));
        }
        // Infeasible ones stay ordered by Ms, an unstable loop (or a NaN peak) last.
        assert!(bounded(0.01, 1.7, max_ms) < bounded(0.01, 2.5, max_ms));
        assert!(bounded(0.01, 2.5, max_ms) < bounded(0.01, f32::INFINITY, max_ms));
        assert_eq!(
            bounded(0.01, f32::NAN, max_ms),
            bounded(0.01, f32::INFINITY, max_ms)
        );
        assert!(bounded(0.01, f32::INFINITY, max_ms).is_finite());
        // An aborted candidate's score is not improved by being infeasible too.
        assert_eq!(bounded(f32::INFINITY, 1.7, max_ms), f32::INFINITY);
        // Within the bound, the score is the episode's own.
        assert_eq!(bounded(0.25, 1.6, max_ms), 0.25);
    }
}
