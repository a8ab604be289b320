//! The host side of evopid: tunes the gains of `pid_nostd::DualPid` by Evolutionary
//! Programming (the method of Nyberg's paper) against a `plant_model` preset, running the
//! firmware's own controller code in the loop, and emits them as a Rust constants file.
//!
//! ```text
//! tuner-host --experiment 3 --emit gains.rs
//! tuner-host evaluate --gains gains.rs --route test
//! ```
//!
//! The modules, in the order the data passes through them (route → episode → fitness →
//! search → outputs):
//! - [`genome`]: the six gains of an individual and its per-channel fitness;
//! - [`evaluation`]: plant presets, the closed loop (`DualPid` on `f32` or `I16F16` against
//!   the plant, from rest, in parallel), and the training objectives behind one
//!   [`evaluation::Objective`];
//! - [`search`]: the one driver loop and every algorithm behind one
//!   [`search::Optimizer`] (a new search goes here);
//! - [`run`]: a search, then its winner re-measured on the paper's train and test routes;
//! - [`margins`]: gain, phase and delay margins, Ms, Mt and bandwidth of the exact
//!   discrete loop per channel (and `--max-ms`, tuning under an Ms bound);
//! - [`verdict`]: what a user should doubt in that winner (SPEC §9): warnings and notes;
//! - [`outputs`]: the run's files, the emitted gains file, figures and `report.md`, all
//!   written atomically (a new output file goes here);
//! - [`identify`]: from a robot's log (CSV or ROS 2 bag) to a fitted plant model
//!   (`fopdt`, `sopdt`, `husky`), SPEC §7;
//! - [`commands`]: one file per subcommand, options beside the code (a new subcommand
//!   goes here);
//! - [`cli`]: parsing and dispatch, errors to one line and an exit code;
//! - [`failure`]: the error type and stdout helper, depending on nothing else here;
//! - `ros2` (feature `ros2`): the live loop on a ROS 2 robot over DDS, the robot server,
//!   ROS 2 bags (`tuner-host ros2 ...`, SPEC §8).

pub mod genome;

pub mod evaluation;

pub mod search;

pub mod run;

pub mod margins;

pub mod verdict;

pub mod outputs;

pub mod identify;

pub mod commands;

#[cfg(feature = "ros2")]
pub mod ros2;

pub mod cli;

pub mod failure;
/// Routes of the user's own (`--routes FILE`).
pub mod routes;
