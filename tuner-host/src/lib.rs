//! The host side of evopid: tunes the gains of `pid_nostd::DualPid` by Evolutionary
//! Programming (the method of Nyberg's paper) against a `plant_model` preset, running the
//! firmware's own controller code in the loop, and emits them as a Rust constants file.
//!
//! ```text
//! tuner-host --experiment 3 --emit gains.rs
//! tuner-host evaluate --gains gains.rs --route test
//! ```
//!
//! The pieces, in the order a run uses them:
//! - [`genome`]: the six gains of an individual and its per-channel fitness;
//! - [`optimizer`]: the ask/tell interface and the seeded RNG every search shares;
//! - [`search`]: the one driver loop, the evaluation [`search::Objective`], the exact
//!   evaluation budget, and the log-scaled [`search::SearchBox`] of the box-based searches;
//! - [`ep`]: the paper's EP (mutations 1 and 2, per-channel selection, stop rule);
//! - [`ga`], [`pso`], [`random`]: the paper's comparators and the honest floor;
//! - [`classical`]: relay + Ziegler–Nichols and step test + SIMC, from plant experiments;
//! - [`ep_plus`]: the project's EP (log-space, self-adaptive, (μ+λ), restarts);
//! - [`algorithm`]: `--algorithm`, building any of them behind one interface;
//! - [`objective`]: `--fitness`, `--robust K`, `--route-set dynamic:N`;
//! - [`compare`]: `tuner-host compare`, every algorithm at the same budget;
//! - [`fitness`]: the closed loop — `DualPid` (f32 or I16F16) against the plant — in
//!   parallel, deterministic for any thread count;
//! - [`run`]: the driver and the CSV / markdown files of a run;
//! - [`emit`]: the generated gains file and its strict reader;
//! - [`output`]: atomic file writing;
//! - [`plot`], [`report`]: `--plot`'s SVG figures and the run's `report.md`;
//! - [`plants`], [`cli`]: presets, TOML parameters and the command line.

pub mod algorithm;
pub mod classical;
pub mod cli;
pub mod compare;
pub mod emit;
pub mod ep;
pub mod ep_plus;
pub mod evaluate;
pub mod fitness;
pub mod ga;
pub mod genome;
pub mod objective;
pub mod optimizer;
pub mod output;
pub mod plants;
pub mod plot;
pub mod pso;
pub mod random;
pub mod report;
#[cfg(feature = "ros2")]
pub mod ros2;
pub mod run;
pub mod search;
pub mod tune;
