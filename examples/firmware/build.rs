//! Puts the gains file and `memory.x` where the firmware and cortex-m-rt's `link.x` find them.
//!
//! The gains file is the one named by the environment variable `GAINS_RS` (a path,
//! relative to this directory or absolute), by default the checked-in `gains.rs`, or
//! `gains_q16.rs` when building for `thumbv6m-none-eabi` (no FPU: fixed point). It is
//! copied to `$OUT_DIR/gains.rs`, which `src/lib.rs` includes. Its scalar type, read
//! from the `CONFIG` line, sets `cfg(gains_scalar = "f32" | "i16f16")`; a file tuned on a
//! `--plant-config` plant carries its parameters as `PLANT_PARAMS`, which sets
//! `cfg(gains_plant_params)` (the firmware then rebuilds that plant, not the preset's
//! defaults); one tuned on a `--routes` file carries its routes as `ROUTES`, which sets
//! `cfg(gains_routes)` (the firmware then replays those, not the paper's).

use std::path::{Path, PathBuf};
use std::{env, fs, process};

const CONFIG_F32: &str = "pub const CONFIG: ::pid_nostd::DualPidConfig<f32> = ";
const CONFIG_I16F16: &str =
    "pub const CONFIG: ::pid_nostd::DualPidConfig<::pid_nostd::fixed::types::I16F16> = ";
const PLANT_PARAMS: &str = "pub const PLANT_PARAMS: &[u32] = ";
const ROUTES: &str = "pub const ROUTES: &[u32] = ";

fn main() {
    if let Err(message) = run() {
        eprintln!("firmware build: {message}");
        process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let out = PathBuf::from(env::var_os("OUT_DIR").ok_or("cargo did not set OUT_DIR")?);
    let target = env::var("TARGET").unwrap_or_default();
    println!("cargo:rerun-if-env-changed=GAINS_RS");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo::rustc-check-cfg=cfg(gains_scalar, values(\"f32\", \"i16f16\"))");
    println!("cargo::rustc-check-cfg=cfg(gains_plant_params)");
    println!("cargo::rustc-check-cfg=cfg(gains_routes)");

    let gains = match env::var_os("GAINS_RS") {
        Some(path) if !path.is_empty() => PathBuf::from(path),
        _ if target.starts_with("thumbv6m") => PathBuf::from("gains_q16.rs"),
        _ => PathBuf::from("gains.rs"),
    };
    println!("cargo:rerun-if-changed={}", gains.display());
    let text =
        fs::read_to_string(&gains).map_err(|e| format!("GAINS_RS={}: {e}", gains.display()))?;
    let scalar = if text.lines().any(|l| l.starts_with(CONFIG_F32)) {
        "f32"
    } else if text.lines().any(|l| l.starts_with(CONFIG_I16F16)) {
        "i16f16"
    } else {
        return Err(format!(
            "GAINS_RS={}: no `CONFIG` of f32 or I16F16; is it a file emitted by tuner-host?",
            gains.display()
        ));
    };
    println!("cargo:rustc-cfg=gains_scalar=\"{scalar}\"");
    if text.lines().any(|l| l.starts_with(PLANT_PARAMS)) {
        println!("cargo:rustc-cfg=gains_plant_params");
    }
    if text.lines().any(|l| l.starts_with(ROUTES)) {
        println!("cargo:rustc-cfg=gains_routes");
    }
    copy(&gains, &out.join("gains.rs"))?;

    copy(Path::new("memory.x"), &out.join("memory.x"))?;
    println!("cargo:rustc-link-search={}", out.display());
    Ok(())
}

fn copy(from: &Path, to: &Path) -> Result<(), String> {
    fs::copy(from, to)
        .map(|_| ())
        .map_err(|e| format!("copy {} to {}: {e}", from.display(), to.display()))
}
