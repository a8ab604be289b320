//! Shared by the identify tests.
#![allow(dead_code)] // benches/identify.rs takes logs.rs alone
pub mod cli;
pub mod continuous;
pub mod logs;
