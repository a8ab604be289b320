//! Feature `plant`: the presets, routes and formatter the C firmware's proof uses are
//! plant-model's own, seen through the C ABI.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
#![cfg(feature = "plant")]
#![allow(unsafe_code)] // calling the `extern "C"` functions is the point

use pid_nostd::Twist;
use pid_nostd_ffi::config::PidTwistF32;
use pid_nostd_ffi::error::{
    PID_ERROR_NULL, PID_ERROR_OTHER, PID_ERROR_UNKNOWN_VALUE, PID_FIELD_PRESET, PID_FIELD_ROUTE,
    PID_FIELD_ROUTES, PID_FIELD_STORAGE, PID_OK,
};
use pid_nostd_ffi::plant::*;
use plant_model::{routes_to_words, AnyPlant, Plant, Route, Segment};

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

/// Every setpoint of the route in `c`, as the C firmware walks it.
fn walk(c: &PidRoute) -> Vec<Twist<f32>> {
    // SAFETY: an initialised (or zeroed) `PidRoute`.
    let n = unsafe { pid_route_len(c) };
    // SAFETY: as above.
    (0..n)
        .map(|k| Twist::from(unsafe { pid_route_at(c, k) }))
        .collect()
}

#[test]
fn a_gains_files_routes_are_replayed_sample_for_sample() {
    let train =
        Route::new(&[Segment::step(2.0, 0.8, 0.5), Segment::step(1.0, -0.8, -0.5)]).unwrap();
    let test = Route::new(&[Segment::ramp(1.5, 0.8, 0.5), Segment::step(1.0, 0.8, 0.5)]).unwrap();
    let words = routes_to_words(&train, &test);
    for (which, rust) in [(PID_ROUTE_TRAIN, &train), (PID_ROUTE_TEST, &test)] {
        let mut c = PidRoute::default();
        // SAFETY: a local `PidRoute` and `words.len()` words.
        let status = unsafe { pid_route_init_words(&mut c, which, words.as_ptr(), words.len()) };
        assert_eq!(status, PID_OK);
        let expected: Vec<_> = rust.setpoints().map(|(_, r)| r).collect();
        assert_eq!(walk(&c), expected);
        // Past the end, the last setpoint is held.
        // SAFETY: an initialised `PidRoute`.
        let held = unsafe { pid_route_at(&c, 10_000) };
        assert_eq!(Twist::from(held), *expected.last().unwrap());
    }
    // The paper's routes through the same storage: what the route-code functions give.
    for which in [PID_ROUTE_TRAIN, PID_ROUTE_TEST] {
        let mut c = PidRoute::default();
        // SAFETY: a local `PidRoute`.
        assert_eq!(unsafe { pid_route_init(&mut c, which) }, PID_OK);
        let codes: Vec<_> = (0..pid_route_samples(which))
            .map(|k| Twist::from(pid_route_setpoint(which, k)))
            .collect();
        assert_eq!(walk(&c), codes);
    }
}

#[test]
fn route_words_and_selectors_that_are_not_routes_are_refused() {
    let words = routes_to_words(&Route::train(), &Route::test());
    let mut c = PidRoute::default();
    // A zeroed route is not initialised: no samples, zero setpoints.
    assert!(walk(&c).is_empty());
    // SAFETY: a zeroed `PidRoute`.
    let zero = unsafe { pid_route_at(&c, 0) };
    assert_eq!(Twist::from(zero), Twist::new(0.0, 0.0));
    let init = |c: &mut PidRoute, which: u32, w: &[u32]| {
        // SAFETY: a local `PidRoute` and `w.len()` words.
        unsafe { pid_route_init_words(c, which, w.as_ptr(), w.len()) }
    };
    assert_eq!(
        init(&mut c, 2, &words),
        PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ROUTE
    );
    // SAFETY: a local `PidRoute`.
    let status = unsafe { pid_route_init(&mut c, 7) };
    assert_eq!(status, PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ROUTE);
    let mut bad = words.to_vec();
    bad[4] = 7; // a shape that is neither step nor ramp
    assert_eq!(init(&mut c, 0, &bad), PID_ERROR_OTHER | PID_FIELD_ROUTES);
    assert_eq!(
        init(&mut c, 1, &words[..6]),
        PID_ERROR_OTHER | PID_FIELD_ROUTES
    );
    // More words than two routes of 32 segments: a byte count passed as a word count.
    let long = vec![0u32; 258];
    assert_eq!(init(&mut c, 0, &long), PID_ERROR_OTHER | PID_FIELD_ROUTES);
    // SAFETY: NULL words are refused before any read.
    let status = unsafe { pid_route_init_words(&mut c, 0, std::ptr::null(), 3) };
    assert_eq!(status, PID_ERROR_NULL | PID_FIELD_ROUTES);
    // SAFETY: NULL storage is refused.
    let status = unsafe { pid_route_init(std::ptr::null_mut(), 0) };
    assert_eq!(status, PID_ERROR_NULL | PID_FIELD_STORAGE);
    // Nothing above initialised it.
    assert!(walk(&c).is_empty());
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
