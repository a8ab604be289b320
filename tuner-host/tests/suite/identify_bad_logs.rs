//! Bad logs (SPEC §7): each is refused with one line that names the problem — the missing
//! column, the line of a non-finite value or of a time that does not increase, a log
//! under 5 s, a channel whose command never changes.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use std::fmt::Write as _;
use tuner_host::identify::log::{Log, Topics};
use tuner_host::identify::{identify, ModelKind};

/// A good 8 s log as CSV rows (`t,command_linear,...`), then `edit` applied to it.
fn log_text(seconds: f64, edit: impl Fn(usize, &mut [String; 5])) -> String {
    let mut s = String::from("t,command_linear,command_angular,measured_linear,measured_angular\n");
    let n = (seconds / 0.02).round() as usize;
    for k in 0..n {
        let step = if (k / 50) % 2 == 0 { 0.5 } else { -0.5 };
        let mut row = [
            format!("{}", k as f64 * 0.02),
            format!("{step}"),
            format!("{}", -step),
            format!("{}", 0.1 * k as f64 / n as f64),
            "0".to_string(),
        ];
        edit(k, &mut row);
        let _ = writeln!(s, "{}", row.join(","));
    }
    s
}

fn error_of(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.csv");
    std::fs::write(&path, text).unwrap();
    let err = Log::read(&path, &Topics::default()).unwrap_err().message;
    assert!(!err.contains('\n'), "one line: {err}");
    assert!(err.contains("robot.csv"), "names the file: {err}");
    err
}

#[test]
fn a_good_log_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.csv");
    std::fs::write(&path, log_text(8.0, |_, _| {})).unwrap();
    assert_eq!(Log::read(&path, &Topics::default()).unwrap().len(), 400);
}

#[test]
fn a_missing_column_is_named() {
    let text = log_text(8.0, |_, _| {}).replacen("measured_angular", "yaw_rate", 1);
    let err = error_of(&text);
    assert!(err.contains("no column `measured_angular`"), "{err}");
    assert!(err.contains("yaw_rate"), "lists what the header has: {err}");
}

#[test]
fn a_non_finite_value_names_its_line_and_column() {
    for bad in ["nan", "inf", "", "fast"] {
        // Data row 100 is line 102 of the file (the header is line 1).
        let err = error_of(&log_text(8.0, |k, row| {
            if k == 100 {
                row[3] = bad.to_string();
            }
        }));
        assert!(
            err.contains("line 102") && err.contains("measured_linear"),
            "{bad}: {err}"
        );
    }
}

#[test]
fn a_time_that_does_not_increase_names_its_line() {
    let err = error_of(&log_text(8.0, |k, row| {
        if k == 200 {
            row[0] = "3.98".to_string(); // the same t as the row before
        }
    }));
    assert!(
        err.contains("line 202") && err.contains("does not increase"),
        "{err}"
    );
}

#[test]
fn a_log_under_five_seconds_is_refused() {
    // 245 samples span 244 periods: 4.88 s.
    let err = error_of(&log_text(4.9, |_, _| {}));
    assert!(
        err.contains("4.88 s") && err.contains("at least 5 s"),
        "{err}"
    );
}

#[test]
fn five_seconds_means_the_span_of_the_samples_not_their_count() {
    // 250 samples at 50 Hz run from t = 0 to t = 4.98 s: short by one period.
    let err = error_of(&log_text(5.0, |_, _| {}));
    assert!(err.contains("4.98 s"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.csv");
    std::fs::write(&path, log_text(5.02, |_, _| {})).unwrap();
    assert_eq!(Log::read(&path, &Topics::default()).unwrap().len(), 251);
}

#[test]
fn times_in_milliseconds_or_microseconds_are_refused_before_resampling() {
    for (scale, spacing) in [(1e3, "20"), (1e6, "20000")] {
        let err = error_of(&log_text(8.0, |k, row| {
            row[0] = format!("{}", k as f64 * 0.02 * scale);
        }));
        assert!(
            err.contains(&format!("median spacing of the measurements is {spacing}"))
                && err.contains("is `t` in seconds?"),
            "{scale}: {err}"
        );
    }
    // One wild time at the end: the spacing is a 50 Hz log's, the span is a month.
    let err = error_of(&log_text(8.0, |k, row| {
        if k == 399 {
            row[0] = "2.6e6".to_string();
        }
    }));
    assert!(
        err.contains("over 24 h") && err.contains("is `t` in seconds?"),
        "{err}"
    );
}

/// `identify`'s error on the CSV `text` (the log itself reads).
fn identify_error_of(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("robot.csv");
    std::fs::write(&path, text).unwrap();
    let log = Log::read(&path, &Topics::default()).unwrap();
    let err = identify(&log, ModelKind::Fopdt, 0.3).unwrap_err().message;
    assert!(!err.contains('\n'), "one line: {err}");
    err
}

#[test]
fn each_part_of_the_log_needs_excitation_on_each_channel() {
    // The linear command stops changing at 62.5 %: the held-out last 30 % has none there.
    let err = identify_error_of(&log_text(8.0, |k, row| {
        if k >= 250 {
            row[1] = "0.5".to_string();
        }
    }));
    assert!(
        err.contains("command_linear never changes in the held-out part")
            && err.contains("--validation 0.3"),
        "{err}"
    );
    // The angular command only moves at the end: none in the estimation part.
    let err = identify_error_of(&log_text(8.0, |k, row| {
        if k < 360 {
            row[2] = "0".to_string();
        }
    }));
    assert!(
        err.contains("command_angular never changes in the estimation part"),
        "{err}"
    );
}

#[test]
fn a_constant_held_out_measurement_is_an_error_not_an_infinite_fit() {
    // Steps everywhere, but the angular measurement is 0 throughout: fit_percent would be
    // 0/0 (or -inf for any non-zero simulation).
    let err = identify_error_of(&log_text(8.0, |k, row| {
        let y = 0.2 * (k as f64 * 0.1).sin();
        row[3] = format!("{y}");
    }));
    assert!(
        err.contains("measured_angular does not vary in the held-out part")
            && err.contains("fit_percent"),
        "{err}"
    );
}

#[test]
fn a_channel_without_excitation_is_named() {
    let err = error_of(&log_text(8.0, |_, row| row[2] = "0.3".to_string()));
    assert!(err.contains("command_angular never changes"), "{err}");
    assert!(err.contains("no excitation"), "{err}");
}
