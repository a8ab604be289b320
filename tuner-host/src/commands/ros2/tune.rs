//! `tuner-host ros2 tune`: the tuner's own run (search, outputs, emitted file: the
//! [`crate::commands::tune`] code) with each candidate scored by one live episode on the
//! robot instead of the plant model. The model (`--plant`, default `morse-like`, the
//! reading of a velocity-commanded ROS robot) still sets the controller setup and the AE
//! lines of the gains file, so `evaluate` and the firmware reproduce them; the live AE of
//! the winner is printed beside them.
//!
//! Besides the tuner's files, `--out` gets `episodes.csv` (one row per finished episode:
//! gains, live AE, how it ended, timing) and `--log DIR` one bag per finished episode.

use super::evaluate::timing_line;
use super::fleet::{self, FleetArgs};
use super::limits::{limits_line, AccelLimits};
use super::live_objective::{LiveObjective, Spread, EPISODE_HEADER};
use super::{end_failure, interrupt_flag, GraphArgs, LoopArgs};
use crate::commands::tune::{self as offline, External, DEFAULT_SEED};
use crate::evaluation::objective::{FitnessKind, ObjectiveArgs, RouteSet};
use crate::evaluation::plants::{self, PlantName};
use crate::evaluation::ScalarKind;
use crate::failure::Failure;
use crate::outputs::atomic as output;
use crate::outputs::emit;
use crate::search::ep::Mutation;
use crate::search::warm_start::WarmStart;
use crate::search::{Algorithm, Init};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `ros2 tune`.
#[derive(Debug, clap::Args)]
pub struct TuneArgs {
    /// The search (as `tuner-host --algorithm`).
    #[arg(long, value_enum, default_value_t = Algorithm::EpPlus)]
    pub algorithm: Algorithm,
    /// Episodes to spend (one per candidate): 200 is 20 minutes in real time.
    #[arg(long, value_name = "N", default_value_t = 200,
          value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub budget: u64,
    /// First generation (ep-plus, ga, pso): `uniform`, or `simc`: around the SIMC gains
    /// of `ros2 excite`'s step test on the robot, identified as `fopdt` (60 s, counted as
    /// 10 episodes of the budget; bag and PLANT.toml kept in `--out`; docs/excite.md).
    #[arg(long, value_enum, value_name = "INIT")]
    pub init: Option<Init>,
    /// Number of generations.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub generations: Option<u32>,
    /// Individuals per generation (`--algorithm ep`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub population: Option<u32>,
    /// Mutation operator (`--algorithm ep`).
    #[arg(long, value_enum)]
    pub mutation: Option<Mutation>,
    /// Keep the parent in each generation (`--algorithm ep`).
    #[arg(long)]
    pub elitist: bool,
    /// The plant model behind the robot: the controller setup and the gains file's AE
    /// lines come from it.
    #[arg(long, value_enum, default_value_t = PlantName::MorseLike)]
    pub plant: PlantName,
    /// The model's parameters and `[controller]` section (a PLANT.toml, e.g. from
    /// `identify`): the command form and limits the robot is driven with.
    #[arg(long, value_name = "FILE.toml")]
    pub plant_config: Option<PathBuf>,
    /// TOML file with a `train` and a `test` route of your own (docs/routes.md): the
    /// robot is driven along these instead of the paper's.
    #[arg(long, value_name = "FILE.toml")]
    pub routes: Option<PathBuf>,
    /// Seed of every random choice of the run.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Number type of the controller in the loop (and in the emitted file).
    #[arg(long, value_enum, default_value_t = ScalarKind::F32)]
    pub scalar: ScalarKind,
    /// Output directory (default: `runs/ros2-<algorithm>-seed<seed>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write the winning gains: `*.rs` a Rust constants file (pid-nostd), `*.h` a C
    /// header (pid-nostd-ffi, `--scalar f32` only).
    #[arg(long, value_name = "PATH")]
    pub emit: Option<PathBuf>,
    /// Also draw the tuner's figures into the output directory.
    #[arg(long)]
    pub plot: bool,
    /// Record every finished episode as `DIR/episode-NNNN.mcap` (several robots:
    /// `DIR/<robot>/episode-NNNN.mcap`).
    #[arg(long, value_name = "DIR")]
    pub log: Option<PathBuf>,
    /// No progress bar and no tables on stdout.
    #[arg(long, short)]
    pub quiet: bool,
    /// Make any warning of the verdict on the winner an error (exit 1, no gains file).
    #[arg(long)]
    pub strict: bool,
    /// Robustness bound on the model (`--plant`, `--plant-config`), as `tune --max-ms`:
    /// a candidate whose sensitivity peak Ms on the model exceeds this is infeasible
    /// (it still runs on the robot); the verdict warns above it (default 2).
    #[arg(long, value_name = "MS", value_parser = offline::parse_max_ms)]
    pub max_ms: Option<f32>,
    /// Several robots (`--namespace` more than once): how candidates are spread.
    #[command(flatten)]
    pub fleet: FleetArgs,
    /// Where the robot is.
    #[command(flatten)]
    pub graph: GraphArgs,
    /// How to drive it.
    #[command(flatten)]
    pub drive: LoopArgs,
}

