//! `tuner-host ros2 ...` (feature `ros2`, SPEC §8): the tuner on a live ROS 2 robot or
//! simulator, over DDS in pure Rust (`ros2-client` on RustDDS; no ROS installation).
//!
//! ```text
//! tuner-host ros2 robot --plant morse-like [--lockstep]          # a plant as a ROS robot
//! tuner-host ros2 evaluate --gains gains.rs --route test --log run.mcap
//! tuner-host ros2 tune --algorithm ep-plus --budget 200 --emit gains.rs --log logs/
//! ```
//!
//! - [`msg`]: the message types as serde structs in `.msg` field order;
//! - [`link`]: the participant, the topics and their QoS, the command writer;
//! - [`wait`]: waiting for a sample with a deadline and a stop flag;
//! - [`safety`]: the command's limits, the abort rule, rest;
//! - [`abort`], [`distance`]: every rule that aborts an episode, and why it did;
//! - [`live`]: the odometry-paced loop, the robot seen as a `Plant`, and the open-loop run;
//! - [`excitation`]: the step sequence `ros2 excite` runs open loop;
//! - [`timing`]: latency and period jitter per episode;
//! - [`bag`]: episodes recorded as ROS 2 bags (MCAP) that `identify` reads;
//! - [`fleet`]: several robots in one run, a thread each;
//! - [`robot`]: `ros2 robot`, a plant-model preset served as a ROS 2 robot.
//!
//! The command line (options, exit codes) is `crate::commands::ros2`.

pub mod abort;
pub mod bag;
pub mod distance;
pub mod excitation;
pub mod fleet;
pub mod link;
pub mod live;
pub mod msg;
pub mod robot;
pub mod safety;
pub mod timing;
pub mod wait;
