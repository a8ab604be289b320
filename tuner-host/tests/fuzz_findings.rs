//! Inputs the fuzz targets (fuzz/, README "Reliability") found to break a reader, kept
//! as end-to-end checks: each must be refused with exit 1 and one line, like any bad log.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

/// A bag whose chunk header claims an uncompressed size of ~6.5·10¹⁸ bytes (found by
/// `fuzz/run.sh 20 log_file`). The mcap crate reserved that size before decompressing,
/// and `identify` aborted with "memory allocation of … bytes failed" (SIGABRT) instead
/// of refusing the file; the reader now checks chunk sizes first.
#[test]
fn a_bag_with_an_impossible_chunk_size_is_refused_in_one_line() {
    let bag = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fuzz_huge_chunk.mcap");
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(["identify", "--out", "plant.toml", "--log"])
        .arg(&bag)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "exit status {:?}: {err}",
        o.status
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("fuzz_huge_chunk.mcap"),
        "names the file: {err}"
    );
    assert!(!dir.path().join("plant.toml").exists());
}
