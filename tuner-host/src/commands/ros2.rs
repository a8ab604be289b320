//! `tuner-host ros2 ...` (feature `ros2`, SPEC §8): [`robot`] serves a plant as a ROS 2
//! robot, [`evaluate`] runs a gains file on a live robot, [`tune`] tunes on it. Exit codes:
//! 0 done; 1 a runtime failure (odometry lost, an aborted evaluation, DDS); 2 usage; 130
//! Ctrl-C. Every way out of a live command leaves a zero command as the last one sent.

pub mod evaluate;
pub mod excite;
mod fleet;
pub mod limits;
mod live_objective;
mod options;
pub mod robot;
pub mod tune;

pub use options::{CommandArgs, GraphArgs, LoopArgs, RobotProfile};

use crate::failure::Failure;
use crate::ros2::link::Topics;
use crate::ros2::live::{self, End, Episode};
use std::path::Path;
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
    Robot(robot::RobotArgs),
    /// Run an emitted gains file on the live robot and print its AE.
    Evaluate(evaluate::EvaluateArgs),
    /// Tune the gains on the live robot, one episode per candidate.
    Tune(Box<tune::TuneArgs>),
    /// Run an open-loop step test on the live robot, record it and identify the plant.
    Excite(Box<excite::ExciteArgs>),
}

/// Runs a `ros2` subcommand.
///
/// # Errors
/// As each command.
pub fn command(args: &Ros2Args, command_line: &str) -> Result<u8, Failure> {
    match &args.command {
        Ros2Command::Robot(a) => robot::command(a),
        Ros2Command::Evaluate(a) => evaluate::command(a),
        Ros2Command::Tune(a) => tune::command(a, command_line),
        Ros2Command::Excite(a) => excite::command(a),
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

/// The failure for an episode that ended the run, or `None` if the run can go on.
fn end_failure(end: &End, topics: &Topics) -> Option<Failure> {
    match end {
        End::Completed | End::Aborted(_) => None,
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

/// Writes the episode's bag to `path`, if both exist.
///
/// # Errors
/// The bag cannot be written.
fn write_log(episode: &mut Episode, path: Option<&Path>) -> Result<(), Failure> {
    if let (Some(bag), Some(path)) = (episode.bag.take(), path) {
        bag.bag
            .write(path)
            .map_err(|e| Failure::new(format!("--log {}: {e}", path.display())))?;
    }
    Ok(())
}
