//! Feature `plant`: the presets, routes and formatter the C firmware's proof uses are
//! plant-model's own, seen through the C ABI.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
#![cfg(feature = "plant")]
#![allow(unsafe_code)] // calling the `extern "C"` functions is the point

use pid_nostd::Twist;
use pid_nostd_ffi::config::PidTwistF32;
use pid_nostd_ffi::error::{PID_ERROR_UNKNOWN_VALUE, PID_FIELD_PRESET, PID_OK};
use pid_nostd_ffi::plant::*;
use plant_model::{AnyPlant, Plant, Route};

fn format(x: f32) -> String {
    let mut buf = [0u8; 32];
    // SAFETY: a 32-byte buffer.
    let n = unsafe { pid_format_f32(x, buf.as_mut_ptr().cast(), buf.len()) };
    String::from_utf8(buf[..n].to_vec()).unwrap()
}

#[test]
fn every_preset_steps_as_plant_model_does() {
    for name in AnyPlant::PRESETS {
        let mut rust = AnyPlant::preset(name).unwrap();
        let mut c = PidPlant::default();
        let c_name = std::ffi::CString::new(name).unwrap();
        // SAFETY: a local `PidPlant` and a NUL-terminated name.
        assert_eq!(unsafe { pid_plant_init(&mut c, c_name.as_ptr()) }, PID_OK);
        for k in 0..200 {
            let u = Twist::new((k as f32 * 0.05).sin(), (k as f32 * 0.03).cos());
            // SAFETY: a live `PidPlant`.
            let y = unsafe { pid_plant_step(&mut c, u.into()) };
            assert_eq!(Twist::from(y), rust.step(u), "{name} at sample {k}");
        }
        rust.reset();
        // SAFETY: a live `PidPlant`.
        unsafe { pid_plant_reset(&mut c) };
        // SAFETY: a live `PidPlant`.
        let y = unsafe {
            pid_plant_step(
                &mut c,
                PidTwistF32 {
                    linear: 1.0,
                    angular: 0.0,
                },
            )
        };
        assert_eq!(Twist::from(y), rust.step(Twist::new(1.0, 0.0)));
    }
    let mut c = PidPlant::default();
    // SAFETY: a local `PidPlant` and a NUL-terminated name.
    let status = unsafe { pid_plant_init(&mut c, c"segway".as_ptr()) };
    assert_eq!(status, PID_ERROR_UNKNOWN_VALUE | PID_FIELD_PRESET);
}

#[test]
fn routes_are_the_papers() {
    for (code, route) in [
        (PID_ROUTE_TRAIN, Route::train()),
        (PID_ROUTE_TEST, Route::test()),
    ] {
        assert_eq!(pid_route_samples(code) as usize, route.len());
        for (k, (_, r)) in route.setpoints().enumerate() {
            assert_eq!(Twist::from(pid_route_setpoint(code, k as u32)), r);
        }
    }
    assert_eq!(pid_route_samples(2), 0);
}

#[test]
#[allow(clippy::excessive_precision)] // 5.97265625: an exact tie between two shortest forms
fn floats_are_written_as_rust_debug_writes_them() {
    for x in [
        0.011970844f32,
        0.0,
        -0.0,
        1.0,
        1e-5,
        3.4028235e38,
        1.0e16,
        123456.79,
        f32::MIN_POSITIVE,
        f32::NAN,
        f32::NEG_INFINITY,
        5.97265625,
    ] {
        assert_eq!(format(x), format!("{x:?}"));
    }
}
