//! `tuner-host compare`: every algorithm over the same seeds at the same evaluation
//! budget, on the same objective, scored the same way.
//!
//! `DIR/compare.csv` has one row per algorithm and seed: [`COMPARE_HEADER`], i.e. the
//! algorithm and its `init` (`uniform` or `simc` for the searches that take `--init`,
//! empty for the others), the run's gains (the six the run would emit, as the controller
//! gets them), its AE on the train and test routes (nominal plant, from rest), its mean AE
//! on the test route over the [`UNSEEN_VARIANTS`] unseen plant variants (`NaN` on a preset
//! without variants), then `train_ae_after_N` for N in [`anytime::ANYTIME_BUDGETS`] (25,
//! 50, 100, 200, 400, 1000, 2000: the best training score, linear + angular, among the
//! genomes evaluated within the run's first N evaluations, the optimizer's own plant
//! experiments counted first; empty for an N beyond `--budget`; with the default
//! objective it is the train AE), the margins of its gains on the nominal plant per
//! channel (`gm_db_*`, `pm_deg_*`, `ms_*`, as `evaluate`'s `margins` lines: `inf` where a
//! margin does not exist, and `ms` for an unstable loop), and its wall time. Every column
//! but `wall_s` (a timing)
//! is deterministic: the same command gives the same values for any `--threads`.
//! `DIR/compare.md` has the median and interquartile range per algorithm of the test AE
//! (linear + angular, the test route is never trained on) and of the AE on the test route
//! over [`UNSEEN_VARIANTS`] plant variants no run trained on, the seeds that fail, the
//! margins table (median over seeds of each margin) and the anytime table (median over
//! seeds of each `train_ae_after_N`). `--max-ms` bounds every search. `--plot` adds
//! `compare.svg` and `convergence.svg`.

pub mod anytime;
mod runs;
mod table;

use crate::evaluation::objective::ObjectiveArgs;
use crate::evaluation::plants::{self, PlantName};
use crate::failure::{print_stdout, Failure};
use crate::genome::Genome;
use crate::margins::ChannelMargins;
use crate::outputs::atomic as output;
use crate::search::{Algorithm, Init};
use clap::Args;
use pid_nostd::Twist;
pub use runs::compare_runs;
use std::path::PathBuf;
use std::time::Instant;
use table::sum;
pub use table::{markdown, quantile, write};

/// Plant variants (seeds `UNSEEN_VARIANT_SEED..`) the robust column averages over.
pub const UNSEEN_VARIANTS: usize = 16;

/// Columns of `compare.csv`.
pub const COMPARE_HEADER: [&str; 30] = [
    "algorithm",
    "init",
    "seed",
    "evaluations",
    "kp_linear",
    "ki_linear",
    "kd_linear",
    "kp_angular",
    "ki_angular",
    "kd_angular",
    "ae_train_linear",
    "ae_train_angular",
    "ae_test_linear",
    "ae_test_angular",
    "ae_unseen_linear",
    "ae_unseen_angular",
    "train_ae_after_25",
    "train_ae_after_50",
    "train_ae_after_100",
    "train_ae_after_200",
    "train_ae_after_400",
    "train_ae_after_1000",
    "train_ae_after_2000",
    "gm_db_linear",
    "pm_deg_linear",
    "ms_linear",
    "gm_db_angular",
    "pm_deg_angular",
    "ms_angular",
    "wall_s",
];

