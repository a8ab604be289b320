//! The `ros2` subcommands: `robot`, `evaluate` and `tune`, their options and exit codes
//! (0 done; 1 runtime failure, odometry timeout or aborted evaluation; 2 usage; 130
//! Ctrl-C).

mod options;

pub use options::{GraphArgs, LoopArgs, RobotProfile};

use crate::commands::evaluate::RouteName;
use crate::evaluation::plants::{self, PlantName};
use crate::evaluation::ScalarKind;
use crate::failure::{print_stdout, Failure};
use crate::outputs::atomic as output;
use crate::outputs::emit;
use crate::ros2::live::{self, End, Episode, Robot};
use crate::ros2::robot::{self as server, RobotSettings};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// `tuner-host ros2 ...`.
#[derive(Debug, clap::Args)]
pub struct Ros2Args {
    /// What to do on the ROS graph.
    #[command(subcommand)]
    pub command: Ros2Command,
}

/// The `ros2` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Ros2Command {
    /// Serve a plant-model preset as a ROS 2 robot (commands in, odometry out at 50 Hz).
    Robot(RobotArgs),
    /// Run an emitted gains file on the live robot and print its AE.
    Evaluate(EvaluateArgs),
}

/// Options of `ros2 robot`.
#[derive(Debug, clap::Args)]
pub struct RobotArgs {
    /// Plant model preset.
    #[arg(long, value_enum, default_value_t = PlantName::MorseLike)]
    pub plant: PlantName,
    /// TOML file with the preset's parameters.
    #[arg(long, value_name = "FILE.toml")]
    pub plant_config: Option<PathBuf>,
    /// Advance one period per command and publish `/clock` (faster than real time).
    #[arg(long)]
    pub lockstep: bool,
    /// Where to serve.
    #[command(flatten)]
    pub graph: GraphArgs,
}

/// Options of `ros2 evaluate`.
#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// A gains file written by `tuner-host --emit`.
    #[arg(long, value_name = "FILE")]
    pub gains: PathBuf,
    /// Route to run.
    #[arg(long, value_enum, default_value_t = RouteName::Train)]
    pub route: RouteName,
    /// Record the episode (commands and odometry) as a ROS 2 bag.
    #[arg(long, value_name = "OUT.mcap")]
    pub log: Option<PathBuf>,
    /// Also write the step response as CSV (the columns of `evaluate --csv`).
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Number type of the controller (default: the file's).
    #[arg(long, value_enum)]
    pub scalar: Option<ScalarKind>,
    /// Where the robot is.
    #[command(flatten)]
    pub graph: GraphArgs,
    /// How to drive it.
    #[command(flatten)]
    pub drive: LoopArgs,
}

/// Runs a `ros2` subcommand.
///
/// # Errors
/// As each command.
pub fn command(args: &Ros2Args, command_line: &str) -> Result<u8, Failure> {
    let _ = command_line;
    match &args.command {
        Ros2Command::Robot(a) => robot(a),
        Ros2Command::Evaluate(a) => evaluate(a),
    }
}

/// A stop flag set by Ctrl-C.
fn interrupt_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    // A second handler cannot be installed in the same process (tests); ignore that.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    stop
}

/// `ros2 robot`.
///
/// # Errors
/// Bad options, or DDS failed.
pub fn robot(args: &RobotArgs) -> Result<u8, Failure> {
    let topics = args.graph.topics()?;
    let plant = plants::load(args.plant, args.plant_config.as_deref())?;
    let stop = interrupt_flag();
    eprintln!(
        "robot: plant={} domain={} commands={} ({:?}) odometry={}{}",
        args.plant.name(),
        topics.domain_id,
        topics.cmd,
        topics.cmd_type,
        topics.odom,
        if args.lockstep {
            " lockstep (/clock)"
        } else {
            " 50 Hz"
        }
    );
    server::serve(
        &topics,
        RobotSettings {
            lockstep: args.lockstep,
            plant,
        },
        &stop,
    )
    .map_err(Failure::new)?;
    Ok(if stop.load(Ordering::SeqCst) { 130 } else { 0 })
}

