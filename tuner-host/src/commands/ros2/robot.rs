//! `tuner-host ros2 robot`: a plant-model preset served as a ROS 2 robot until Ctrl-C.

use super::{interrupt_flag, GraphArgs};
use crate::evaluation::plants::{self, PlantName};
use crate::failure::Failure;
use crate::ros2::robot::{self as server, RobotSettings};
use std::path::PathBuf;
use std::sync::atomic::Ordering;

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

/// Runs `ros2 robot` until Ctrl-C (exit 130).
///
/// # Errors
/// Bad options, or DDS failed.
pub fn command(args: &RobotArgs) -> Result<u8, Failure> {
    let topics = args.graph.topics()?;
    let plant = plants::load(args.plant, args.plant_config.as_deref())?;
    let stop = interrupt_flag();
    eprintln!(
        "robot: plant={} domain={} commands={} ({:?}) odometry={} {}",
        args.plant.name(),
        topics.domain_id,
        topics.cmd,
        topics.cmd_type,
        topics.odom,
        if args.lockstep {
            "lockstep (/clock)"
        } else {
            "50 Hz"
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
