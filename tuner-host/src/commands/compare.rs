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
//! objective it is the train AE), and its wall time. Every column but `wall_s` (a timing)
//! is deterministic: the same command gives the same values for any `--threads`.
//! `DIR/compare.md` has the median and interquartile range per algorithm of the test AE
//! (linear + angular, the test route is never trained on) and of the AE on the test route
//! over [`UNSEEN_VARIANTS`] plant variants no run trained on, the seeds that fail, and the
//! anytime table (median over seeds of each `train_ae_after_N`). `--plot` adds
//! `compare.svg` and `convergence.svg`.

pub mod anytime;

use crate::evaluation::objective::{self, ObjectiveArgs};
use crate::evaluation::plants::{self, PlantName};
use crate::evaluation::{ClosedLoop, ScalarKind};
use crate::failure::{print_stdout, Failure};
use crate::genome::{Channel, Genome};
use crate::outputs::atomic as output;
use crate::run::{self, RunSettings};
use crate::search::ep::{EpSettings, Mutation};
use crate::search::{Algorithm, Init, Limits, SearchBox};
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Plant variants (seeds `UNSEEN_VARIANT_SEED..`) the robust column averages over.
pub const UNSEEN_VARIANTS: usize = 16;

/// Columns of `compare.csv`.
pub const COMPARE_HEADER: [&str; 24] = [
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
    /// Wall time of the run, s.
    pub wall_s: f64,
}

/// Runs every algorithm for every seed; the rows in `Algorithm::ALL` × seed order.
///
/// # Errors
/// The objective cannot be built (e.g. `--robust` on a preset without variants).
pub fn compare_runs(args: &CompareArgs) -> Result<Vec<CompareRow>, Failure> {
    let (plant, intervals) = plants::load_with_intervals(args.plant, args.plant_config.as_deref())?;
    let scalar = ScalarKind::F32;
    let reporter = ClosedLoop::new(plant, scalar);
    let budget = usize::try_from(args.budget).unwrap_or(usize::MAX);
    // The paper's EP in its experiment-3 settings.
    let ep = EpSettings {
        population: 20,
        mutation: Mutation::Scaled,
        elitist: false,
    };
    let stop = AtomicBool::new(false);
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
        for seed in 1..=args.seeds {
            let started = Instant::now();
            let mut objective = args
                .objective
                .build_with(&plant, scalar, intervals.as_ref())?;
            let settings = RunSettings {
                experiment: 3,
                generations: usize::MAX,
                population: algorithm.batch(&ep),
                algorithm: algorithm.name().to_string(),
                seed,
                command: String::new(),
                scalar,
            };
            let limits = Limits {
                generations: usize::MAX,
                evaluations: Some(budget),
            };
            let nan = (f32::NAN, f32::NAN);
            let result = algorithm
                .build_with(ep, SearchBox::default(), &plant, init)
                .ok()
                .and_then(|mut optimizer| {
                    run::run_with(
                        &settings,
                        limits,
                        optimizer.as_mut(),
                        objective.as_mut(),
                        &reporter,
                        &stop,
                        &mut |_, _| {},
                    )
                });
            let row = match result {
                Some(r) => CompareRow {
                    algorithm,
                    init: algorithm.takes_init().then_some(init),
                    label: label.clone(),
                    seed,
                    progress: anytime::progress(
                        &r.history,
                        r.evaluations.saturating_sub(
                            r.history.iter().map(|g| g.individuals.len()).sum::<usize>(),
                        ),
                    ),
                    evaluations: r.evaluations,
                    gains: Some(r.best),
                    ae_train: (r.ae_train.linear, r.ae_train.angular),
                    ae_test: (r.ae_test.linear, r.ae_test.angular),
                    unseen: objective::unseen_variant_ae(
                        &plant,
                        scalar,
                        &r.config,
                        UNSEEN_VARIANTS,
                    )
                    .map_or(nan, |f| (f.linear, f.angular)),
                    wall_s: started.elapsed().as_secs_f64(),
                },
                None => CompareRow {
                    algorithm,
                    init: algorithm.takes_init().then_some(init),
                    label: label.clone(),
                    seed,
                    progress: Vec::new(),
                    evaluations: 0,
                    gains: None,
                    ae_train: nan,
                    ae_test: nan,
                    unseen: nan,
                    wall_s: started.elapsed().as_secs_f64(),
                },
            };
            rows.push(row);
        }
    }
    Ok(rows)
}

/// The `q`-quantile (0..=1) of `values` with linear interpolation; NaN for none.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let Some(last) = v.len().checked_sub(1) else {
        return f64::NAN;
    };
    let pos = q.clamp(0.0, 1.0) * last as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    let a = v.get(i).copied().unwrap_or(f64::NAN);
    let b = v.get(i + 1).copied().unwrap_or(a);
    a + frac * (b - a)
}

