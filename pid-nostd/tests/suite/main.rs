//! pid-nostd's integration tests, as one test binary: each module is one concern (its own
//! doc says which), and one binary is linked once instead of once per file, which is what
//! a build of the tests costs most (and the mutation check builds them once per mutant).

mod common;

mod accumulator_rounding;
mod config_errors;
mod fixed_integrator;
mod lanes;
mod missing_and_rates;
mod properties_f32;
mod properties_fixed;
mod sample_time_messages;
mod scalar_ops;
mod sizes;
mod windup_and_edges;
