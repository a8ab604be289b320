//! Inputs the fuzz targets (fuzz/, README "Reliability") found to break a reader, kept
//! as end-to-end checks: each must be refused with exit 1 and one line, like any bad log.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

/// `identify` on `fixture` must fail with exit 1 and one line naming the file, and write
/// no plant.
fn refused_in_one_line(fixture: &str) {
    let bag = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(fixture);
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args([
            "identify",
            "--command",
            "effort",
            "--out",
            "plant.toml",
            "--log",
        ])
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
    assert!(err.contains(fixture), "names the file: {err}");
    assert!(!dir.path().join("plant.toml").exists());
}

/// A bag whose chunk header claims an uncompressed size of ~6.5·10¹⁸ bytes (found by
/// `fuzz/run.sh 20 log_file`). The mcap crate reserved that size before decompressing,
/// and `identify` aborted with "memory allocation of … bytes failed" (SIGABRT) instead
/// of refusing the file; the reader now checks chunk sizes first.
#[test]
fn a_bag_with_an_impossible_chunk_size_is_refused_in_one_line() {
    refused_in_one_line("fuzz_huge_chunk.mcap");
}

/// A bag with a zstd chunk of plausible size, one of whose records claims a length of
/// ~6.0·10¹⁸ bytes (found by the 30-minute `log_file` run, 2026-12-18, after 2 264
/// executions). The mcap crate's message stream sets no limit on a record inside a chunk
/// and reserved that length to decompress into (SIGABRT); the reader now reads the
/// records once with a limit first.
#[test]
fn a_bag_with_an_impossible_record_length_in_a_chunk_is_refused_in_one_line() {
    refused_in_one_line("fuzz_huge_record.mcap");
}

/// A CSV whose header's quoted field holds NUL bytes and a newline (found by the
/// 30-minute `log_file` run, 2026-12-18): "no column `t` (the header has: ...)" quoted the
/// field as it was and the error took two lines; control characters are now escaped.
#[test]
fn a_csv_header_with_a_newline_in_a_field_is_refused_in_one_line() {
    refused_in_one_line("fuzz_header_newline.csv");
}
