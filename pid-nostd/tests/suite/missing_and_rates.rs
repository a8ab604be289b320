//! Issue 16, bugs 5 and 6: a missing measurement stays missing on fixed point, and a
//! sample time the scalar type would distort is refused with the nearest usable rate.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pid_nostd::{sample_time, DualPid, DualPidConfig, Gains, Pid, PidConfig, Scalar, Twist};

/// Sensor frames, some of them dropped (NaN), around a setpoint of 0.5.
const FRAMES: [f32; 8] = [0.0, 0.1, f32::NAN, 0.25, f32::NAN, f32::NAN, 0.4, 0.45];

fn config() -> PidConfig<f32> {
    PidConfig::new(Gains::new(1.0, 2.0, 0.0), 0.02, -1.0, 1.0)
}

/// The outputs of `T` fed `FRAMES` through `checked_from_f32` and `update_or_hold`.
fn outputs<T: Scalar>() -> Vec<f32> {
    let mut pid = Pid::new(config().map(T::from_f32)).unwrap();
    FRAMES
        .iter()
        .map(|&y| {
            pid.update_or_hold(T::from_f32(0.5), T::checked_from_f32(y))
                .to_f32()
        })
        .collect()
}

#[test]
fn a_dropped_frame_holds_the_output_in_float() {
    let held = outputs::<f32>();
    // The plain update holds a NaN the same way.
    let mut pid = Pid::new(config()).unwrap();
    let plain: Vec<f32> = FRAMES.iter().map(|&y| pid.update(0.5, y)).collect();
    assert_eq!(held, plain);
    assert_eq!(held[2], held[1]);
    assert_eq!((held[4], held[5]), (held[3], held[3]));
}

/// `from_f32(NaN)` is 0 on fixed point, so a NaN frame converted with it was a real
/// measurement of 0 and the output jumped; `checked_from_f32` + `update_or_hold` hold it
/// like f32 does.
#[cfg(feature = "fixed")]
#[test]
fn a_dropped_frame_holds_the_output_in_fixed_point() {
    use pid_nostd::fixed::types::I16F16;
    assert_eq!(I16F16::checked_from_f32(f32::NAN), None);
    assert_eq!(I16F16::checked_from_f32(f32::INFINITY), None);
    // A finite reading beyond the range is a (saturated) reading, not a missing one.
    assert_eq!(I16F16::checked_from_f32(1e6), Some(I16F16::MAX));
    assert_eq!(
        I16F16::checked_from_f32(-0.75),
        Some(I16F16::from_num(-0.75))
    );
    let fixed = outputs::<I16F16>();
    let float = outputs::<f32>();
    for (k, (a, b)) in fixed.iter().zip(&float).enumerate() {
        assert!((a - b).abs() < 1e-3, "frame {k}: I16F16 {a}, f32 {b}");
    }
    // Both channels of the dual controller, independently.
    let q = config().map(I16F16::from_f32);
    let mut dual = DualPid::new(DualPidConfig {
        linear: q,
        angular: q,
    })
    .unwrap();
    let r = Twist::new(I16F16::from_f32(0.5), I16F16::from_f32(0.5));
    let first = dual.update_or_hold(r, Twist::new(Some(I16F16::ZERO), Some(I16F16::ZERO)));
    let next = dual.update_or_hold(r, Twist::new(None, Some(I16F16::from_f32(0.4))));
    assert_eq!(next.linear, first.linear);
    assert_ne!(next.angular, first.angular);
}

/// Documented float behaviour: the D difference after a held sample spans two periods.
#[test]
fn after_a_held_sample_the_d_term_of_a_ramp_doubles_once() {
    let mut pid = Pid::new(PidConfig::new(
        Gains::new(0.0_f32, 0.0, 1.0),
        0.02,
        -9.0,
        9.0,
    ))
    .unwrap();
    let ramp = |k: usize| -0.01 * k as f32; // D on measurement: −dy/dt = +0.5
    let d: Vec<f32> = (0..6)
        .map(|k| pid.update(0.0, if k == 3 { f32::NAN } else { ramp(k) }))
        .collect();
    assert!((d[2] - 0.5).abs() < 1e-5, "{d:?}");
    assert_eq!(d[3], d[2]); // held
    assert!((d[4] - 1.0).abs() < 1e-5, "{d:?}"); // two periods' change over one h
    assert!((d[5] - 0.5).abs() < 1e-5, "{d:?}");
}

/// I16F16 holds 50 Hz within 0.02 % but 1 kHz only within 0.7 % and 10 kHz within 6.8 %:
/// `sample_time` refuses those and names the rate the type can run at.
#[cfg(feature = "fixed")]
#[test]
fn a_sample_time_the_type_distorts_is_refused() {
    use pid_nostd::fixed::types::{I16F16, I32F32};
    assert_eq!(sample_time::<I16F16>(0.02), Ok(I16F16::from_bits(1311)));
    for (hz, err_pct) in [(1000.0f32, 0.71f32), (10_000.0, 6.8)] {
        let err = sample_time::<I16F16>(1.0 / hz).unwrap_err();
        assert!(
            (100.0 * err.relative_error() - err_pct).abs() < 0.05,
            "{hz} Hz: {err}"
        );
        // The period it would really run at, and its rate.
        let nearest = (65_536.0 / hz).round() / 65_536.0;
        assert!((err.representable_s - nearest).abs() < 1e-9, "{err:?}");
        assert!((err.nearest_rate_hz() - 1.0 / nearest).abs() < 1e-2 * hz / 1000.0);
        let message = err.to_string();
        assert!(
            message.contains("Hz") && message.contains("sample_time_s"),
            "{message}"
        );
    }
    // Wider types and floats hold these rates.
    assert!(sample_time::<I32F32>(1.0 / 10_000.0).is_ok());
    assert_eq!(sample_time::<f32>(0.001), Ok(0.001));
    // Not a period at all: passed on for Pid::new to refuse by name.
    assert_eq!(sample_time::<f32>(0.0), Ok(0.0));
}