/// Linear + angular, in `f64`.
fn sum(pair: (f32, f32)) -> f64 {
    f64::from(pair.0) + f64::from(pair.1)
}

/// The markdown summary of `rows` (see the module docs).
pub fn markdown(rows: &[CompareRow], plant: &str, budget: u64, seeds: u64) -> String {
    let mut md = format!(
        "Plant `{plant}`, budget {budget} evaluations, seeds 1..={seeds}. AE = linear + angular.\n\
         Test: the paper's test route, nominal plant. Unseen variants: mean over {UNSEEN_VARIANTS} \
         plant variants (seeds not used in training) on the test route.\n\n\
         | algorithm | evaluations | test AE median | test AE IQR | train AE median | unseen-variant AE median | unseen-variant AE IQR |\n\
         |---|---|---|---|---|---|---|\n"
    );
    let mut medians = Vec::new();
    for algorithm in Algorithm::ALL {
        let mine: Vec<&CompareRow> = rows.iter().filter(|r| r.algorithm == algorithm).collect();
        if mine.is_empty() {
            continue;
        }
        let test: Vec<f64> = mine.iter().map(|r| sum(r.ae_test)).collect();
        let train: Vec<f64> = mine.iter().map(|r| sum(r.ae_train)).collect();
        let unseen: Vec<f64> = mine.iter().map(|r| sum(r.unseen)).collect();
        let evals: Vec<f64> = mine.iter().map(|r| r.evaluations as f64).collect();
        let iqr = |v: &[f64]| quantile(v, 0.75) - quantile(v, 0.25);
        let cell = |v: f64| {
            if v.is_finite() {
                format!("{v:.4}")
            } else {
                "n/a".to_string()
            }
        };
        md.push_str(&format!(
            "| {} | {:.0} | {} | {} | {} | {} | {} |\n",
            mine.first().map_or("", |r| r.label.as_str()),
            quantile(&evals, 0.5),
            cell(quantile(&test, 0.5)),
            cell(iqr(&test)),
            cell(quantile(&train, 0.5)),
            cell(quantile(&unseen, 0.5)),
            cell(iqr(&unseen))
        ));
        medians.push((algorithm, quantile(&test, 0.5), quantile(&unseen, 0.5)));
    }
    let lowest = |pick: fn(&(Algorithm, f64, f64)) -> f64| {
        medians
            .iter()
            .filter(|m| pick(m).is_finite())
            .min_by(|a, b| pick(a).total_cmp(&pick(b)))
            .map_or("none", |m| m.0.name())
    };
    md.push_str(&format!(
        "\nLowest median test AE: {}. Lowest median unseen-variant AE: {}.\n",
        lowest(|m| m.1),
        lowest(|m| m.2)
    ));
    md.push_str(&anytime::failing_seeds_line(rows));
    md.push_str(&anytime::markdown_table(
        rows,
        usize::try_from(budget).unwrap_or(usize::MAX),
    ));
    md
}

/// Writes `compare.csv` and `compare.md` into `dir`; `budget` is the comparison's
/// evaluation budget (anytime columns beyond it are empty).
///
/// # Errors
/// The first file that could not be written.
pub fn write(
    dir: &Path,
    rows: &[CompareRow],
    md: &str,
    budget: u64,
) -> Result<(), output::OutputError> {
    output::create_dir(dir)?;
    let f = |v: f32| format!("{v:?}");
    let budget = usize::try_from(budget).unwrap_or(usize::MAX);
    output::write_csv(
        &dir.join("compare.csv"),
        output::Durability::Synced,
        &COMPARE_HEADER,
        rows.iter().map(|r| {
            let mut row = vec![
                r.algorithm.name().to_string(),
                r.init.map_or(String::new(), |i| i.name().to_string()),
                r.seed.to_string(),
                r.evaluations.to_string(),
            ];
            for channel in Channel::BOTH {
                let g = r.gains.map(|g| g.gains(channel));
                row.extend(
                    [g.map(|g| g.kp), g.map(|g| g.ki), g.map(|g| g.kd)]
                        .map(|v| f(v.unwrap_or(f32::NAN))),
                );
            }
            row.extend(
                [
                    r.ae_train.0,
                    r.ae_train.1,
                    r.ae_test.0,
                    r.ae_test.1,
                    r.unseen.0,
                    r.unseen.1,
                ]
                .map(f),
            );
            row.extend(anytime::ANYTIME_BUDGETS.iter().map(|&b| {
                let v = anytime::best_after(r, b, budget);
                if v.is_finite() {
                    f(v)
                } else {
                    String::new()
                }
            }));
            row.push(format!("{:.3}", r.wall_s));
            row
        }),
    )?;
    output::write_text(&dir.join("compare.md"), output::Durability::Synced, md)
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
    let md = markdown(&rows, args.plant.name(), args.budget, args.seeds);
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
