//! Robot plant models, the paper's routes, and the closed-loop episode runner that scores
//! a [`pid_nostd::DualPid`] on them — `no_std`, no allocation, bit-identical on host and
//! firmware (all math in `f32` through `libm`).
//!
//! ```
//! use pid_nostd::{DualPid, Gains};
//! use plant_model::{controller_setup::default_controller, run_episode, AnyPlant, Route};
//!
//! // The paper's setting: MORSE-like kinematics, accumulated command, P-only gain 0.1.
//! let mut plant = AnyPlant::preset("morse-like").ok_or("unknown preset")?;
//! let gains = Gains::new(0.1, 0.0, 0.0);
//! let mut pid = DualPid::new(default_controller(&plant, gains, gains))?;
//! let report = run_episode(&mut pid, &mut plant, &Route::train());
//! assert!(!report.diverged);
//! // AE ≈ 0.003 / kp on the training route, a little more with the lag.
//! assert!(report.linear.ae > 0.03 && report.linear.ae < 0.04, "{}", report.linear.ae);
//! assert_eq!(report.linear.steps.len(), 2); // 0 → −0.3 and −0.3 → 0.3
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! - [`Plant`]: one 50 Hz period per [`Plant::step`] (zero-order hold), measurement out.
//! - Presets: [`Husky`] (physical skid-steer, effort in), [`MorseLike`] (the paper's
//!   simulator as read in SPEC §1: velocity set directly, command accumulated),
//!   [`Fopdt`] and [`Sopdt`] (first and second order plus dead time, exact
//!   discretisation for any dead time, fractions of a sample included); [`AnyPlant`] picks one
//!   by name. Parameters are plain structs with documented defaults (feature `serde` to
//!   load them from TOML); constructors validate them ([`PlantError`] names the field).
//! - [`Route`]: segments of steps and ramps; [`Route::train`], [`Route::test`], seeded
//!   [`Route::dynamic`].
//! - [`run_episode`] and its observed and carry-over variants give an [`EpisodeReport`]:
//!   per channel the paper's AE and IAE, ISE, MSE, ITAE, per-segment AE and per-step
//!   [`StepMetrics`].
//! - [`controller_setup::default_controller`]: the controller setup each preset is tuned
//!   with.
//!
//! Features: `serde` (derives), `std` (host: the Husky's square root from `std`, which
//! vectorises across the lanes of [`run_episodes`]; the same bits as `libm`'s).
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(docsrs, feature(doc_cfg))]

#[cfg(feature = "std")]
extern crate std;

pub mod command;
pub mod conditions;
pub mod controller_setup;
mod dead_time;
mod delay;
mod episode;
mod error;
mod fopdt;
mod fopdt_lanes;
mod husky;
mod husky_params;
mod lanes;
mod lockstep_ae;
mod metrics;
mod morse;
pub mod noise;
mod plant;
pub mod route;
mod sopdt;
mod words;

pub use command::{ChannelLimits, CommandForm, CommandLimits, CommandShaper};
pub use conditions::{ConditionBounds, Conditions, Terrain};
pub use controller_setup::{AntiWindupKind, ControllerSetup, DerivativeSource};
pub use dead_time::MAX_DEAD_TIME_SAMPLES;
pub use episode::{
    run_episode, run_episode_carry_over, run_episode_observed, run_episodes, EpisodeReport,
    LaneControllers, LanePlants, Observer, Sample, DIVERGED_ERROR, DIVERGENCE_LIMIT,
};
pub use error::PlantError;
pub use fopdt::{Fopdt, FopdtParams};
pub use fopdt_lanes::FopdtLanes;
pub use husky::Husky;
pub use husky_params::{HuskyParams, VariantBounds, MAX_EXTRA_DELAY_SAMPLES};
pub use lockstep_ae::run_episodes_ae;
pub use metrics::{AverageError, ChannelMetrics, StepMetrics};
pub use morse::{MorseLike, MorseLikeParams};
pub use noise::SensorNoise;
pub use plant::{AnyPlant, Plant};
pub use route::{
    routes_from_words, routes_to_words, DynamicRouteConfig, Route, RoutesWords, Segment, Shape,
    MAX_ROUTES_WORDS, MAX_SEGMENTS,
};
pub use sopdt::{Sopdt, SopdtParams};
pub use words::{Words, CONTROLLER_WORD_NAMES, MAX_WORDS, NOISE_WORD_NAMES};

/// The control period, s: the paper's 50 samples per second.
pub const SAMPLE_TIME_S: f32 = 0.02;
