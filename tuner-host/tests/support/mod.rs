//! Shared by the identify tests.
pub mod logs;
