//! The committed C header is what cbindgen makes of the crate now: CI fails on a stale one.
//!
//! `PID_NOSTD_FFI_BLESS=1 cargo test -p pid-nostd-ffi --test header` rewrites it.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::path::Path;

#[test]
fn committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate");
    let mut fresh = Vec::new();
    bindings.write(&mut fresh);
    let path = dir.join("include/pid_nostd.h");
    if std::env::var_os("PID_NOSTD_FFI_BLESS").is_some() {
        std::fs::write(&path, &fresh).expect("write the header");
        return;
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    if committed != fresh {
        let first = String::from_utf8_lossy(&committed)
            .lines()
            .zip(String::from_utf8_lossy(&fresh).lines())
            .position(|(a, b)| a != b)
            .map_or_else(|| "its length".to_string(), |i| format!("line {}", i + 1));
        panic!(
            "{} is stale (first difference: {first}); regenerate it: \
             PID_NOSTD_FFI_BLESS=1 cargo test -p pid-nostd-ffi --test header",
            path.display()
        );
    }
}
