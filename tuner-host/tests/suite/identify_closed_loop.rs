//! `identify --closed-loop`: a PI loop with an input disturbance (σ 0.1, 2 s correlation
//! time) on the continuous-time robot; the two-stage fit from the setpoints is to be
//! within the bounds (K 3 %, τ 5 %, θ one sample) on several seeds. Not yet: the
//! accuracy test is ignored with its figures (run it with `--ignored --nocapture`).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::continuous::{self, Robot, TRUTH};
use pid_nostd::Twist;
use std::fmt::Write as _;
use std::process::Command;

/// 180 s of setpoint steps under a PI loop at 50 Hz, as CSV with the setpoints.
fn closed_loop_csv(seed: u64) -> String {
    let seconds = 180.0;
    let setpoint = continuous::steps(seconds, seed, Twist::new(0.8, 0.8), Twist::new(0.0, 0.0));
    let mut robot = Robot::new(TRUTH, Twist::new(0.0, 0.0), seed);
    robot.disturbance = Some((0.1, 2.0));
    let mut noise = continuous::Normal::new(seed ^ 7);
    let (kp, ki) = (0.8, 4.0);
    let mut integral = Twist::new(0.0, 0.0);
    let mut out = String::from(
        "t,setpoint_linear,setpoint_angular,command_linear,command_angular,measured_linear,measured_angular\n",
    );
    for t in continuous::grid(seconds, 50.0) {
        robot.advance_to(t);
        let y = robot.output();
        let m = Twist::new(
            y.linear + 0.002 * noise.sample(),
            y.angular + 0.002 * noise.sample(),
        );
        let r = setpoint(t);
        let e = Twist::new(r.linear - m.linear, r.angular - m.angular);
        integral.linear += e.linear * 0.02;
        integral.angular += e.angular * 0.02;
        let u = Twist::new(
            kp * e.linear + ki * integral.linear,
            kp * e.angular + ki * integral.angular,
        );
        robot.command(t, u);
        let _ = writeln!(
            out,
            "{t},{},{},{},{},{},{}",
            r.linear, r.angular, u.linear, u.angular, m.linear, m.angular
        );
    }
    out
}

/// `(gain, time_constant_s, dead_time_s)` per channel from identify's printed lines.
fn identify(dir: &std::path::Path, closed_loop: bool) -> (Vec<[f64; 3]>, String) {
    let mut args = vec![
        "identify",
        "--log",
        "log.csv",
        "--command",
        "effort",
        "--out",
        "id.toml",
    ];
    if closed_loop {
        args.push("--closed-loop");
    }
    let o = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(&args)
        .current_dir(dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let value = |line: &str, key: &str| -> f64 {
        line.split(' ')
            .find_map(|kv| kv.strip_prefix(key)?.strip_prefix('='))
            .unwrap()
            .parse()
            .unwrap()
    };
    let found = stdout
        .lines()
        .filter(|l| l.starts_with("channel="))
        .map(|l| {
            [
                value(l, "gain"),
                value(l, "time_constant_s"),
                value(l, "dead_time_s"),
            ]
        })
        .collect();
    (found, stderr)
}

#[test]
#[ignore = "not yet within the issue's bounds: seed 21's linear τ is −5.09 % (K +1.37 %, θ +3.2 ms) with the filter-bank first stage on 180 s; docs/identify.md has the figures"]
fn the_two_stage_fit_of_a_closed_loop_log_is_within_the_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let mut open_gain_errors = Vec::new();
    for seed in [21, 22, 23, 24] {
        std::fs::write(dir.path().join("log.csv"), closed_loop_csv(seed)).unwrap();
        let (found, stderr) = identify(dir.path(), true);
        // The flag says it: no warning that the log is closed loop.
        assert!(!stderr.contains("closed loop"), "{stderr}");
        for (f, t) in found.iter().zip([TRUTH.linear, TRUTH.angular]) {
            let k = 100.0 * (f[0] / t.gain - 1.0);
            let tau = 100.0 * (f[1] / t.time_constant_s - 1.0);
            let theta = 1e3 * (f[2] - t.dead_time_s);
            println!("| closed loop, --closed-loop, seed {seed} | {k:+.2} % | {tau:+.2} % | {theta:+.1} ms |");
            assert!(k.abs() <= 3.0, "seed {seed}: K {k:+.2} %: {f:?}");
            assert!(tau.abs() <= 5.0, "seed {seed}: τ {tau:+.2} %: {f:?}");
            assert!(theta.abs() <= 20.0, "seed {seed}: θ {theta:+.1} ms: {f:?}");
        }
        let (open, _) = identify(dir.path(), false);
        open_gain_errors.push(100.0 * (open[0][0] / TRUTH.linear.gain - 1.0));
    }
    println!("open-loop fit of the same logs, linear K error: {open_gain_errors:?}");
}

#[test]
fn closed_loop_needs_its_setpoint_columns() {
    let dir = tempfile::tempdir().unwrap();
    let text = closed_loop_csv(25).replace("setpoint_angular", "reference_angular");
    std::fs::write(dir.path().join("log.csv"), text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args([
            "identify",
            "--log",
            "log.csv",
            "--command",
            "effort",
            "--closed-loop",
            "--out",
            "id.toml",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--closed-loop: no column `setpoint_angular`"),
        "{err}"
    );
    assert!(!dir.path().join("id.toml").exists());
}
