//! Evaluation: from a genome to its fitness. The plant preset a run is about
//! ([`plants`]), the closed loop of the firmware's controller against it ([`fitness`]),
//! and the training objectives beyond the paper's ([`objective`]), all behind the one
//! [`Objective`] interface the searches call.

pub mod fitness;
pub mod objective;
pub mod plants;

pub use fitness::{ClosedLoop, Evaluator, Objective, ScalarKind};