/// Runs `ros2 tune`: options, the robots, the search on them, the outputs.
///
/// # Errors
/// Bad options, DDS failed, the odometry stopped (exit 1), Ctrl-C (exit 130), or an output
/// cannot be written.
pub fn command(args: &TuneArgs, command_line: &str) -> Result<u8, Failure> {
    let robots = args.graph.fleet_topics(&args.fleet.robots.robots)?;
    args.fleet.validate()?;
    // The model behind the robot: its [controller] section's command form and limits
    // drive the robot (within the command line's).
    let plant = plants::load(args.plant, args.plant_config.as_deref())?;
    let (settings, sources) = args.drive.settings(
        args.graph.robot,
        AccelLimits::of_setup(&plant.controller_setup()),
    )?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs").join(format!("ros2-{}-seed{}", args.algorithm.name(), args.seed))
    });
    // A bad gains file name is refused before a folder is made or the robot moves (the
    // tuning run checks it again, with the rest of its options).
    if let Some(path) = &args.emit {
        emit::Form::for_output(path).map_err(|e| Failure::usage(format!("--emit {e}")))?;
    }
    offline::probe_run_outputs(&out, args.emit.as_deref())?;
    if let Some(dir) = &args.log {
        output::probe_output_dir(dir).map_err(|e| Failure::usage(format!("--log {e}")))?;
    }
    eprintln!("{}", limits_line(&settings, sources));
    let stop = interrupt_flag();
    let spread = match (args.fleet.fleet, args.fleet.deterministic) {
        (Some(score), _) => Spread::Every(score),
        (None, true) => Spread::RoundRobin,
        (None, false) => Spread::Free,
    };
    let warm_start = super::excite::init_for_tune(
        args.init,
        args.algorithm,
        &robots,
        settings,
        args.seed,
        &out,
        args.budget,
        &stop,
    )?;
    let fleet = fleet::connect(
        robots,
        settings,
        plant.controller_setup(),
        args.scalar,
        args.fleet.max_robot_failures,
        &stop,
    )?;
    let live = LiveObjective::new(fleet, spread, plant, args.log.clone(), stop);
    run_and_write(
        args,
        command_line,
        live,
        warm_start,
        &out,
        settings.lockstep,
    )
}

/// The offline tuner's options for the live run (`tuner-host`'s own run, its objective
/// the robots').
fn offline_args(args: &TuneArgs, out: &Path) -> offline::TuneArgs {
    offline::TuneArgs {
        experiment: None,
        algorithm: args.algorithm,
        budget: Some(args.budget),
        // Uniform, as offline, unless `--init simc` (then around the robot's warm start).
        init: args.init,
        objective: ObjectiveArgs {
            fitness: FitnessKind::Ae,
            robust: 0,
            robust_worst: false,
            route_set: RouteSet::Train,
        },
        generations: args.generations,
        population: args.population,
        mutation: args.mutation,
        plant: args.plant,
        plant_config: args.plant_config.clone(),
        routes: args.routes.clone(),
        seed: args.seed,
        elitist: args.elitist,
        carry_over: false,
        scalar: args.scalar,
        threads: Some(1),
        out: Some(out.to_path_buf()),
        emit: args.emit.clone(),
        plot: args.plot,
        quiet: args.quiet,
        strict: args.strict,
        // The bound is on the model's margins (--plant, --plant-config), as for `tune`.
        max_ms: args.max_ms,
    }
}

/// The search on the robots, then its outputs: `episodes.csv` whatever happened, the
/// tuner's files if the run finished, and the speed lines.
///
/// # Errors
/// As [`command`], from the connected robots on.
fn run_and_write(
    args: &TuneArgs,
    command_line: &str,
    mut live: LiveObjective,
    warm_start: Option<WarmStart>,
    out: &Path,
    lockstep: bool,
) -> Result<u8, Failure> {
    let tune_args = offline_args(args, out);
    let started = Instant::now();
    let stop = live.stop.clone();
    let outcome = offline::command_with(
        &tune_args,
        command_line,
        Some(External {
            objective: &mut live,
            stop,
            warm_start,
        }),
    );
    let wall_s = started.elapsed().as_secs_f64();
    // Every robot stops: its thread sends zero when the fleet closes its queue.
    let LiveObjective {
        fleet,
        rows,
        fatal,
        log_error,
        timing,
        ..
    } = live;
    drop(fleet);
    // Whatever happened, the finished episodes are on disk.
    if !rows.is_empty() {
        output::create_dir(out).map_err(Failure::new)?;
        output::write_csv(
            &out.join("episodes.csv"),
            output::Durability::Synced,
            &EPISODE_HEADER,
            &rows,
        )
        .map_err(Failure::new)?;
    }
    if let Some(e) = log_error {
        return Err(e);
    }
    if let Some(f) = fatal.as_ref().and_then(|(end, t)| end_failure(end, t)) {
        return Err(f);
    }
    let (code, result) = outcome?;
    let episodes = rows.len();
    if let (Some(_), false) = (result, args.quiet) {
        let mut text = String::new();
        text.push_str(&format!(
            "episodes={episodes} wall_s={wall_s:.1} episodes_per_s={:.2}\n",
            episodes as f64 / wall_s.max(1e-9)
        ));
        text.push_str(&timing_line(&timing.summary(), lockstep));
        // On stderr: the verdict line stays the last line of stdout, as for `tune`.
        eprint!("{text}");
    }
    Ok(code)
}
