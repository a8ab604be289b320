//! The log readers of `tuner-host identify --log` (CSV, and MCAP: a ROS 2 bag), on any
//! bytes; the first byte picks the format. A log is refused with one line, or read onto
//! the 50 Hz grid: equally long channels of finite values, times strictly increasing by
//! one period, at least 5 s, each command changing.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;
use tuner_host::identify::log::{Log, Topics, MIN_DURATION_S, SAMPLE_TIME_S};

/// The readers take a path (the extension picks the format): one file per format and
/// process.
fn scratch(extension: &str) -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(std::env::temp_dir).join(format!(
        "evopid-fuzz-log-{}.{extension}",
        std::process::id()
    ))
}

fuzz_target!(|data: &[u8]| {
    let Some((&which, bytes)) = data.split_first() else {
        return;
    };
    let path = scratch(if which % 2 == 0 { "csv" } else { "mcap" });
    if std::fs::write(&path, bytes).is_err() {
        return;
    }
    let log = match Log::read(&path, &Topics::default()) {
        Ok(log) => log,
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "not one line: {message}");
            return;
        }
    };
    let n = log.len();
    assert!(
        n as f64 * SAMPLE_TIME_S >= MIN_DURATION_S - 1e-9,
        "{n} samples"
    );
    assert_eq!(log.t_s.len(), n);
    for channel in [&log.linear, &log.angular] {
        assert_eq!(channel.command.len(), n);
        assert_eq!(channel.measured.len(), n);
        assert!(channel
            .command
            .iter()
            .chain(&channel.measured)
            .all(|v| v.is_finite()));
        assert!(channel.command.iter().any(|&u| u != channel.command[0]));
    }
    // The grid as `Log` documents it, `t_s[k] = t_s[0] + k · 0.02` in f64: exact, not
    // within a tolerance of the spacing, which at epoch times (~1.7·10⁹ s, an f64 step
    // of 2.4·10⁻⁷ s) no f64 grid can hold (found by the 30-minute run: this assertion's
    // former 10⁻⁹ tolerance on successive differences, not the reader, was wrong).
    let t0 = log.t_s[0];
    for (k, &t) in log.t_s.iter().enumerate() {
        assert_eq!(
            t,
            t0 + k as f64 * SAMPLE_TIME_S,
            "sample {k} not on the grid"
        );
    }
});
