//! Evaluation: from a genome to its fitness.
//!
//! - [`plants`]: the plant preset a run is about and its `--plant-config` parameters;
//!   [`plant_file`] writes them as such a file (`plant show`);
//! - [`episode`]: one closed-loop episode of the firmware's controller against the plant;
//! - [`fitness`]: the closed loop reported numbers are measured on, and the paper's
//!   training evaluator behind the one [`Objective`] interface the searches call;
//! - [`lanes`]: a batch's episodes from rest, eight at a time in lockstep;
//! - [`objective`]: the training objectives beyond the paper's.

pub mod controller_toml;
pub mod episode;
pub mod fitness;
pub mod lanes;
pub mod objective;
pub mod plant_file;
pub mod plants;

pub use fitness::{ClosedLoop, Evaluator, Objective, ScalarKind};
