//! The tuned controller on a microcontroller: the gains file that `tuner-host` emitted, the
//! panic handlers, and the one line per route that must equal what
//! `tuner-host evaluate` prints for the same file.
//!
//! Two binaries use it:
//! - `firmware` (`src/main.rs`): the host's closed loop — `pid-nostd` with
//!   [`gains::CONFIG`] against the `plant-model` preset named by [`gains::PLANT`] — on the
//!   train and test routes, printed over semihosting. `cargo run --release` boots it in
//!   QEMU (Cortex-M4F, `f32`); `--target thumbv6m-none-eabi` builds the Cortex-M0 variant
//!   on the I16F16 gains of `gains_q16.rs`.
//! - `control_loop` (`src/bin/control_loop.rs`): a sketch of the production loop (50 Hz
//!   SysTick, encoders in, two PWM channels out).
//!
//! The gains file comes from `build.rs` (environment variable `GAINS_RS`).
//!
//! Feature `panic-never`: the panic handler calls a function that is defined nowhere, so a
//! release build links only if no panic is reachable from either binary.
#![no_std]
#![deny(unsafe_code)]

use core::fmt::{self, Write};
use plant_model::EpisodeReport;
pub use shortest::ShortestF32;

pub mod shortest;

/// The constants `tuner-host --emit` wrote: `SAMPLE_TIME_S`, `PLANT`, `LINEAR`,
/// `ANGULAR` and `CONFIG`, `PLANT_PARAMS` for a plant from `--plant-config` and `ROUTES`
/// for routes from `--routes`.
pub mod gains {
    include!(concat!(env!("OUT_DIR"), "/gains.rs"));
}

/// The number type of [`gains::CONFIG`], and so of the controller: `f32`.
#[cfg(not(gains_scalar = "i16f16"))]
pub type GainsScalar = f32;

/// The number type of [`gains::CONFIG`], and so of the controller: saturating `I16F16`.
#[cfg(gains_scalar = "i16f16")]
pub type GainsScalar = pid_nostd::fixed::types::I16F16;

/// Writes `route=<name> ae_linear=<v> ae_angular=<v>` and a newline, the first line of
/// `tuner-host evaluate --route <name>`: the values as `{:?}` writes them (Rust's shortest
/// round-trip form), through [`ShortestF32`].
///
/// # Errors
/// When `out` fails.
pub fn write_ae_line(out: &mut impl Write, route: &str, report: &EpisodeReport) -> fmt::Result {
    writeln!(
        out,
        "route={route} ae_linear={} ae_angular={}",
        ShortestF32(report.linear.reported_ae()),
        ShortestF32(report.angular.reported_ae())
    )
}

/// Ends the program through semihosting with the given status (QEMU exits with 0 or 1).
pub fn exit(success: bool) -> ! {
    cortex_m_semihosting::debug::exit(if success {
        cortex_m_semihosting::debug::EXIT_SUCCESS
    } else {
        cortex_m_semihosting::debug::EXIT_FAILURE
    });
    // Only reached when no debugger (or QEMU) is attached to take the exit request.
    loop {
        cortex_m::asm::wfi();
    }
}

#[cfg(feature = "panic-never")]
#[panic_handler]
#[allow(unsafe_code)]
fn panic(_: &core::panic::PanicInfo) -> ! {
    extern "C" {
        /// Defined nowhere: a reachable call to it fails the link.
        fn firmware_panic_is_reachable() -> !;
    }
    // SAFETY: a binary that links never executes this; the call exists to break the link.
    unsafe { firmware_panic_is_reachable() }
}

#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut stderr) = cortex_m_semihosting::hio::hstderr() {
        let _ = writeln!(stderr, "firmware: {info}");
    }
    exit(false)
}
