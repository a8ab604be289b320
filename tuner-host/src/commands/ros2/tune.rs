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
use super::limits::{limits_line, AccelLimits};
use super::{end_failure, interrupt_flag, GraphArgs, LoopArgs};
use crate::commands::tune::{self as offline, External, DEFAULT_SEED};
use crate::evaluation::fitness::{config_for, fitness_of, Rerun, UNFIT};
use crate::evaluation::objective::{FitnessKind, ObjectiveArgs, RouteSet};
use crate::evaluation::plants::{self, PlantName};
use crate::evaluation::{Objective, ScalarKind};
use crate::failure::Failure;
use crate::genome::{Channel, Fitness, Genome};
use crate::outputs::atomic as output;
use crate::outputs::emit;
use crate::ros2::abort::Abort;
use crate::ros2::live::{End, Robot};
use crate::ros2::timing::Timing;
use crate::search::ep::Mutation;
use crate::search::Algorithm;
use plant_model::{AnyPlant, Route};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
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
    /// Record every finished episode as `DIR/episode-NNNN.mcap`.
    #[arg(long, value_name = "DIR")]
    pub log: Option<PathBuf>,
    /// No progress bar and no tables on stdout.
    #[arg(long, short)]
    pub quiet: bool,
    /// Make any warning of the verdict on the winner an error (exit 1, no gains file).
    #[arg(long)]
    pub strict: bool,
    /// Where the robot is.
    #[command(flatten)]
    pub graph: GraphArgs,
    /// How to drive it.
    #[command(flatten)]
    pub drive: LoopArgs,
}

/// Columns of `episodes.csv`.
const EPISODE_HEADER: [&str; 17] = [
    "episode",
    "generation",
    "kp_linear",
    "ki_linear",
    "kd_linear",
    "kp_angular",
    "ki_angular",
    "kd_angular",
    "ae_linear",
    "ae_angular",
    "end",
    "limited",
    "latency_median_ms",
    "latency_max_ms",
    "period_median_ms",
    "period_max_ms",
    "jitter_max_ms",
];

/// Candidates scored by live episodes, one at a time.
struct LiveObjective {
    robot: Robot,
    plant: AnyPlant,
    scalar: ScalarKind,
    log_dir: Option<PathBuf>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// Rows of `episodes.csv`.
    rows: Vec<Vec<String>>,
    generation: usize,
    /// What ended the run, if an episode did.
    fatal: Option<End>,
    /// A bag that could not be written.
    log_error: Option<Failure>,
    complete: bool,
    timing: Timing,
}

const UNFIT_PAIR: Fitness = Fitness {
    linear: UNFIT,
    angular: UNFIT,
};

impl LiveObjective {
    fn one(&mut self, genome: &Genome) -> Fitness {
        if self.fatal.is_some() {
            self.complete = false;
            return UNFIT_PAIR;
        }
        let config = config_for(&self.plant, genome);
        let record = self.log_dir.is_some();
        let Ok(mut episode) = self.robot.episode(
            self.scalar,
            &config,
            &crate::routes::train(),
            record,
            &self.stop,
            &mut (),
        ) else {
            // A configuration the controller refuses never reaches the robot.
            return UNFIT_PAIR;
        };
        if episode.end.is_fatal() {
            self.fatal = Some(episode.end.clone());
            self.stop.store(true, Ordering::SeqCst);
            self.complete = false;
            return UNFIT_PAIR;
        }
        let number = self.rows.len() + 1;
        if let (Some(dir), Some(bag)) = (&self.log_dir, episode.bag.take()) {
            let path = dir.join(format!("episode-{number:04}.mcap"));
            // The folder is made with the first bag, so a run refused before its first
            // episode leaves none.
            let written = match output::create_dir(dir) {
                Err(e) => Err((format!("--log {e}"), e.to_string())),
                Ok(()) => bag
                    .bag
                    .write(&path)
                    .map_err(|e| (format!("--log {}: {e}", path.display()), e.0)),
            };
            if let Err((message, why)) = written {
                self.log_error = Some(Failure::new(message));
                self.fatal = Some(End::Failed(why));
                self.stop.store(true, Ordering::SeqCst);
            }
        }
        if let End::Aborted(why @ Abort::Distance { .. }) = &episode.end {
            // A stop the person at the robot should hear about at once (see
            // docs/live-safety.md): the robot is now away from its start.
            eprintln!("stopped: episode {number}: {why}; zero command sent, scored unfit");
        }
        let fitness = match (&episode.end, &episode.report) {
            (End::Completed, Some(report)) => fitness_of(report),
            _ => UNFIT_PAIR,
        };
        let t = episode.timing.summary();
        self.timing.extend(&episode.timing);
        let mut row = vec![number.to_string(), self.generation.to_string()];
        for channel in [Channel::Linear, Channel::Angular] {
            let g = genome.gains(channel);
            row.extend([g.kp, g.ki, g.kd].map(|v| format!("{v:?}")));
        }
        row.push(format!("{:?}", fitness.linear));
        row.push(format!("{:?}", fitness.angular));
        row.push(
            match episode.end {
                End::Aborted(_) => "aborted",
                _ => "completed",
            }
            .into(),
        );
        row.push(episode.limited.to_string());
        for v in [
            t.latency.median_ms,
            t.latency.max_ms,
            t.period.median_ms,
            t.period.max_ms,
            t.jitter.max_ms,
        ] {
            row.push(format!("{v:.3}"));
        }
        self.rows.push(row);
        fitness
    }
}

