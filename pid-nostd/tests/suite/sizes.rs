//! RAM footprint: a controller per loop must stay cheap on a small MCU.
//! `cargo run -p pid-nostd --example sizes --features fixed` prints the figures.

use core::mem::size_of;
use pid_nostd::{DualPid, Pid};

#[test]
fn pid_f32_fits_in_96_bytes() {
    assert!(size_of::<Pid<f32>>() <= 96, "{}", size_of::<Pid<f32>>());
    assert_eq!(size_of::<DualPid<f32>>(), 2 * size_of::<Pid<f32>>());
}

/// The fixed-point integral lives in a 64-bit accumulator (`I32F32`, exact `ki·h`) so
/// that steps under one LSB are not lost (issue 16): 12 bytes more than `f32`, no more.
#[cfg(feature = "fixed")]
#[test]
fn pid_i16f16_pays_only_for_its_wide_integrator() {
    use pid_nostd::fixed::types::I16F16;
    assert!(size_of::<Pid<I16F16>>() <= size_of::<Pid<f32>>() + 12);
    assert!(
        size_of::<Pid<I16F16>>() <= 104,
        "{}",
        size_of::<Pid<I16F16>>()
    );
}