/// Options of `compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Plant model preset.
    #[arg(long, value_enum, default_value_t = PlantName::Husky)]
    pub plant: PlantName,
    /// TOML file with the preset's parameters.
    #[arg(long, value_name = "FILE.toml")]
    pub plant_config: Option<PathBuf>,
    /// TOML file with a `train` and a `test` route of your own (docs/routes.md).
    #[arg(long, value_name = "FILE.toml")]
    pub routes: Option<PathBuf>,
    /// Number of seeds (1..=N) each algorithm is run with.
    #[arg(long, value_name = "N", default_value_t = 5,
          value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub seeds: u64,
    /// Evaluations per run (the classical rules use what their experiments need).
    #[arg(long, value_name = "N", default_value_t = 2000,
          value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub budget: u64,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// First generation of ep-plus, ga and pso (the others ignore it): `uniform`, or
    /// `simc`, around the SIMC gains of a step test (3 evaluations of the budget).
    #[arg(long, value_enum, value_name = "INIT")]
    pub init: Option<Init>,
    /// Training objective, the same for every algorithm.
    #[command(flatten)]
    pub objective: ObjectiveArgs,
    /// Worker threads for evaluations (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Do not print the table.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also draw `compare.svg` (per-algorithm box plots of the test AE) and
    /// `convergence.svg` (median and interquartile band of the best train AE against
    /// evaluations, per algorithm).
    #[arg(long)]
    pub plot: bool,
    /// Robustness bound for every search, as `tune --max-ms`: a candidate whose
    /// sensitivity peak Ms (docs/margins.md) exceeds it is infeasible. The classical
    /// rules are not searched: their Ms is reported, not bounded.
    #[arg(long, value_name = "MS", value_parser = crate::commands::tune::parse_max_ms)]
    pub max_ms: Option<f32>,
}

/// One run of the comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareRow {
    /// Algorithm.
    pub algorithm: Algorithm,
    /// How its first generation was drawn (`None`: the algorithm has no `--init`).
    pub init: Option<Init>,
    /// Its name in tables: the algorithm's, with ` (init simc)` when warm-started.
    pub label: String,
    /// Seed.
    pub seed: u64,
    /// Evaluations spent.
    pub evaluations: usize,
    /// The gains the run found (what `tuner-host --algorithm <a> --seed <s>` emits);
    /// `None` if the run produced none.
    pub gains: Option<Genome>,
    /// AE on the train route, nominal plant: (linear, angular).
    pub ae_train: (f32, f32),
    /// AE on the test route, nominal plant.
    pub ae_test: (f32, f32),
    /// Mean AE on the test route over the unseen variants (NaN without variants).
    pub unseen: (f32, f32),
    /// Best training score after each evaluation ([`anytime::progress`]).
    pub progress: Vec<f32>,
    /// The margins of the run's gains on the nominal plant, per channel (`None` if the
    /// run produced no gains).
    pub margins: Option<Twist<ChannelMargins>>,
    /// Wall time of the run, s.
    pub wall_s: f64,
}

/// The `compare` subcommand.
///
/// # Errors
/// Bad options, or an output that could not be written.
pub fn command(args: &CompareArgs) -> Result<u8, Failure> {
    if let Some(path) = &args.routes {
        let routes = crate::routes::Routes::load(path)?;
        let plant = plants::load(args.plant, args.plant_config.as_deref())?;
        for note in routes.notes(&plant) {
            eprintln!("note: {note}");
        }
        crate::routes::install(routes);
    }
    output::probe_output_dir(&args.out).map_err(|e| Failure::usage(format!("--out {e}")))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Failure::new(format!("cannot start worker threads: {e}")))?;
    let started = Instant::now();
    let rows = pool.install(|| compare_runs(args))?;
    let md = markdown(
        &rows,
        args.plant.name(),
        args.budget,
        args.seeds,
        args.max_ms,
    );
    write(&args.out, &rows, &md, args.budget).map_err(Failure::new)?;
    if args.plot {
        let test_ae: Vec<(String, f32)> = rows
            .iter()
            .map(|r| (r.algorithm.name().to_string(), r.ae_test.0 + r.ae_test.1))
            .collect();
        crate::outputs::plot::compare_svg(&args.out.join("compare.svg"), &test_ae)
            .map_err(Failure::new)?;
        let budget = usize::try_from(args.budget).unwrap_or(usize::MAX);
        let (curves, markers) = anytime::convergence(&rows, budget);
        crate::outputs::plot::convergence_svg(&args.out.join("convergence.svg"), &curves, &markers)
            .map_err(Failure::new)?;
    }
    if !args.quiet {
        print_stdout(&format!(
            "{md}{} runs in {:.1} s; outputs in {}\n",
            rows.len(),
            started.elapsed().as_secs_f64(),
            args.out.display()
        ))?;
    }
    Ok(0)
}
