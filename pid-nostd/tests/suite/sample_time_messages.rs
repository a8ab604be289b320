//! What `sample_time`'s refusal tells the user: a period the type can hold approximately
//! names that period and its rate; a period that rounds to nothing says so, and offers
//! no rate to run at (there is none: the period would be 0 s).
#![cfg(feature = "fixed")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pid_nostd::fixed::types::I16F16;
use pid_nostd::sample_time;

#[test]
fn a_period_under_half_an_lsb_is_said_to_round_to_zero() {
    // I16F16's step is 2^-16 s ≈ 15.3 µs: 1 µs (1 MHz) rounds to 0.
    let err = sample_time::<I16F16>(1.0e-6).unwrap_err();
    assert_eq!(err.representable_s, 0.0);
    let message = err.to_string();
    assert!(message.contains("rounds to 0"), "{message}");
    assert!(
        !message.contains("nearest representable period") && !message.contains("Hz"),
        "a period of 0 s has no rate to run at: {message}"
    );
}

#[test]
fn a_period_one_lsb_long_names_its_rate() {
    // The smallest period the type holds: 2^-16 s, asked for as 20 µs (31 % off).
    let err = sample_time::<I16F16>(20.0e-6).unwrap_err();
    let lsb_s = 1.0 / 65_536.0;
    assert_eq!(err.representable_s, lsb_s);
    let message = err.to_string();
    assert!(
        message.contains("nearest representable period") && message.contains("65536.000 Hz"),
        "{message}"
    );
    assert!(!message.contains("rounds to 0"), "{message}");
}
