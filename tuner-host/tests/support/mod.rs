//! Shared by the identify tests.
#![allow(dead_code)] // each test binary uses its part
pub mod cli;
pub mod logs;
