//! Stage 2 of a tuning run: what it will run on and where it will write. The plant and
//! the routes are loaded, the output paths probed, the worker threads started and the
//! run's settings (its provenance) fixed, before any time is spent searching.

use super::options::Options;
use super::{probe_run_outputs, TuneArgs};
use crate::evaluation::{plants, ClosedLoop};
use crate::failure::{print_stdout, Failure};
use crate::routes::Routes;
use crate::run::RunSettings;
use crate::search::{Init, Limits};
use plant_model::AnyPlant;
use std::path::PathBuf;

/// A run ready to search.
pub(super) struct Plan {
    /// The checked options.
    pub options: Options,
    /// The plant model (`--plant`, `--plant-config`).
    pub plant: AnyPlant,
    /// An identified plant's ±2σ intervals (`--robust N` draws within them).
    pub intervals: Option<crate::evaluation::plants::Intervals>,
    /// The user's own routes (`--routes`), installed as the train and test routes.
    pub own_routes: Option<Routes>,
    /// The output directory.
    pub out: PathBuf,
    /// The worker threads of the evaluations.
    pub pool: rayon::ThreadPool,
    /// Everything that determines the result.
    pub settings: RunSettings,
    /// When the search stops.
    pub limits: Limits,
    /// The nominal plant's loop that scores the result from rest.
    pub reporter: ClosedLoop,
}

impl Plan {
    /// Loads, probes and settles what `options` ask for.
    pub fn new(args: &TuneArgs, options: Options, command_line: &str) -> Result<Self, Failure> {
        let (plant, intervals) =
            plants::load_with_intervals(args.plant, args.plant_config.as_deref())?;
        let own_routes = args.routes.as_deref().map(Routes::load).transpose()?;
        if let Some(routes) = &own_routes {
            crate::routes::install(routes.clone());
        }
        let out = args
            .out
            .clone()
            .unwrap_or_else(|| default_out(args, &options));
        probe_run_outputs(&out, args.emit.as_deref())?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(args.threads.unwrap_or(0) as usize)
            .build()
            .map_err(|e| Failure::new(format!("cannot start worker threads: {e}")))?;
        let population = if options.is_ep() {
            options.ep.population
        } else {
            options.algorithm.batch(&options.ep)
        };
        let settings = RunSettings {
            experiment: options.experiment,
            generations: options.generations,
            population,
            algorithm: description(args, &options),
            seed: args.seed,
            command: command_line.to_string(),
            scalar: args.scalar,
        };
        let limits = Limits {
            generations: options.generations,
            evaluations: options.budget,
        };
        Ok(Self {
            options,
            plant,
            intervals,
            own_routes,
            out,
            pool,
            settings,
            limits,
            reporter: ClosedLoop::new(plant, args.scalar),
        })
    }

    /// The run's first stdout line (not with `--quiet`): seed, plant, search and limits.
    pub fn announce(&self, args: &TuneArgs) -> Result<(), Failure> {
        if args.quiet {
            return Ok(());
        }
        let limit = if self.settings.generations == usize::MAX {
            "unlimited".to_string()
        } else {
            self.settings.generations.to_string()
        };
        let config = args
            .plant_config
            .as_ref()
            .map_or_else(String::new, |c| format!(" plant-config={}", c.display()));
        // The experiment is one of the paper's EP runs: another algorithm shows it only
        // when it was asked for.
        let experiment = if self.options.is_ep() || args.experiment.is_some() {
            format!(" experiment={}", self.options.experiment)
        } else {
            String::new()
        };
        print_stdout(&format!(
            "seed={}{experiment} plant={}{config} {} generations={limit} population={}\n",
            args.seed,
            args.plant.name(),
            self.settings.algorithm,
            self.settings.population
        ))
    }
}

/// `runs/exp<N>-<plant>[-<config>]-seed<seed>`, or `runs/<algorithm>-...` for another
/// algorithm than `ep`.
fn default_out(args: &TuneArgs, options: &Options) -> PathBuf {
    let name = if options.is_ep() {
        format!("exp{}", options.experiment)
    } else {
        options.algorithm.name().to_string()
    };
    // A run on other parameters must not overwrite the nominal run's folder.
    let config = args.plant_config.as_deref().map_or_else(String::new, |c| {
        let stem = c
            .file_stem()
            .map_or_else(|| "config".into(), |s| s.to_string_lossy());
        format!("-{stem}")
    });
    PathBuf::from("runs").join(format!(
        "{name}-{}{config}-seed{}",
        args.plant.name(),
        args.seed
    ))
}

/// The search as provenance, e.g. `ep mutation=scaled elitist=false carry-over=false
/// scalar=f32`, then the objective, budget and init when not the paper's.
fn description(args: &TuneArgs, options: &Options) -> String {
    let mut description = if options.is_ep() {
        format!(
            "ep mutation={} elitist={} carry-over={} scalar={}",
            options.ep.mutation.name(),
            args.elitist,
            args.carry_over,
            args.scalar.name()
        )
    } else {
        format!(
            "{} carry-over={} scalar={}",
            options.algorithm.name(),
            args.carry_over,
            args.scalar.name()
        )
    };
    // The paper's run keeps its exact provenance; anything else says what it trained on.
    if !(options.is_ep() && args.objective.is_paper() && options.budget.is_none()) {
        description.push_str(&format!(" {}", args.objective.describe()));
        if let Some(b) = options.budget {
            description.push_str(&format!(" budget={b}"));
        }
        // Named only when not uniform, so files from before `--init` stay byte-equal.
        if options.init != Init::Uniform {
            description.push_str(&format!(" init={}", options.init.name()));
        }
    }
    description
}
