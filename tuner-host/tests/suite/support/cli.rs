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

/// Cuts the `[controller]` section `identify` writes at the end of a `PLANT.toml`, so the
/// file loads with `--plant-config` on a branch whose presets do not parse that section
/// yet. LEAD: once `[controller]` parses, delete this and its calls (grep
/// `strip_controller`), so the tests load the file as written.
pub fn strip_controller(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let cut = text
        .find("\n# How the controller meets this robot")
        .or_else(|| text.find("\n[controller]"))
        .unwrap_or(text.len());
    std::fs::write(path, &text[..cut + 1.min(text.len() - cut)]).unwrap();
}
