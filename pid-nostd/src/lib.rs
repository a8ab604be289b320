//! A `no_std`, allocation-free, panic-free PID controller, and the dual (linear + angular
//! velocity) controller of a skid-steer robot built from two of them.
//!
//! ```
//! use pid_nostd::{DualPid, DualPidConfig, Gains, PidConfig, Twist};
//!
//! // 50 Hz, motor effort in [-1, 1] on both channels.
//! const CONFIG: DualPidConfig<f32> = DualPidConfig {
//!     linear: PidConfig::new(Gains::new(1.2, 4.0, 0.0), 0.02, -1.0, 1.0),
//!     angular: PidConfig::new(Gains::new(2.0, 6.0, 0.0), 0.02, -1.0, 1.0),
//! };
//! let mut pid = DualPid::new(CONFIG)?;
//!
//! let setpoint = Twist::new(0.5, 0.0); // 0.5 m/s forward, no turning
//! let effort = pid.update(setpoint, Twist::new(0.0, 0.0));
//! // First sample: P = 1.2 · 0.5, no integral yet, no derivative kick.
//! assert_eq!(effort, Twist::new(0.6, 0.0));
//! // Held far from the setpoint, the integral drives the effort to its limit, not past it.
//! for _ in 0..200 {
//!     assert!(pid.update(setpoint, Twist::new(0.0, 0.0)).linear <= 1.0);
//! }
//! assert!(pid.linear.terms().saturated);
//! # Ok::<(), pid_nostd::ConfigError>(())
//! ```
//!
//! What it does, beyond `kp·e + ki·∫e + kd·ė`:
//! - asymmetric output limits and separate integrator limits;
//! - anti-windup by direction-aware conditional integration (default) or back-calculation;
//! - derivative on measurement (default, no setpoint kick) or on error, with a first-order
//!   low-pass filter;
//! - setpoint weight on P (2-DOF), feed-forward on the setpoint, optional slew-rate limit;
//! - coefficients precomputed by [`Pid::new`], so [`Pid::update`] has no division;
//! - bumpless gain changes ([`Pid::set_gains`]) and manual→automatic transfer
//!   ([`Pid::track_manual`]);
//! - per-term telemetry ([`Pid::terms`]);
//! - NaN or infinite inputs hold the last output and leave the state untouched; on fixed
//!   point, [`Scalar::checked_from_f32`] and [`Pid::update_or_hold`] keep a missing
//!   measurement apart from 0;
//! - [`sample_time`] refuses a period the scalar type would hold more than 0.1 % off.
//! - [`PidLanes`] and [`DualPidLanes`]: `L` `f32` controllers updated at once by the same
//!   update code (for a host scoring a population), each lane bit for bit its own [`Pid`].
//!
//! It runs on `f32`, `f64` and, with the `fixed` feature, on saturating fixed point
//! ([`fixed::types::I16F16`](https://docs.rs/fixed) and others, see [`Scalar`]).
//! No operation reachable from a public function can panic: CI links a release build for
//! `thumbv7em-none-eabihf` against a panic handler that does not exist.
//!
//! Features: `fixed` (fixed-point scalars, re-exports the `fixed` crate), `serde` and
//! `defmt` (derives only). None is on by default.
//!
// The firmware loop, kept equal to examples/firmware/src/bin/control_loop.rs by a test
// (tuner-host/tests/suite/docs.rs), which CI builds for the target.
#![doc = include_str!("../doc/firmware.md")]
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(docsrs, feature(doc_cfg))]

mod arith;
mod coefficients;
mod config;
mod dual;
mod lanes;
mod pid;
mod sample_time;
pub mod scalar;
mod update;

pub use config::{AntiWindup, ConfigError, DerivativeOn, Gains, PidConfig, MAX_COEFFICIENT_ERROR};
pub use dual::{DualPid, DualPidConfig, Twist};
pub use lanes::{DualPidLanes, PidLanes};
pub use pid::{Pid, Terms};
pub use sample_time::{sample_time, InexactSampleTime, MAX_SAMPLE_TIME_ERROR};
pub use scalar::Scalar;

/// The `fixed` crate, re-exported so users name the same types the controller implements
/// [`Scalar`] for.
#[cfg(feature = "fixed")]
#[cfg_attr(docsrs, doc(cfg(feature = "fixed")))]
pub use fixed;