/// The failure for an episode that could not finish, or `None` if it did.
pub fn end_failure(end: &End, robot: &Robot) -> Option<Failure> {
    let topics = robot.topics();
    match end {
        End::Completed | End::Aborted => None,
        End::Timeout => Some(Failure::new(format!(
            "no odometry on {} for {} s: stopped the robot (zero command on {})",
            topics.odom,
            live::ODOMETRY_TIMEOUT.as_secs_f32(),
            topics.cmd
        ))),
        End::NotHeard => Some(Failure::new(format!(
            "odometry on {} but no subscriber of {} within {} s: is the command topic right?",
            topics.odom,
            topics.cmd,
            live::DISCOVERY_TIMEOUT.as_secs()
        ))),
        End::Interrupted => Some(Failure {
            message: format!(
                "interrupted: stopped the robot (zero command on {})",
                topics.cmd
            ),
            code: 130,
        }),
        End::Failed(e) => Some(Failure::new(format!("{e}: stopped the robot"))),
    }
}

/// `ros2 evaluate`.
///
/// # Errors
/// Bad options or gains file, DDS failed, the odometry stopped, the episode was aborted
/// or interrupted.
pub fn evaluate(args: &EvaluateArgs) -> Result<u8, Failure> {
    let topics = args.graph.topics()?;
    let settings = args.drive.settings()?;
    let text = std::fs::read_to_string(&args.gains)
        .map_err(|e| Failure::new(format!("--gains {}: {e}", args.gains.display())))?;
    let file = emit::parse(&text)
        .map_err(|e| Failure::new(format!("--gains {}: {e}", args.gains.display())))?;
    if let Some(path) = &args.log {
        output::check_writable_file(path).map_err(|e| Failure::usage(format!("--log {e}")))?;
    }
    if let Some(path) = &args.csv {
        output::check_writable_file(path).map_err(|e| Failure::usage(format!("--csv {e}")))?;
    }
    let scalar = args.scalar.unwrap_or(file.scalar);
    let stop = interrupt_flag();
    let mut robot = Robot::connect(topics, settings).map_err(Failure::new)?;
    let route = args.route.route();
    let mut samples = Vec::with_capacity(route.len());
    let mut episode = robot
        .episode(
            scalar,
            &file.config,
            &route,
            args.log.is_some(),
            &stop,
            &mut |s: &plant_model::Sample| samples.push(*s),
        )
        .map_err(|e| {
            Failure::new(format!(
                "--gains {}: invalid CONFIG: {e:?}",
                args.gains.display()
            ))
        })?;
    if let Some(f) = end_failure(&episode.end, &robot) {
        return Err(f);
    }
    write_log(&mut episode, args.log.as_deref())?;
    if let Some(path) = &args.csv {
        crate::outputs::run_files::write_step_csv(path, &samples).map_err(Failure::new)?;
    }
    if episode.end == End::Aborted {
        return Err(Failure::new(format!(
            "aborted: the error stayed above --abort-error {} for 1 s; stopped the robot",
            args.drive.abort_error
        )));
    }
    let Some(report) = &episode.report else {
        return Err(Failure::new("the episode did not run"));
    };
    let fit = crate::evaluation::fitness::fitness_of(report);
    let t = episode.timing.summary();
    let mut out = format!(
        "route={} ae_linear={:?} ae_angular={:?}\n",
        args.route.name(),
        fit.linear,
        fit.angular
    );
    out.push_str(&format!(
        "timing: latency {} period {} jitter {}\n",
        t.latency, t.period, t.jitter
    ));
    if episode.limited > 0 {
        eprintln!(
            "note: {} commands were held to the velocity or acceleration limits",
            episode.limited
        );
    }
    print_stdout(&out)?;
    Ok(0)
}

/// Writes the episode's bag to `path`, if both exist.
///
/// # Errors
/// The bag cannot be written.
pub fn write_log(episode: &mut Episode, path: Option<&std::path::Path>) -> Result<(), Failure> {
    if let (Some(bag), Some(path)) = (episode.bag.take(), path) {
        bag.bag
            .write(path)
            .map_err(|e| Failure::new(format!("--log {}: {e}", path.display())))?;
    }
    Ok(())
}
