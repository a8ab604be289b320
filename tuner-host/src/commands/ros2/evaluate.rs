//! `tuner-host ros2 evaluate`: an emitted gains file on the live robot, printed as
//! `tuner-host evaluate` prints it, then the loop's timing.

use super::limits::{limits_line, AccelLimits};
use super::{end_failure, fleet, interrupt_flag, write_log, GraphArgs, LoopArgs};
use crate::commands::evaluate::{report_text, RouteName};
use crate::evaluation::ScalarKind;
use crate::failure::{print_stdout, Failure};
use crate::outputs::atomic as output;
use crate::outputs::{emit, run_files};
use crate::ros2::live::{End, Robot};
use crate::ros2::timing::TimingSummary;
use std::path::PathBuf;

/// Options of `ros2 evaluate`.
#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// A gains file written by `tuner-host --emit`.
    #[arg(long, value_name = "FILE")]
    pub gains: PathBuf,
    /// Route to run.
    #[arg(long, value_enum, default_value_t = RouteName::Train)]
    pub route: RouteName,
    /// Record the episode (commands and odometry) as a ROS 2 bag (MCAP) for `identify`.
    #[arg(long, value_name = "OUT.mcap")]
    pub log: Option<PathBuf>,
    /// Also write the step response as CSV (the columns of `evaluate --csv`).
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Number type of the controller (default: the file's).
    #[arg(long, value_enum)]
    pub scalar: Option<ScalarKind>,
    /// Several robots as one list (instead of `--namespace` given once per robot).
    #[command(flatten)]
    pub robots: fleet::RobotsArg,
    /// With several `--namespace`s: robot faults after which a robot is dropped.
    #[arg(long, value_name = "N", default_value_t = 3,
          value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub max_robot_failures: u32,
    /// Where the robot is.
    #[command(flatten)]
    pub graph: GraphArgs,
    /// How to drive it.
    #[command(flatten)]
    pub drive: LoopArgs,
}

/// The timing line of the summary (jitter only in real time: a lockstep robot has no
/// period to keep).
pub fn timing_line(t: &TimingSummary, lockstep: bool) -> String {
    if lockstep {
        format!("timing: latency {} period {}\n", t.latency, t.period)
    } else {
        format!(
            "timing: latency {} period {} jitter {}\n",
            t.latency, t.period, t.jitter
        )
    }
}

/// Runs `ros2 evaluate`: options and gains file, then one robot or several.
///
/// # Errors
/// Bad options or gains file, DDS failed, the odometry stopped, the episode was aborted
/// or interrupted, or an output cannot be written.
pub fn command(args: &EvaluateArgs) -> Result<u8, Failure> {
    let mut robots = args.graph.fleet_topics(&args.robots.robots)?;
    if robots.len() > 1 {
        for (flag, given) in [("--log", args.log.is_some()), ("--csv", args.csv.is_some())] {
            if given {
                return Err(Failure::usage(format!(
                    "{flag} with several --namespace: record one robot at a time"
                )));
            }
        }
    }
    let gains =
        |e: &dyn std::fmt::Display| Failure::new(format!("--gains {}: {e}", args.gains.display()));
    let text = std::fs::read_to_string(&args.gains).map_err(|e| gains(&e))?;
    let file = emit::parse(&text).map_err(|e| gains(&e))?;
    // The plant the gains were tuned on: its [controller] section's command form and
    // limits drive the robot (within the command line's).
    let setup = file
        .tuned_plant()
        .map_err(|e| gains(&e))?
        .controller_setup();
    let (settings, sources) = args
        .drive
        .settings(args.graph.robot, AccelLimits::of_setup(&setup))?;
    for (flag, path) in [("--log", &args.log), ("--csv", &args.csv)] {
        if let Some(p) = path {
            output::probe_writable_file(p).map_err(|e| Failure::usage(format!("{flag} {e}")))?;
        }
    }
    let scalar = args.scalar.unwrap_or(file.scalar);
    eprintln!("{}", limits_line(&settings, sources));
    let stop = interrupt_flag();
    // The file's own routes, if it has them, are what `--route train|test` names.
    crate::routes::install(file.tuned_routes().map_err(|e| gains(&e))?);
    if robots.len() > 1 {
        let max = args.max_robot_failures;
        let mut fleet = fleet::connect(robots, settings, setup, scalar, max, &stop)?;
        return fleet::evaluate_many(&mut fleet, &file.config, args.route);
    }
    let Some((_, topics)) = robots.pop() else {
        return Err(Failure::usage("no robot given"));
    };
    let robot = Robot::connect_ready(&topics, settings, setup, &stop)
        .map_err(|why| fleet::not_ready(&why, &topics))?;
    on_one_robot(args, robot, &file.config, scalar, settings.lockstep, &stop)
}

/// The gains on one robot: the episode, its log and step response, the report.
///
/// # Errors
/// As [`command`], from the connected robot on.
fn on_one_robot(
    args: &EvaluateArgs,
    mut robot: Robot,
    config: &pid_nostd::DualPidConfig<f32>,
    scalar: ScalarKind,
    lockstep: bool,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<u8, Failure> {
    eprintln!("{}", robot.limits_line());
    let route = args.route.route();
    let mut samples = Vec::with_capacity(route.len());
    let mut episode = robot
        .episode(
            scalar,
            config,
            &route,
            args.log.is_some(),
            stop,
            &mut |s: &plant_model::Sample| samples.push(*s),
        )
        .map_err(|e| {
            Failure::new(format!(
                "--gains {}: invalid CONFIG: {e:?}",
                args.gains.display()
            ))
        })?;
    if let Some(f) = end_failure(&episode.end, robot.topics()) {
        return Err(f);
    }
    // The episode finished (completed or aborted): its log and step response are written.
    write_log(&mut episode, args.log.as_deref())?;
    if let Some(path) = &args.csv {
        run_files::write_step_csv(path, output::Durability::Synced, &samples)
            .map_err(Failure::new)?;
    }
    if let End::Aborted(why) = &episode.end {
        return Err(Failure::new(format!("aborted: {why}; stopped the robot")));
    }
    let Some(report) = &episode.report else {
        return Err(Failure::new("the episode did not run"));
    };
    let mut out = report_text(args.route, report);
    out.push_str(&timing_line(&episode.timing.summary(), lockstep));
    if episode.limited > 0 {
        eprintln!(
            "note: {} commands were held to the velocity or acceleration limits",
            episode.limited
        );
    }
    print_stdout(&out)?;
    Ok(0)
}
