//! Search: from fitness to a winner. One driver loop ([`driver`]) asks an [`Optimizer`]
//! for a batch, has the [`crate::evaluation::Objective`] score it, and tells the optimizer
//! the result, within the same budget for every algorithm.
//!
//! - [`optimizer`]: the ask/tell interface, the seeded RNG every search shares, and the
//!   best-so-far records;
//! - [`space`]: the log-scaled [`SearchBox`] of the box-based searches;
//! - [`ep`]: the paper's EP (mutations 1 and 2, per-channel selection, stop rule);
//! - [`ga`], [`pso`], [`random`]: the paper's comparators and the honest floor;
//! - [`classical`]: relay + Ziegler–Nichols and step test + SIMC, from plant experiments;
//! - [`ep_plus`]: the project's EP (log-space, self-adaptive, (μ+λ), restarts);
//! - [`warm_start`]: `--init simc`, a first generation drawn around a model-based rule's
//!   gains;
//! - [`algorithm`]: `--algorithm`, building any of them behind one interface.
//!
//! A new search is one file here implementing [`Optimizer`], and one arm in [`algorithm`].

pub mod algorithm;
pub mod classical;
pub mod driver;
pub mod ep;
pub mod ep_plus;
pub mod ga;
pub mod optimizer;
pub mod pso;
pub mod random;
pub mod space;
pub mod warm_start;

pub use algorithm::Algorithm;
pub use driver::{search, Generation, Limits, SearchOutcome};
pub use optimizer::{Optimizer, Selection, TunerRng};
pub use space::SearchBox;
pub use warm_start::{Init, WarmStart};
