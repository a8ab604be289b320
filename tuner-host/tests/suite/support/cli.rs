//! Running the `tuner-host` binary from a test.

use std::path::Path;
use std::process::{Command, Output};

/// `tuner-host ARGS` run in `dir`; fails the test (with its stderr) unless it exits 0.
pub fn tuner_ok(args: &[&str], dir: &Path) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}
