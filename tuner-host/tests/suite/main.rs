//! tuner-host's integration tests, one binary (one link instead of one per file: the
//! tests step's build, and a mutation run's, is mostly links of this crate). Each module
//! is one subject; run one with `cargo test -p tuner-host --test suite -- cli::`.
//!
//! Not here: `tests/ros2.rs` and `tests/interrupt.rs`, which assert wall-clock deadlines
//! (a stopped robot, a signal) and so run alone, not beside the other tests' tuning runs.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

mod algorithms;
mod bit_identical;
mod budget;
mod c_header;
mod cli;
mod compare_cli;
mod docs;
mod first_use;
mod first_use_cli;
mod fuzz_findings;
mod identify_bad_logs;
mod identify_bag;
mod identify_cli;
mod identify_closed_loop;
mod identify_consistency;
mod identify_controller;
mod identify_emit;
mod identify_for_control;
mod identify_husky;
mod identify_noise;
mod identify_recovery;
mod identify_table;
mod lanes_isa;
mod margins;
mod plot;
mod results_tables;
mod routes;
mod simc_integrating;
mod support;
mod verdict;
