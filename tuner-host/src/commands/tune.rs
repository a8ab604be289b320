//! Tuning (`tuner-host` without a subcommand): the paper's experiment presets, the flags
//! that override them, the run, and its outputs.

mod setup;

use crate::evaluation::fitness::Rerun;
use crate::evaluation::objective::ObjectiveArgs;
use crate::evaluation::plants::{self, PlantName};
use crate::evaluation::{ClosedLoop, Evaluator, Objective, ScalarKind};
use crate::failure::{print_stdout, Failure};
use crate::outputs::atomic::{self as output, Durability};
use crate::outputs::{emit, report, run_files};
use crate::routes::Routes;
use crate::run::{self, RunSettings};
use crate::search::ep::{EpSettings, Mutation};
use crate::search::{Algorithm, Init, Limits, SearchBox};
use crate::verdict;
use clap::Args;
use plant_model::Route;
use setup::{baseline_command, preset, progress_bar};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The seed used when `--seed` is not given. Fixed, so the default run is reproducible.
pub const DEFAULT_SEED: u64 = 20_190_527;

/// Options of a tuning run. `--experiment N` sets the paper's preset; the other flags
/// override parts of it.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The paper's experiment: 1 (additive mutation, population 10), 2 (scaled, 10),
    /// 3 (scaled, 20); 100 generations each. Default: 3.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=3))]
    pub experiment: Option<u8>,
    /// The search (or rule). `ep` is the paper's; the others ignore the EP options.
    #[arg(long, value_enum, default_value_t = Algorithm::Ep)]
    pub algorithm: Algorithm,
    /// Evaluation budget (genomes scored). Default: none for `ep` (its generations are the
    /// limit), 2000 for the others (experiment 3's 100 × 20).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    pub budget: Option<u64>,
    /// First generation of ep-plus, ga and pso: `uniform` in the search box, or `simc`:
    /// around the SIMC gains of a step test on the plant (its 3 evaluations count against
    /// the budget). Default: uniform.
    #[arg(long, value_enum, value_name = "INIT")]
    pub init: Option<Init>,
    /// Training objective (reported AEs are always the paper's, nominal plant, from rest).
    #[command(flatten)]
    pub objective: ObjectiveArgs,
    /// Number of generations (the initial population counts as the first).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub generations: Option<u32>,
    /// Individuals per generation (at least 2).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub population: Option<u32>,
    /// Mutation operator.
    #[arg(long, value_enum)]
    pub mutation: Option<Mutation>,
    /// Plant model preset.
    #[arg(long, value_enum, default_value_t = PlantName::Husky)]
    pub plant: PlantName,
    /// TOML file with the preset's parameters (unknown keys are errors).
    #[arg(long, value_name = "FILE.toml")]
    pub plant_config: Option<PathBuf>,
    /// TOML file with a `train` and a `test` route of your own, replacing the paper's
    /// (docs/routes.md).
    #[arg(long, value_name = "FILE.toml")]
    pub routes: Option<PathBuf>,
    /// Seed of every random choice of the run.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Keep the parent in each generation ((1+λ) instead of the paper's (1,λ)).
    #[arg(long)]
    pub elitist: bool,
    /// Start each individual's run where the previous one left the robot (the paper's
    /// MORSE behaviour). Evaluations then run in order on one thread.
    #[arg(long)]
    pub carry_over: bool,
    /// Number type of the controller in the loop (and in the emitted file).
    #[arg(long, value_enum, default_value_t = ScalarKind::F32)]
    pub scalar: ScalarKind,
    /// Worker threads for evaluations (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Output directory (default: `runs/exp<N>-<plant>-seed<seed>`, or
    /// `runs/<algorithm>-<plant>-seed<seed>` for another algorithm than `ep`; with
    /// `--plant-config FILE.toml`, `-<FILE>` follows the plant).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write the winning gains: `*.rs` a Rust constants file (pid-nostd), `*.h` a C
    /// header (pid-nostd-ffi, `--scalar f32` only).
    #[arg(long, value_name = "PATH")]
    pub emit: Option<PathBuf>,
    /// Also draw the paper's figures into the output directory: `params.svg`, `ae.svg`,
    /// `step.svg` (embedded in `report.md`).
    #[arg(long)]
    pub plot: bool,
    /// No progress bar and no table on stdout (errors, warnings and notes are still
    /// printed).
    #[arg(long, short)]
    pub quiet: bool,
    /// Make any warning of the verdict an error: exit 1 and no gains file emitted (the
    /// output directory is still written, its `report.md` saying why).
    #[arg(long)]
    pub strict: bool,
    /// Robustness bound: a candidate whose sensitivity peak Ms (docs/margins.md) exceeds
    /// this is infeasible; the verdict warns above it (default 2, the bound unset).
    #[arg(long, value_name = "MS", value_parser = parse_max_ms)]
    pub max_ms: Option<f32>,
}

