//! plant-model's integration tests, as one test binary (one link instead of one per file;
//! the mutation check builds them once per mutant). `alloc.rs` stays a binary of its own:
//! its counting global allocator must not watch the other tests.

mod closed_form;
mod command_shaping;
mod conditions;
mod husky;
mod lane_traits;
mod lanes;
mod linear_presets;
mod metrics;
mod noise_and_variants;
mod route;
mod route_shapes;
mod scoring;
mod serde_derives;
mod velocity_command;
mod words;
