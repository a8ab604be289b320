//! Status codes: what went wrong, and with which field.
//!
//! A code is `0` (`PID_OK`) or the sum of a kind (`PID_ERROR_*`, bits 8–11), the field it
//! names (`PID_FIELD_*`, bits 0–7) and, for the dual controller, `PID_CHANNEL_ANGULAR`
//! (bit 12) when the angular configuration is the bad one:
//!
//! ```c
//! int32_t status = dual_pid_init(&pid, &GAINS_CONFIG);
//! if ((status & PID_ERROR_FIELD_MASK) == PID_FIELD_KI) { /* a bad ki */ }
//! ```
//!
//! [`pid_error_message`] spells a code out (`angular.ki is not finite`).
#![allow(unsafe_code)] // `#[no_mangle]` and the C buffer of `pid_error_message`.

use crate::storage::{self, Refused};
use pid_nostd::ConfigError;

/// Success.
pub const PID_OK: i32 = 0;

/// The bits of a status code that hold its kind (`PID_ERROR_*`).
pub const PID_ERROR_KIND_MASK: i32 = 0x0F00;
/// The value of the named field is NaN or infinite.
pub const PID_ERROR_NON_FINITE: i32 = 0x0100;
/// The named field must be greater than zero.
pub const PID_ERROR_NOT_POSITIVE: i32 = 0x0200;
/// The named gain or time constant must not be negative.
pub const PID_ERROR_NEGATIVE: i32 = 0x0300;
/// The named minimum is above its maximum (`output_min` or `integral_min`).
pub const PID_ERROR_INVERTED_LIMITS: i32 = 0x0400;
/// A coefficient computed from the named field does not fit the number type.
pub const PID_ERROR_OVERFLOW: i32 = 0x0500;
/// A coefficient computed from the named field is positive but rounds to zero in the number
/// type, so its feature would do nothing (in `float` only for a coefficient below the
/// smallest `float`, about 1.4e-45).
pub const PID_ERROR_VANISHES: i32 = 0x0A00;
/// A coefficient computed from the named field is more than 5 % off its exact value in the
/// number type (fixed point only; `float` never reports it).
pub const PID_ERROR_IMPRECISE: i32 = 0x0B00;
/// The configuration was refused for a reason this version of the C API has no code for
/// (the Rust `ConfigError` is non-exhaustive); the field bits still name the field.
pub const PID_ERROR_OTHER: i32 = 0x0C00;
/// The named field holds no value of its enumeration (`anti_windup`, `derivative_on`), or
/// no preset has the given name (`PID_FIELD_PRESET`).
pub const PID_ERROR_UNKNOWN_VALUE: i32 = 0x0600;
/// The named pointer argument is NULL.
pub const PID_ERROR_NULL: i32 = 0x0700;
/// The named pointer argument is not aligned for its type.
pub const PID_ERROR_MISALIGNED: i32 = 0x0800;
/// The named storage was never initialised (or holds another type).
pub const PID_ERROR_NOT_INITIALIZED: i32 = 0x0900;

/// The bits of a status code that name the field (`PID_FIELD_*`).
pub const PID_ERROR_FIELD_MASK: i32 = 0x00FF;
/// `gains.kp`.
pub const PID_FIELD_KP: i32 = 1;
/// `gains.ki`.
pub const PID_FIELD_KI: i32 = 2;
/// `gains.kd` (also a `kd` too large for the derivative coefficient).
pub const PID_FIELD_KD: i32 = 3;
/// `sample_time_s`.
pub const PID_FIELD_SAMPLE_TIME_S: i32 = 4;
/// `output_min` (for `PID_ERROR_INVERTED_LIMITS`: `output_min > output_max`).
pub const PID_FIELD_OUTPUT_MIN: i32 = 5;
/// `output_max`.
pub const PID_FIELD_OUTPUT_MAX: i32 = 6;
/// `integral_min` (for `PID_ERROR_INVERTED_LIMITS`: `integral_min > integral_max`).
pub const PID_FIELD_INTEGRAL_MIN: i32 = 7;
/// `integral_max`.
pub const PID_FIELD_INTEGRAL_MAX: i32 = 8;
/// `anti_windup`.
pub const PID_FIELD_ANTI_WINDUP: i32 = 9;
/// `tracking_time_s`.
pub const PID_FIELD_TRACKING_TIME_S: i32 = 10;
/// `derivative_on`.
pub const PID_FIELD_DERIVATIVE_ON: i32 = 11;
/// `derivative_filter_s`.
pub const PID_FIELD_DERIVATIVE_FILTER_S: i32 = 12;
/// `setpoint_weight`.
pub const PID_FIELD_SETPOINT_WEIGHT: i32 = 13;
/// `feed_forward`.
pub const PID_FIELD_FEED_FORWARD: i32 = 14;
/// `output_rate_limit`.
pub const PID_FIELD_OUTPUT_RATE_LIMIT: i32 = 15;
/// The integral after a gain change (`pid_set_gains`) would not be finite.
pub const PID_FIELD_INTEGRAL: i32 = 16;
/// The controller or plant storage argument.
pub const PID_FIELD_STORAGE: i32 = 17;
/// The configuration pointer argument.
pub const PID_FIELD_CONFIG: i32 = 18;
/// The output pointer argument (e.g. of `pid_terms`).
pub const PID_FIELD_OUT: i32 = 19;
/// The preset name of `pid_plant_init`.
pub const PID_FIELD_PRESET: i32 = 20;
/// The parameter words of `pid_plant_init_words` (`GAINS_PLANT_PARAMS`).
pub const PID_FIELD_PLANT_PARAMS: i32 = 21;
/// The route selector of `pid_route_init` and `pid_route_init_words` (`PID_ROUTE_TRAIN`,
/// `PID_ROUTE_TEST`).
pub const PID_FIELD_ROUTE: i32 = 22;
/// The route words of `pid_route_init_words` (`GAINS_ROUTES`).
pub const PID_FIELD_ROUTES: i32 = 23;
/// A field this version cannot name (a newer `pid-nostd` reported it).
pub const PID_FIELD_UNKNOWN: i32 = 0xFF;