/// `--max-ms`: a number above 1 (every loop here has Ms >= 1), `inf` for no bound.
pub fn parse_max_ms(text: &str) -> Result<f32, String> {
    match text.parse::<f32>() {
        Ok(v) if v > 1.0 => Ok(v),
        _ => Err(format!(
            "{text:?}: a sensitivity peak bound is a number above 1"
        )),
    }
}

/// Each robot's live AE pair of the winner's re-runs (`ros2 tune --fleet`), in the
/// order given: the robots that ran both routes.
fn robot_lines(
    objective: &dyn Objective,
) -> Vec<(String, crate::genome::Fitness, crate::genome::Fitness)> {
    let test = objective.rerun_robots(&crate::routes::test());
    objective
        .rerun_robots(&crate::routes::train())
        .into_iter()
        .filter_map(|(name, train)| {
            let t = test.iter().find(|(n, _)| *n == name)?.1;
            Some((name, train, t))
        })
        .collect()
}

/// Runs a tuning run and writes its outputs; the exit code (0, or 130 when interrupted).
///
/// # Errors
/// Bad flags (usage), unreadable plant parameters, or an output that cannot be written.
pub fn command(args: &TuneArgs, command_line: &str) -> Result<u8, Failure> {
    command_with(args, command_line, None).map(|(code, _)| code)
}

/// Episodes scored elsewhere than on the plant model: a live robot (`ros2 tune`). The
/// plant model (`--plant`) still sets the controller setup and the reported AE lines,
/// so the gains file stays reproducible by `evaluate` and the firmware.
pub struct External<'a> {
    /// Scores each genome (in order, one episode at a time).
    pub objective: &'a mut (dyn Objective + Send),
    /// The stop flag the caller's Ctrl-C handler sets (a process has one handler).
    pub stop: Arc<AtomicBool>,
}