impl Objective for LiveObjective {
    fn evaluate(&mut self, batch: &[Genome]) -> Vec<Fitness> {
        self.complete = true;
        let fitness = batch.iter().map(|g| self.one(g)).collect();
        self.generation += 1;
        fitness
    }

    fn complete(&self) -> bool {
        self.complete
    }

    /// The winner on the robot, from rest: what the summary, report and gains file lead
    /// with (the model's figures follow).
    fn rerun(
        &mut self,
        config: &pid_nostd::DualPidConfig<f32>,
        route: &Route,
    ) -> Option<Result<Fitness, Rerun>> {
        let ep = match self
            .robot
            .episode(self.scalar, config, route, false, &self.stop, &mut ())
        {
            Ok(ep) => ep,
            Err(e) => return Some(Err(Rerun::Failed(format!("invalid configuration: {e:?}")))),
        };
        Some(match (&ep.end, &ep.report) {
            (End::Completed, Some(report)) => Ok(fitness_of(report)),
            (End::Aborted(why), _) => Err(Rerun::Stopped(format!(
                "aborted by the live safety ({why})"
            ))),
            (end, _) => Err(Rerun::Failed(format!(
                "the episode did not finish: {end:?}"
            ))),
        })
    }
}

/// Runs `ros2 tune`.
///
/// # Errors
/// Bad options, DDS failed, the odometry stopped (exit 1), Ctrl-C (exit 130), or an output
/// cannot be written.
pub fn command(args: &TuneArgs, command_line: &str) -> Result<u8, Failure> {
    let topics = args.graph.topics()?;
    // The plant's [controller] limits join here once `--plant-config` carries the section.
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
    let mut robot = Robot::connect(topics, settings).map_err(Failure::new)?;
    robot.set_controller(plant.controller_setup());
    eprintln!("{}", robot.limits_line());
    let mut live = LiveObjective {
        robot,
        plant,
        scalar: args.scalar,
        log_dir: args.log.clone(),
        stop: stop.clone(),
        rows: Vec::new(),
        generation: 0,
        fatal: None,
        log_error: None,
        complete: true,
        timing: Timing::default(),
    };
    let tune_args = offline::TuneArgs {
        experiment: None,
        algorithm: args.algorithm,
        budget: Some(args.budget),
        // The live robot's search starts as the offline default does (uniform).
        init: None,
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
        out: Some(out.clone()),
        emit: args.emit.clone(),
        plot: args.plot,
        quiet: args.quiet,
        strict: args.strict,
        // `ros2 tune --max-ms` is not wired yet: no bound (the verdict's default Ms 2).
        max_ms: None,
    };
    let started = Instant::now();
    let outcome = offline::command_with(
        &tune_args,
        command_line,
        Some(External {
            objective: &mut live,
            stop: stop.clone(),
        }),
    );
    let wall_s = started.elapsed().as_secs_f64();
    live.robot.stop();
    // Whatever happened, the finished episodes are on disk.
    if !live.rows.is_empty() {
        output::create_dir(&out).map_err(Failure::new)?;
        output::write_csv(
            &out.join("episodes.csv"),
            output::Durability::Synced,
            &EPISODE_HEADER,
            &live.rows,
        )
        .map_err(Failure::new)?;
    }
    if let Some(e) = live.log_error.take() {
        return Err(e);
    }
    if let Some(f) = live
        .fatal
        .as_ref()
        .and_then(|end| end_failure(end, &live.robot))
    {
        return Err(f);
    }
    let (code, result) = outcome?;
    let episodes = live.rows.len();
    if let (Some(_), false) = (result, args.quiet) {
        let mut text = String::new();
        text.push_str(&format!(
            "episodes={episodes} wall_s={wall_s:.1} episodes_per_s={:.2}\n",
            episodes as f64 / wall_s.max(1e-9)
        ));
        text.push_str(&timing_line(&live.timing.summary(), settings.lockstep));
        // On stderr: the verdict line stays the last line of stdout, as for `tune`.
        eprint!("{text}");
    }
    Ok(code)
}
