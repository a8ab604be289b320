//! Every invalid configuration is refused with an error naming the field at fault.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use pid_nostd::{AntiWindup, ConfigError, DualPid, DualPidConfig, Gains, Pid, PidConfig};

const GOOD: PidConfig<f32> = PidConfig::new(Gains::new(1.0, 0.5, 0.01), 0.02, -1.0, 1.0);

fn refused(config: PidConfig<f32>) -> ConfigError {
    Pid::new(config).expect_err("configuration should be refused")
}

#[test]
fn the_defaults_are_valid() {
    assert!(Pid::new(GOOD).is_ok());
    // min == max pins the output: valid.
    let pinned = PidConfig {
        output_min: 0.3,
        output_max: 0.3,
        ..GOOD
    };
    let mut pid = Pid::new(pinned).unwrap();
    assert_eq!(pid.update(10.0, -10.0), 0.3);
}

#[test]
fn each_invalid_field_is_named() {
    use ConfigError::*;
    let g = GOOD.gains;
    let cases: [(PidConfig<f32>, ConfigError); 24] = [
        (
            PidConfig {
                gains: Gains { kp: -1.0, ..g },
                ..GOOD
            },
            Negative("kp"),
        ),
        (
            PidConfig {
                gains: Gains { ki: -1e-9, ..g },
                ..GOOD
            },
            Negative("ki"),
        ),
        (
            PidConfig {
                gains: Gains { kd: -0.1, ..g },
                ..GOOD
            },
            Negative("kd"),
        ),
        (
            PidConfig {
                gains: Gains { kp: f32::NAN, ..g },
                ..GOOD
            },
            NonFinite("kp"),
        ),
        (
            PidConfig {
                gains: Gains {
                    ki: f32::INFINITY,
                    ..g
                },
                ..GOOD
            },
            NonFinite("ki"),
        ),
        (
            PidConfig {
                gains: Gains {
                    kd: f32::NEG_INFINITY,
                    ..g
                },
                ..GOOD
            },
            NonFinite("kd"),
        ),
        (
            PidConfig {
                sample_time_s: 0.0,
                ..GOOD
            },
            NotPositive("sample_time_s"),
        ),
        (
            PidConfig {
                sample_time_s: -0.02,
                ..GOOD
            },
            NotPositive("sample_time_s"),
        ),
        (
            PidConfig {
                sample_time_s: f32::NAN,
                ..GOOD
            },
            NonFinite("sample_time_s"),
        ),
        (
            PidConfig {
                output_min: 2.0,
                ..GOOD
            },
            InvertedLimits("output_min > output_max"),
        ),
        (
            PidConfig {
                output_min: f32::NAN,
                ..GOOD
            },
            NonFinite("output_min"),
        ),
        (
            PidConfig {
                output_max: f32::INFINITY,
                ..GOOD
            },
            NonFinite("output_max"),
        ),
        (
            PidConfig {
                integral_max: -2.0,
                ..GOOD
            },
            InvertedLimits("integral_min > integral_max"),
        ),
        (
            PidConfig {
                integral_min: f32::NEG_INFINITY,
                ..GOOD
            },
            NonFinite("integral_min"),
        ),
        (
            PidConfig {
                integral_max: f32::NAN,
                ..GOOD
            },
            NonFinite("integral_max"),
        ),
        (
            PidConfig {
                derivative_filter_s: -0.01,
                ..GOOD
            },
            Negative("derivative_filter_s"),
        ),
        (
            PidConfig {
                derivative_filter_s: f32::NAN,
                ..GOOD
            },
            NonFinite("derivative_filter_s"),
        ),
        (
            PidConfig {
                setpoint_weight: f32::NAN,
                ..GOOD
            },
            NonFinite("setpoint_weight"),
        ),
        (
            PidConfig {
                feed_forward: f32::INFINITY,
                ..GOOD
            },
            NonFinite("feed_forward"),
        ),
        (
            PidConfig {
                output_rate_limit: Some(0.0),
                ..GOOD
            },
            NotPositive("output_rate_limit"),
        ),
        (
            PidConfig {
                output_rate_limit: Some(-1.0),
                ..GOOD
            },
            NotPositive("output_rate_limit"),
        ),
        (
            PidConfig {
                output_rate_limit: Some(f32::NAN),
                ..GOOD
            },
            NonFinite("output_rate_limit"),
        ),
        (
            PidConfig {
                anti_windup: AntiWindup::BackCalculation {
                    tracking_time_s: 0.0,
                },
                ..GOOD
            },
            NotPositive("tracking_time_s"),
        ),
        (
            PidConfig {
                anti_windup: AntiWindup::BackCalculation {
                    tracking_time_s: f32::NAN,
                },
                ..GOOD
            },
            NonFinite("tracking_time_s"),
        ),
    ];
    for (config, expected) in cases {
        assert_eq!(refused(config), expected, "{config:?}");
    }
}

#[test]
fn messages_name_the_field() {
    let message = |config| refused(config).to_string();
    assert_eq!(
        message(PidConfig {
            sample_time_s: 0.0,
            ..GOOD
        }),
        "sample_time_s must be greater than zero"
    );
    assert_eq!(
        message(PidConfig {
            gains: Gains::new(-1.0, 0.0, 0.0),
            ..GOOD
        }),
        "kp must not be negative"
    );
    assert_eq!(
        message(PidConfig {
            feed_forward: f32::NAN,
            ..GOOD
        }),
        "feed_forward is not finite"
    );
    assert_eq!(
        message(PidConfig {
            output_min: 5.0,
            ..GOOD
        }),
        "inverted limits: output_min > output_max"
    );
    // Usable as a boxed error by host code.
    let boxed: Box<dyn std::error::Error> = Box::new(ConfigError::NonFinite("kp"));
    assert_eq!(boxed.to_string(), "kp is not finite");
}

#[test]
fn f64_is_validated_the_same_way() {
    let config = PidConfig::new(Gains::new(1.0f64, 0.0, 0.0), 0.02, 1.0, -1.0);
    assert_eq!(
        Pid::new(config).err(),
        Some(ConfigError::InvertedLimits("output_min > output_max"))
    );
}

#[test]
fn set_gains_refuses_bad_gains_and_changes_nothing() {
    let mut pid = Pid::new(GOOD).unwrap();
    let mut twin = Pid::new(GOOD).unwrap();
    pid.update(0.5, 0.1);
    twin.update(0.5, 0.1);
    for (gains, expected) in [
        (Gains::new(-1.0, 0.0, 0.0), ConfigError::Negative("kp")),
        (Gains::new(1.0, f32::NAN, 0.0), ConfigError::NonFinite("ki")),
        (
            Gains::new(1.0, 0.0, f32::INFINITY),
            ConfigError::NonFinite("kd"),
        ),
    ] {
        assert_eq!(pid.set_gains(gains), Err(expected));
    }
    assert_eq!(pid.terms(), twin.terms());
    assert_eq!(pid.update(0.5, 0.2), twin.update(0.5, 0.2));
}

#[test]
fn dual_reports_the_first_bad_channel() {
    let bad = PidConfig {
        sample_time_s: -1.0,
        ..GOOD
    };
    let worse = PidConfig {
        output_max: f32::NAN,
        ..GOOD
    };
    let dual = |linear, angular| DualPid::new(DualPidConfig { linear, angular }).err();
    assert_eq!(dual(GOOD, GOOD), None);
    assert_eq!(
        dual(GOOD, bad),
        Some(ConfigError::NotPositive("sample_time_s"))
    );
    assert_eq!(dual(worse, bad), Some(ConfigError::NonFinite("output_max")));
}