/// [`command`], optionally on an [`External`] objective; also returns the run's result
/// (`None` if not even one generation was scored).
///
/// # Errors
/// As [`command`].
pub fn command_with(
    args: &TuneArgs,
    command_line: &str,
    external: Option<External<'_>>,
) -> Result<(u8, Option<run::RunResult>), Failure> {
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
    let init = args.init.unwrap_or(algorithm.default_init());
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
    let population = args.population.unwrap_or(preset_population) as usize;
    let mutation = args.mutation.unwrap_or(preset_mutation);
    // Validate every output path before spending any time.
    if let Some(path) = &args.emit {
        let form =
            emit::Form::for_output(path).map_err(|e| Failure::usage(format!("--emit {e}")))?;
        // The C library runs DualPid<f32>: a header cannot hold fixed-point gains.
        if form == emit::Form::C && args.scalar != ScalarKind::F32 {
            return Err(Failure::usage(format!(
                "--emit {}: a C header holds an f32 configuration (pid-nostd-ffi); use --scalar f32, or a .rs file for {}",
                path.display(),
                args.scalar.name()
            )));
        }
    }
    let plant = plants::load(args.plant, args.plant_config.as_deref())?;
    let own_routes = args.routes.as_deref().map(Routes::load).transpose()?;
    if let Some(routes) = &own_routes {
        crate::routes::install(routes.clone());
    }
    let out = args.out.clone().unwrap_or_else(|| {
        let name = if is_ep {
            format!("exp{experiment}")
        } else {
            algorithm.name().to_string()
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
    });
    probe_run_outputs(&out, args.emit.as_deref())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Failure::new(format!("cannot start worker threads: {e}")))?;

    let ep_settings = EpSettings {
        population,
        mutation,
        elitist: args.elitist,
    };
    let mut description = if is_ep {
        format!(
            "ep mutation={} elitist={} carry-over={} scalar={}",
            mutation.name(),
            args.elitist,
            args.carry_over,
            args.scalar.name()
        )
    } else {
        format!(
            "{} carry-over={} scalar={}",
            algorithm.name(),
            args.carry_over,
            args.scalar.name()
        )
    };
    // The paper's run keeps its exact provenance; anything else says what it trained on.
    if !(is_ep && args.objective.is_paper() && budget.is_none()) {
        description.push_str(&format!(" {}", args.objective.describe()));
        if let Some(b) = budget {
            description.push_str(&format!(" budget={b}"));
        }
        // Named only when not uniform, so files from before `--init` stay byte-equal.
        if init != Init::Uniform {
            description.push_str(&format!(" init={}", init.name()));
        }
    }
    let population = if is_ep {
        population
    } else {
        algorithm.batch(&ep_settings)
    };
    let settings = RunSettings {
        experiment,
        generations,
        population,
        algorithm: description,
        seed: args.seed,
        command: command_line.to_string(),
        scalar: args.scalar,
    };
    if !args.quiet {
        let limit = if generations == usize::MAX {
            "unlimited".to_string()
        } else {
            generations.to_string()
        };
        let config = args
            .plant_config
            .as_ref()
            .map_or_else(String::new, |c| format!(" plant-config={}", c.display()));
        // The experiment is one of the paper's EP runs: another algorithm shows it only
        // when it was asked for.
        let experiment = if is_ep || args.experiment.is_some() {
            format!(" experiment={experiment}")
        } else {
            String::new()
        };
        print_stdout(&format!(
            "seed={}{experiment} plant={}{config} {} generations={limit} population={population}\n",
            args.seed,
            args.plant.name(),
            settings.algorithm
        ))?;
    }
    let reporter = ClosedLoop::new(plant, args.scalar);
    let mut own: Box<dyn Objective + Send>;
    // A live run's candidates are scored on a robot: its files cannot be made again.
    let live = external.is_some();
    let (stop, objective): (Arc<AtomicBool>, &mut (dyn Objective + Send)) = match external {
        Some(e) => (e.stop, e.objective),
        None => {
            let stop = Arc::new(AtomicBool::new(false));
            let flag = Arc::clone(&stop);
            // A second handler cannot be installed in the same process (tests); ignore that.
            let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
            own = if args.objective.is_paper() {
                Box::new(Evaluator::new(
                    plant,
                    crate::routes::train(),
                    args.scalar,
                    args.carry_over,
                ))
            } else {
                args.objective.build(&plant, args.scalar)?
            };
            (stop, own.as_mut())
        }
    };
    // --max-ms: the same objective, its channels above the bound made infeasible.
    let mut bounded;
    let objective: &mut (dyn Objective + Send) = match args.max_ms {
        Some(max_ms) if max_ms.is_finite() => {
            bounded = crate::margins::bound::MsBounded::new(objective, &plant, max_ms)
                .map_err(Failure::new)?;
            &mut bounded
        }
        _ => objective,
    };
    let mut optimizer = algorithm
        .build_with(ep_settings, SearchBox::default(), &plant, init)
        .map_err(Failure::new)?;
    let limits = Limits {
        generations,
        evaluations: budget,
    };
    let bar_total = budget.map_or(generations, |b| {
        b.div_ceil(population.max(1)).min(generations)
    });
    let bar = progress_bar(bar_total as u64, args.quiet);
    let started = std::time::Instant::now();
    let result = pool.install(|| {
        run::run_with(
            &settings,
            limits,
            optimizer.as_mut(),
            &mut *objective,
            &reporter,
            &stop,
            &mut |_, generation| {
                bar.inc(1);
                // What the run would emit now, measured as the final table will be (AE
                // on the train route from rest): for the paper's per-channel selection
                // that pairing was never evaluated as such. One episode per generation,
                // and only when the bar is drawn.
                if !bar.is_hidden() {
                    let config = reporter.config_for(&generation.best);
                    let ae = reporter.fitness_from_rest(&config, &crate::routes::train());
                    bar.set_message(format!("linear={:.4} angular={:.4}", ae.linear, ae.angular));
                }
            },
        )
    });
    bar.finish_and_clear();
    let Some(result) = result else {
        return Err(Failure::new(
            "interrupted before the first generation; nothing written",
        ));
    };
    // A live run's winner, on the robot: what the summary, the report and the gains file
    // lead with.
    let mut stopped_live = Vec::new();
    let ae_live = if live && !result.interrupted {
        let mut on_robot = |route: &Route, name: &str| match objective.rerun(&result.config, route)
        {
            Some(Ok(f)) => Ok(Some(f)),
            Some(Err(Rerun::Stopped(why))) => {
                stopped_live.push(format!("the winner on the robot, {name} route: {why}"));
                Ok(None)
            }
            Some(Err(Rerun::Failed(e))) => {
                Err(Failure::new(format!("the winner on the robot: {e}")))
            }
            None => Ok(None),
        };
        let train = on_robot(&crate::routes::train(), "train")?;
        let test = on_robot(&crate::routes::test(), "test")?;
        train.zip(test)
    } else {
        None
    };
    let mut baseline = baseline_command(args.plant, args.plant_config.as_deref(), args.scalar);
    // The baseline the verdict names was measured on the same routes.
    if let Some(path) = &args.routes {
        baseline.push_str(&format!(" --routes {}", path.display()));
    }
    let mut verdict = verdict::judge_with(
        &reporter,
        &result.config,
        &baseline,
        args.max_ms.unwrap_or(verdict::margins::DEFAULT_MAX_MS),
    );
    if let Some(routes) = &own_routes {
        verdict.notes.extend(routes.notes(&plant));
    }
    // A winner the live safety stopped on the robot is not to be flashed, whatever the
    // model says.
    for why in stopped_live {
        verdict.warnings.insert(0, why.clone());
        verdict.do_not_flash.push(why);
    }
    verdict.conclude(&retune_command(&settings.command));
    let refused = args.strict && !verdict.warnings.is_empty();
    // An offline run that ran to its end is written again byte for byte by its command and
    // seed (in report.md): its files are renamed into place unsynced, unless it took a
    // second or more to compute, against milliseconds for the syncs. A live run, an
    // interrupted one (the command line would run it to its end) and a long one are synced.
    let durability = if live || result.interrupted || started.elapsed().as_secs_f64() >= 1.0 {
        Durability::Synced
    } else {
        Durability::Reproducible
    };
    run_files::write_outputs(&out, durability, &settings, &reporter, &result)
        .map_err(Failure::new)?;
    let run = report::Run {
        settings: &settings,
        plant: args.plant.name(),
        plant_config: args.plant_config.as_deref(),
        result: &result,
        verdict: &verdict,
        live: ae_live,
    };
    report::write(&out, durability, &run, &reporter, args.plot).map_err(Failure::new)?;
    // An interrupted run's best is not the run's result: never let it replace a gains file.
    let emit = args
        .emit
        .as_ref()
        .filter(|_| !result.interrupted && !refused);
    if let Some(path) = emit {
        let mut file = run_files::gains_file(&settings, args.plant.name(), &result, &verdict);
        file.ae_live = ae_live;
        // `ros2 tune --fleet`: each robot's AE too (the live lines are the fleet's score).
        file.ae_live_robots = robot_lines(&*objective);
        // Firmware cannot read TOML: a plant from --plant-config rides along as words
        // (`PLANT_PARAMS`), so `evaluate` and the firmware rebuild the very plant.
        if args.plant_config.is_some() {
            file.plant_params = plant.to_words().to_vec();
        }
        // Likewise the routes of the user's own (`ROUTES`), which `evaluate` replays.
        file.routes = own_routes.as_ref().map_or_else(Vec::new, Routes::to_words);
        run_files::write_gains(path, &file).map_err(Failure::new)?;
    }
    if !args.quiet {
        let mut text = ae_live
            .as_ref()
            .map_or_else(String::new, report::live_lines);
        text.push_str(&run_files::summary_markdown(experiment, &result));
        text.push_str(&format!("outputs in {}\n", out.display()));
        match &args.emit {
            Some(path) if result.interrupted => {
                text.push_str(&format!("interrupted: {} not written\n", path.display()));
            }
            Some(path) if refused => {
                text.push_str(&format!("--strict: {} not written\n", path.display()));
            }
            Some(path) => text.push_str(&format!("gains written to {}\n", path.display())),
            None => {}
        }
        print_stdout(&text)?;
    }
    for line in verdict.lines() {
        eprintln!("{line}");
    }
    // The margins and the verdict close stdout, --quiet or not: its last line is the
    // verdict (SPEC §10).
    print_stdout(&format!("{}\n", verdict.robustness.join("\n")))?;
    if refused {
        return Err(Failure::new(format!(
            "--strict: {} warning{} on the result{}",
            verdict.warnings.len(),
            if verdict.warnings.len() == 1 { "" } else { "s" },
            args.emit
                .as_ref()
                .map_or_else(String::new, |p| format!("; {} not written", p.display()))
        )));
    }
    if result.interrupted {
        eprintln!(
            "tuner-host: interrupted after {} generations; the outputs cover those{}",
            result.history.len(),
            args.emit.as_ref().map_or_else(String::new, |p| format!(
                "; --emit skipped ({} not written): an interrupted run's best is not its result",
                p.display()
            ))
        );
        return Ok((130, Some(result)));
    }
    Ok((0, Some(result)))
}

/// The command line a `try:` extends: the run's own, or its general form if unknown.
fn retune_command(command: &str) -> String {
    if command.is_empty() {
        "tuner-host ...".to_string()
    } else {
        command.to_string()
    }
}

/// Checks, before any work, that the run's folder `out` and its gains file `emit` can be
/// written (the gains file may go into the folder the run makes): usage errors naming
/// the option. Shared by `tune` and `ros2 tune`.
pub(crate) fn probe_run_outputs(out: &Path, emit: Option<&Path>) -> Result<(), Failure> {
    output::probe_output_dir(out).map_err(|e| Failure::usage(format!("--out {e}")))?;
    if let Some(path) = emit {
        output::probe_file_of_run(path, out).map_err(|e| Failure::usage(format!("--emit {e}")))?;
    }
    Ok(())
}
