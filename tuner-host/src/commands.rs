//! The subcommands, one file each, its options (clap `Args`) beside the code that runs
//! it (a long one keeps its stages in a folder of the same name: `tune/`, `compare/`): [`tune`] (the default, no subcommand), [`evaluate`], [`compare`], [`plant`], [`identify`], and
//! with feature `ros2`, `ros2` (`robot`, `evaluate`, `tune` on a live robot). Each returns an
//! exit code or a [`crate::failure::Failure`]; [`crate::cli`] dispatches to them.
//!
//! A new subcommand is one file here and one variant of [`crate::cli::Command`].

pub mod compare;
pub mod evaluate;
pub mod identify;
pub mod plant;
#[cfg(feature = "ros2")]
pub mod ros2;
pub mod tune;
