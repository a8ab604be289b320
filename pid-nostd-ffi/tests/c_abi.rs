//! The C ABI as a C caller meets it: the same outputs as `pid-nostd` for the same inputs,
//! status codes that name the bad field, and storage that is refused (never undefined
//! behaviour) when it is NULL, misaligned or never initialised.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
// One block for a run of refused calls reads better than one per call.
#![allow(clippy::multiple_unsafe_ops_per_block)]
#![allow(unsafe_code)] // calling the `extern "C"` functions is the point

use pid_nostd::{AntiWindup, DualPid, DualPidConfig, Gains, Pid, PidConfig, Twist};
use pid_nostd_ffi::config::*;
use pid_nostd_ffi::error::*;
use pid_nostd_ffi::*;
use proptest::prelude::*;

fn base() -> PidConfig<f32> {
    PidConfig::new(Gains::new(1.5, 12.0, 0.01), 0.02, -1.0, 1.0)
}

fn init(config: PidConfig<f32>) -> (PidF32, i32) {
    let mut pid = PidF32::default();
    let c = PidConfigF32::from(config);
    // SAFETY: a local `PidF32` and a local config.
    let status = unsafe { pid_init(&mut pid, &c) };
    (pid, status)
}

fn update(pid: &mut PidF32, r: f32, y: f32) -> f32 {
    // SAFETY: a live `PidF32`, used by nothing else.
    unsafe { pid_update(pid, r, y) }
}

fn terms(pid: &PidF32) -> (i32, PidTermsF32) {
    let mut out = PidTermsF32::default();
    // SAFETY: a live `PidF32` and a local output.
    let status = unsafe { pid_terms(pid, &mut out) };
    (status, out)
}

fn config_strategy() -> impl Strategy<Value = PidConfig<f32>> {
    (
        (0.0f32..5.0, 0.0f32..50.0, 0.0f32..0.1),
        (0.1f32..3.0, 0.0f32..0.1, 0.0f32..1.5),
        (0u8..3, any::<bool>(), prop::option::of(0.5f32..50.0)),
    )
        .prop_map(
            |((kp, ki, kd), (limit, filter, weight), (aw, on_error, rate))| PidConfig {
                anti_windup: match aw {
                    0 => AntiWindup::Conditional,
                    1 => AntiWindup::BackCalculation {
                        tracking_time_s: 0.1,
                    },
                    _ => AntiWindup::None,
                },
                derivative_on: if on_error {
                    pid_nostd::DerivativeOn::Error
                } else {
                    pid_nostd::DerivativeOn::Measurement
                },
                derivative_filter_s: filter,
                setpoint_weight: weight,
                feed_forward: 0.1,
                output_rate_limit: rate,
                ..PidConfig::new(Gains::new(kp, ki, kd), 0.02, -limit, limit)
            },
        )
}

proptest! {
    /// Any configuration, any inputs (NaN included): the C library returns exactly what
    /// `pid_nostd::Pid` returns, and its telemetry says the same.
    #[test]
    fn outputs_are_bit_identical_to_pid_nostd(
        config in config_strategy(),
        inputs in prop::collection::vec(
            (prop_oneof![9 => -2.0f32..2.0, 1 => Just(f32::NAN)], -2.0f32..2.0), 1..80),
    ) {
        let mut rust = Pid::new(config).unwrap();
        let (mut c, status) = init(config);
        prop_assert_eq!(status, PID_OK);
        for (r, y) in inputs {
            prop_assert_eq!(update(&mut c, r, y).to_bits(), rust.update(r, y).to_bits());
        }
        let (status, t) = terms(&c);
        prop_assert_eq!(status, PID_OK);
        let r = rust.terms();
        prop_assert_eq!((t.p, t.i, t.d, t.ff, t.output), (r.p, r.i, r.d, r.ff, r.output));
        prop_assert_eq!((t.integral, t.saturated), (rust.integral(), u32::from(r.saturated)));
    }

    /// The dual controller in C against `DualPid`, through a retune and a reset.
    #[test]
    fn dual_is_bit_identical_to_dual_pid(
        linear in config_strategy(),
        angular in config_strategy(),
        inputs in prop::collection::vec((-1.0f32..1.0, -1.0f32..1.0), 1..60),
    ) {
        let config = DualPidConfig { linear, angular };
        let mut rust = DualPid::new(config).unwrap();
        let mut c = DualPidF32::default();
        let c_config = DualPidConfigF32::from(config);
        // SAFETY: a local `DualPidF32` and config.
        prop_assert_eq!(unsafe { dual_pid_init(&mut c, &c_config) }, PID_OK);
        for (i, &(a, b)) in inputs.iter().enumerate() {
            if i == inputs.len() / 2 {
                let gains = Gains::new(0.7, 3.0, 0.002);
                rust.angular.set_gains(gains).unwrap();
                // SAFETY: the angular loop of a live `DualPidF32`.
                prop_assert_eq!(unsafe { pid_set_gains(&mut c.angular, gains.into()) }, PID_OK);
            }
            if i == 2 * inputs.len() / 3 {
                rust.reset();
                // SAFETY: a live `DualPidF32`.
                unsafe { dual_pid_reset(&mut c) };
            }
            let (r, y) = (Twist::new(a, b), Twist::new(b, a));
            // SAFETY: a live `DualPidF32`.
            let u = unsafe { dual_pid_update(&mut c, r.into(), y.into()) };
            prop_assert_eq!(Twist::from(u), rust.update(r, y));
        }
    }
}