/// Set in a code of the dual controller when the angular loop's configuration is bad.
pub const PID_CHANNEL_ANGULAR: i32 = 0x1000;

/// The fields, by code, as C and `pid-nostd` name them.
const FIELDS: [(i32, &str); 23] = [
    (PID_FIELD_KP, "kp"),
    (PID_FIELD_KI, "ki"),
    (PID_FIELD_KD, "kd"),
    (PID_FIELD_SAMPLE_TIME_S, "sample_time_s"),
    (PID_FIELD_OUTPUT_MIN, "output_min"),
    (PID_FIELD_OUTPUT_MAX, "output_max"),
    (PID_FIELD_INTEGRAL_MIN, "integral_min"),
    (PID_FIELD_INTEGRAL_MAX, "integral_max"),
    (PID_FIELD_ANTI_WINDUP, "anti_windup"),
    (PID_FIELD_TRACKING_TIME_S, "tracking_time_s"),
    (PID_FIELD_DERIVATIVE_ON, "derivative_on"),
    (PID_FIELD_DERIVATIVE_FILTER_S, "derivative_filter_s"),
    (PID_FIELD_SETPOINT_WEIGHT, "setpoint_weight"),
    (PID_FIELD_FEED_FORWARD, "feed_forward"),
    (PID_FIELD_OUTPUT_RATE_LIMIT, "output_rate_limit"),
    (PID_FIELD_INTEGRAL, "integral after the gain change"),
    (PID_FIELD_STORAGE, "storage"),
    (PID_FIELD_CONFIG, "config"),
    (PID_FIELD_OUT, "out"),
    (PID_FIELD_PRESET, "preset"),
    (PID_FIELD_PLANT_PARAMS, "plant_params"),
    (PID_FIELD_ROUTE, "route"),
    (PID_FIELD_ROUTES, "routes"),
];

/// The field code of a name `pid-nostd` reports.
fn field_of(name: &str) -> i32 {
    match name {
        "output_min > output_max" => PID_FIELD_OUTPUT_MIN,
        "integral_min > integral_max" => PID_FIELD_INTEGRAL_MIN,
        // Coefficients of fixed point; f32 never reports them.
        "kd / (derivative_filter_s + sample_time_s)" => PID_FIELD_KD,
        "sample_time_s / tracking_time_s" => PID_FIELD_TRACKING_TIME_S,
        "output_rate_limit * sample_time_s" => PID_FIELD_OUTPUT_RATE_LIMIT,
        _ => FIELDS
            .iter()
            .find(|(_, n)| *n == name)
            .map_or(PID_FIELD_UNKNOWN, |(code, _)| *code),
    }
}

/// The status code of a configuration error.
pub(crate) fn config_error(error: ConfigError) -> i32 {
    let (kind, name) = match error {
        ConfigError::NonFinite(n) => (PID_ERROR_NON_FINITE, n),
        ConfigError::NotPositive(n) => (PID_ERROR_NOT_POSITIVE, n),
        ConfigError::Negative(n) => (PID_ERROR_NEGATIVE, n),
        ConfigError::InvertedLimits(n) => (PID_ERROR_INVERTED_LIMITS, n),
        ConfigError::Overflow(n) => (PID_ERROR_OVERFLOW, n),
        ConfigError::Vanishes(n) => (PID_ERROR_VANISHES, n),
        ConfigError::Imprecise(n) => (PID_ERROR_IMPRECISE, n),
        // `ConfigError` is non-exhaustive: a reason added later still names its field.
        other => (PID_ERROR_OTHER, other.field()),
    };
    kind | field_of(name)
}

