//! The runs of a comparison: every algorithm for every seed at the same budget, on the
//! same objective, each winner scored the same way.

use super::{anytime, CompareArgs, CompareRow, UNSEEN_VARIANTS};
use crate::evaluation::objective;
use crate::evaluation::plants;
use crate::evaluation::plants::Intervals;
use crate::evaluation::Objective;
use crate::evaluation::{ClosedLoop, ScalarKind};
use crate::failure::Failure;
use crate::margins::bound::MsBounded;
use crate::margins::{preset_form, PlantResponse};
use crate::run::{self, RunResult, RunSettings};
use crate::search::ep::{EpSettings, Mutation};
use crate::search::{Algorithm, Init, Limits, SearchBox};
use plant_model::AnyPlant;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// What every run of a comparison shares.
struct Bench<'a> {
    args: &'a CompareArgs,
    plant: AnyPlant,
    /// An identified plant's ±2σ intervals (`--robust N` draws within them).
    intervals: Option<Intervals>,
    scalar: ScalarKind,
    reporter: ClosedLoop,
    budget: usize,
    /// The paper's EP in its experiment-3 settings.
    ep: EpSettings,
    /// The plant's frequency response, for each winner's margins.
    response: PlantResponse,
    stop: AtomicBool,
}

/// One algorithm of the comparison, as its rows name it.
struct Entrant {
    algorithm: Algorithm,
    init: Init,
    label: String,
}

/// Runs every algorithm for every seed; the rows in `Algorithm::ALL` × seed order.
///
/// # Errors
/// The objective cannot be built (e.g. `--robust` on a preset without variants), or the
/// plant's frequency response for the margins cannot be computed.
pub fn compare_runs(args: &CompareArgs) -> Result<Vec<CompareRow>, Failure> {
    let (plant, intervals) = plants::load_with_intervals(args.plant, args.plant_config.as_deref())?;
    let scalar = ScalarKind::F32;
    let bench = Bench {
        args,
        plant,
        intervals,
        scalar,
        reporter: ClosedLoop::new(plant, scalar),
        budget: usize::try_from(args.budget).unwrap_or(usize::MAX),
        ep: EpSettings {
            population: 20,
            mutation: Mutation::Scaled,
            elitist: false,
        },
        stop: AtomicBool::new(false),
        response: PlantResponse::new(&plant).map_err(Failure::new)?,
    };
    let mut rows = Vec::new();
    for algorithm in Algorithm::ALL {
        let init = match args.init {
            Some(init) if algorithm.takes_init() => init,
            _ => algorithm.default_init(),
        };
        let label = if init == Init::Uniform {
            algorithm.name().to_string()
        } else {
            format!("{} (init {})", algorithm.name(), init.name())
        };
        let entrant = Entrant {
            algorithm,
            init,
            label,
        };
        for seed in 1..=args.seeds {
            rows.push(bench.run(&entrant, seed)?);
        }
    }
    Ok(rows)
}

impl Bench<'_> {
    /// One run of `entrant` with `seed`, scored.
    fn run(&self, entrant: &Entrant, seed: u64) -> Result<CompareRow, Failure> {
        let started = Instant::now();
        let algorithm = entrant.algorithm;
        let mut own =
            self.args
                .objective
                .build_with(&self.plant, self.scalar, self.intervals.as_ref())?;
        // --max-ms: the same objective, its channels above the bound made infeasible.
        let mut bounded;
        let objective: &mut (dyn Objective + Send) = match self.args.max_ms {
            Some(max_ms) if max_ms.is_finite() => {
                bounded =
                    MsBounded::new(own.as_mut(), &self.plant, max_ms).map_err(Failure::new)?;
                &mut bounded
            }
            _ => own.as_mut(),
        };
        let settings = RunSettings {
            experiment: 3,
            generations: usize::MAX,
            population: algorithm.batch(&self.ep),
            algorithm: algorithm.name().to_string(),
            seed,
            command: String::new(),
            scalar: self.scalar,
        };
        let limits = Limits {
            generations: usize::MAX,
            evaluations: Some(self.budget),
        };
        let result = algorithm
            .build_with(self.ep, SearchBox::default(), &self.plant, entrant.init)
            .ok()
            .and_then(|mut optimizer| {
                run::run_with(
                    &settings,
                    limits,
                    optimizer.as_mut(),
                    &mut *objective,
                    &self.reporter,
                    &self.stop,
                    &mut |_, _| {},
                )
            });
        let nan = (f32::NAN, f32::NAN);
        let mut row = CompareRow {
            algorithm,
            init: algorithm.takes_init().then_some(entrant.init),
            label: entrant.label.clone(),
            seed,
            progress: Vec::new(),
            evaluations: 0,
            gains: None,
            ae_train: nan,
            ae_test: nan,
            unseen: nan,
            margins: None,
            wall_s: 0.0,
        };
        if let Some(r) = result {
            self.score(&mut row, &r);
        }
        row.wall_s = started.elapsed().as_secs_f64();
        Ok(row)
    }

    /// `row` with what run `r` found, scored on the nominal plant and the unseen variants.
    fn score(&self, row: &mut CompareRow, r: &RunResult) {
        let individuals: usize = r.history.iter().map(|g| g.individuals.len()).sum();
        row.progress = anytime::progress(&r.history, r.evaluations.saturating_sub(individuals));
        row.evaluations = r.evaluations;
        row.gains = Some(r.best);
        row.ae_train = (r.ae_train.linear, r.ae_train.angular);
        row.ae_test = (r.ae_test.linear, r.ae_test.angular);
        row.unseen =
            objective::unseen_variant_ae(&self.plant, self.scalar, &r.config, UNSEEN_VARIANTS)
                .map_or((f32::NAN, f32::NAN), |f| (f.linear, f.angular));
        row.margins = Some(self.response.margins(&r.config, preset_form(&self.plant)));
    }
}