#[test]
fn a_bad_field_is_named_and_the_storage_is_left_alone() {
    let (mut pid, status) = init(base());
    assert_eq!(status, PID_OK);
    let before = update(&mut pid, 0.3, 0.1);
    let bad = PidConfigF32 {
        gains: PidGainsF32 {
            kp: 1.0,
            ki: f32::NAN,
            kd: 0.0,
        },
        ..base().into()
    };
    // SAFETY: a live `PidF32` and a local config.
    let status = unsafe { pid_init(&mut pid, &bad) };
    assert_eq!(status, PID_ERROR_NON_FINITE | PID_FIELD_KI);
    // The controller from before still runs (its integral moved on by one sample).
    let mut twin = init(base()).0;
    update(&mut twin, 0.3, 0.1);
    assert_eq!(update(&mut pid, 0.3, 0.1), update(&mut twin, 0.3, 0.1));
    assert_ne!(before, 0.0);

    let cases = [
        (
            PidConfigF32 {
                sample_time_s: 0.0,
                ..base().into()
            },
            PID_ERROR_NOT_POSITIVE | PID_FIELD_SAMPLE_TIME_S,
        ),
        (
            PidConfigF32 {
                output_min: 2.0,
                ..base().into()
            },
            PID_ERROR_INVERTED_LIMITS | PID_FIELD_OUTPUT_MIN,
        ),
        (
            PidConfigF32 {
                anti_windup: 7,
                ..base().into()
            },
            PID_ERROR_UNKNOWN_VALUE | PID_FIELD_ANTI_WINDUP,
        ),
        (
            PidConfigF32 {
                derivative_on: 2,
                ..base().into()
            },
            PID_ERROR_UNKNOWN_VALUE | PID_FIELD_DERIVATIVE_ON,
        ),
        (
            PidConfigF32 {
                output_rate_limit: -1.0,
                ..base().into()
            },
            PID_ERROR_NOT_POSITIVE | PID_FIELD_OUTPUT_RATE_LIMIT,
        ),
        (
            PidConfigF32 {
                anti_windup: PID_ANTI_WINDUP_BACK_CALCULATION,
                tracking_time_s: 0.0,
                ..base().into()
            },
            PID_ERROR_NOT_POSITIVE | PID_FIELD_TRACKING_TIME_S,
        ),
    ];
    for (config, expected) in cases {
        let mut fresh = PidF32::default();
        // SAFETY: a local `PidF32` and config.
        assert_eq!(unsafe { pid_init(&mut fresh, &config) }, expected);
    }
}

