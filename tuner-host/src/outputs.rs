//! Outputs: what a run leaves behind. Every file goes through [`atomic`] (temporary file,
//! sync, rename), so nothing half-written is ever seen.
//!
//! - [`run_files`]: the CSV and markdown files of a run's output directory;
//! - [`emit`]: the generated gains file and its strict reader;
//! - [`plot`]: `--plot`'s SVG figures;
//! - [`report`]: the run's `report.md`;
//! - [`float_text`]: numbers in `{:?}` form, faster (the same text).
//!
//! A new output file is a module here, written with [`atomic`].

pub mod atomic;
pub mod emit;
pub mod float_text;
pub mod plot;
pub mod report;
pub mod run_files;
