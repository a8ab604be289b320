//! Evaluation: from a genome to its fitness. The plant preset a run is about
//! ([`plants`]; [`plant_file`] writes its parameters as a `--plant-config` file), the closed loop of the firmware's controller against it ([`fitness`]),
//! and the training objectives beyond the paper's ([`objective`]), all behind the one
//! [`Objective`] interface the searches call. A batch's episodes from rest run eight at a
//! time in lockstep ([`lanes`]).

pub mod fitness;
pub mod lanes;
pub mod objective;
pub mod plant_file;
pub mod plants;

pub use fitness::{ClosedLoop, Evaluator, Objective, ScalarKind};