#[test]
fn the_dual_controller_says_which_channel_is_bad() {
    let good = PidConfigF32::from(base());
    let bad = PidConfigF32 {
        integral_min: 1.0,
        integral_max: -1.0,
        ..good
    };
    let mut dual = DualPidF32::default();
    for (config, expected) in [
        (
            DualPidConfigF32 {
                linear: good,
                angular: bad,
            },
            PID_ERROR_INVERTED_LIMITS | PID_FIELD_INTEGRAL_MIN | PID_CHANNEL_ANGULAR,
        ),
        (
            DualPidConfigF32 {
                linear: bad,
                angular: good,
            },
            PID_ERROR_INVERTED_LIMITS | PID_FIELD_INTEGRAL_MIN,
        ),
    ] {
        // SAFETY: a local `DualPidF32` and config.
        assert_eq!(unsafe { dual_pid_init(&mut dual, &config) }, expected);
        let mut why = [0u8; 64];
        // SAFETY: a 64-byte buffer.
        let n = unsafe { pid_error_message(expected, why.as_mut_ptr().cast(), why.len()) };
        let text = std::str::from_utf8(&why[..n]).unwrap();
        assert!(text.contains("integral_min"), "{text}");
        assert_eq!(
            text.contains("angular."),
            expected & PID_CHANNEL_ANGULAR != 0
        );
    }
    // Neither loop was initialised by the failed calls.
    let (status, _) = terms(&dual.linear);
    assert_eq!(status, PID_ERROR_NOT_INITIALIZED | PID_FIELD_STORAGE);
}

#[test]
fn zeroed_null_and_misaligned_storage_is_refused() {
    let mut zeroed = PidF32::default();
    assert_eq!(update(&mut zeroed, 1.0, 0.0), 0.0);
    assert_eq!(
        terms(&zeroed).0,
        PID_ERROR_NOT_INITIALIZED | PID_FIELD_STORAGE
    );
    let gains = PidGainsF32 {
        kp: 1.0,
        ki: 0.0,
        kd: 0.0,
    };
    // SAFETY: NULL pointers are refused by contract.
    unsafe {
        assert_eq!(pid_update(std::ptr::null_mut(), 1.0, 0.0), 0.0);
        assert_eq!(
            pid_set_gains(std::ptr::null_mut(), gains),
            PID_ERROR_NULL | PID_FIELD_STORAGE
        );
        assert_eq!(
            pid_init(&mut zeroed, std::ptr::null()),
            PID_ERROR_NULL | PID_FIELD_CONFIG
        );
        let dual = dual_pid_update(
            std::ptr::null_mut(),
            PidTwistF32::default(),
            PidTwistF32::default(),
        );
        assert_eq!(dual, PidTwistF32::default());
    }
    let (pid, _) = init(base());
    let mut out = [PidTermsF32::default(); 2];
    // A `PidTermsF32` one byte into the array: misaligned.
    let misaligned = out
        .as_mut_ptr()
        .cast::<u8>()
        .wrapping_add(1)
        .cast::<PidTermsF32>();
    // SAFETY: a misaligned output pointer is refused before any access.
    let status = unsafe { pid_terms(&pid, misaligned) };
    assert_eq!(status, PID_ERROR_MISALIGNED | PID_FIELD_OUT);
    assert_eq!(out, [PidTermsF32::default(); 2]);
}

#[test]
fn a_copy_is_an_independent_controller() {
    let (mut pid, _) = init(base());
    for _ in 0..10 {
        update(&mut pid, 0.5, 0.1);
    }
    let mut copy = pid; // what `memcpy` or a struct assignment does in C
    let a = update(&mut pid, 0.5, 0.2);
    let b = update(&mut copy, 0.5, 0.2);
    assert_eq!(a, b);
    update(&mut pid, 0.5, 0.9);
    assert_ne!(terms(&pid).1, terms(&copy).1);
}

#[test]
fn config_new_fills_the_documented_defaults() {
    let gains = PidGainsF32 {
        kp: 1.0,
        ki: 2.0,
        kd: 0.0,
    };
    let c = pid_config_new(gains, 0.02, -0.5, 2.0);
    assert_eq!(c, PidConfig::new(gains.into(), 0.02, -0.5, 2.0).into());
    assert_eq!((c.integral_min, c.integral_max), (-0.5, 2.0));
    assert_eq!(c.anti_windup, PID_ANTI_WINDUP_CONDITIONAL);
    assert_eq!(c.derivative_on, PID_DERIVATIVE_ON_MEASUREMENT);
    assert_eq!((c.setpoint_weight, c.output_rate_limit), (1.0, 0.0));
}