/// The status code of a refused pointer argument.
pub(crate) fn refused(refused: Refused, field: i32) -> i32 {
    field
        | match refused {
            Refused::Null => PID_ERROR_NULL,
            Refused::Misaligned => PID_ERROR_MISALIGNED,
            Refused::NotInitialized => PID_ERROR_NOT_INITIALIZED,
        }
}

/// 0 for `Ok`, else the code.
pub(crate) fn status(result: Result<(), i32>) -> i32 {
    match result {
        Ok(()) => PID_OK,
        Err(code) => code,
    }
}

/// The parts of the message for `code`.
fn message_parts(code: i32) -> [&'static str; 4] {
    if code == PID_OK {
        return ["ok", "", "", ""];
    }
    let channel = if code & PID_CHANNEL_ANGULAR != 0 {
        "angular."
    } else {
        ""
    };
    let field = FIELDS
        .iter()
        .find(|(c, _)| *c == code & PID_ERROR_FIELD_MASK)
        .map_or("unknown field", |(_, name)| name);
    let (before, after) = match code & PID_ERROR_KIND_MASK {
        PID_ERROR_NON_FINITE => ("", " is not finite"),
        PID_ERROR_NOT_POSITIVE => ("", " must be greater than zero"),
        PID_ERROR_NEGATIVE => ("", " must not be negative"),
        PID_ERROR_INVERTED_LIMITS => ("inverted limits: ", " is above its maximum"),
        PID_ERROR_OVERFLOW => ("", " does not fit the number type"),
        PID_ERROR_UNKNOWN_VALUE => ("", " has an unknown value"),
        PID_ERROR_NULL => ("", " is NULL"),
        PID_ERROR_MISALIGNED => ("", " is not aligned for its type"),
        PID_ERROR_NOT_INITIALIZED => ("", " was not initialised"),
        PID_ERROR_VANISHES => ("", " rounds to zero in the number type"),
        PID_ERROR_IMPRECISE => ("", " is more than 5 % off in the number type"),
        PID_ERROR_OTHER => ("", " was refused"),
        _ => ("unknown error code for ", ""),
    };
    [before, channel, field, after]
}

/// Writes the message of a status code (e.g. `angular.ki is not finite`) into `buf`, as
/// `snprintf` would: at most `capacity − 1` bytes and a NUL. Returns the length of the
/// whole message, so a return value `>= capacity` means it was cut. 64 bytes hold every
/// message. `buf` may be NULL when `capacity` is 0 (to ask for the length).
///
/// # Safety
/// `buf` is NULL or valid for writes of `capacity` bytes.
#[no_mangle]
pub unsafe extern "C" fn pid_error_message(
    code: i32,
    buf: *mut core::ffi::c_char,
    capacity: usize,
) -> usize {
    // SAFETY: the caller's contract is `write_c_text`'s; `c_char` and `u8` have the same
    // size and alignment.
    unsafe { storage::write_c_text(buf.cast::<u8>(), capacity, &message_parts(code)) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::prelude::rust_2021::*;

    fn message(code: i32) -> String {
        let mut buf = [0u8; 64];
        // SAFETY: a 64-byte buffer.
        let n = unsafe { pid_error_message(code, buf.as_mut_ptr().cast(), buf.len()) };
        assert!(n < buf.len(), "every message fits 64 bytes");
        String::from_utf8(buf[..n].to_vec()).expect("UTF-8")
    }

    #[test]
    fn every_config_error_names_its_field() {
        let code = config_error(ConfigError::NonFinite("ki")) | PID_CHANNEL_ANGULAR;
        assert_eq!(code & PID_ERROR_FIELD_MASK, PID_FIELD_KI);
        assert_eq!(message(code), "angular.ki is not finite");
        let code = config_error(ConfigError::InvertedLimits("output_min > output_max"));
        assert_eq!(
            message(code),
            "inverted limits: output_min is above its maximum"
        );
        assert_eq!(
            message(config_error(ConfigError::NotPositive("sample_time_s"))),
            "sample_time_s must be greater than zero"
        );
        assert_eq!(
            config_error(ConfigError::Negative("a field of the future")) & PID_ERROR_FIELD_MASK,
            PID_FIELD_UNKNOWN
        );
    }

    #[test]
    fn a_short_buffer_gets_a_terminated_prefix_and_the_full_length() {
        let code = PID_ERROR_NULL | PID_FIELD_STORAGE;
        let mut buf = [0xffu8; 5];
        // SAFETY: a 5-byte buffer.
        let n = unsafe { pid_error_message(code, buf.as_mut_ptr().cast(), buf.len()) };
        assert_eq!(n, "storage is NULL".len());
        assert_eq!(&buf, b"stor\0");
        // SAFETY: NULL with capacity 0 only asks for the length.
        let length = unsafe { pid_error_message(code, core::ptr::null_mut(), 0) };
        assert_eq!(length, n);
    }
}
