//! Issue 27's table, one test per row, on logs simulated in continuous time
//! (support::continuous): each fit within K 3 %, τ 5 %, θ half a sample, or refused
//! (`refusals`) or warned with the word the issue names. `--nocapture` prints the
//! accuracy table of docs/identify.md.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::continuous::{self, Lag, Robot, Row, TRUTH};
use pid_nostd::Twist;
use tuner_host::identify::log::{Log, Topics};
use tuner_host::identify::{identify, Identification, ModelKind};

fn identify_rows(rows: &[Row]) -> (Identification, Log) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    std::fs::write(&path, continuous::csv(rows)).unwrap();
    let log = Log::read(&path, &Topics::default()).unwrap();
    (identify(&log, ModelKind::Fopdt, 0.3).unwrap(), log)
}

/// Asserts the bounds on both channels and prints the table's row.
fn assert_accurate(row: &str, id: &Identification) {
    let found = id.channels.unwrap();
    for (name, t, f) in [
        ("linear", TRUTH.linear, found.linear),
        ("angular", TRUTH.angular, found.angular),
    ] {
        let theta = f.dead_time_samples * 0.02;
        let k = 100.0 * (f.gain / t.gain - 1.0);
        let tau = 100.0 * (f.time_constant_s / t.time_constant_s - 1.0);
        let dt = 1e3 * (theta - t.dead_time_s);
        println!("| {row} | {name} | {k:+.2} % | {tau:+.2} % | {dt:+.2} ms |");
        assert!(k.abs() <= 3.0, "{row} {name}: K {k:+.2} %: {f:?}");
        assert!(tau.abs() <= 5.0, "{row} {name}: τ {tau:+.2} %: {f:?}");
        assert!(dt.abs() <= 10.0, "{row} {name}: θ {dt:+.2} ms: {f:?}");
    }
}

fn open(seconds: f64, times: &[f64], pre: Twist<f64>, noise: f64, seed: u64) -> Vec<Row> {
    let mut robot = Robot::new(TRUTH, pre, seed);
    let commands = continuous::steps(seconds, seed, Twist::new(1.0, 1.0), pre);
    continuous::open_loop(&mut robot, times, &commands, noise, seed)
}

#[test]
fn a_log_that_starts_cruising_is_fit_exactly_and_said() {
    let pre = Twist::new(0.5 / 0.95, 0.0);
    let rows = open(60.0, &continuous::grid(60.0, 50.0), pre, 0.0, 1);
    let (id, _) = identify_rows(&rows);
    assert_accurate("cruising at 0.5 m/s, noise-free", &id);
    assert!(id.refusals.is_empty(), "{:?}", id.refusals);
    assert!(
        id.warnings
            .iter()
            .any(|w| w.contains("channel=linear") && w.contains("not start at rest")),
        "{:?}",
        id.warnings
    );
    assert!(!id
        .warnings
        .iter()
        .any(|w| w.contains("channel=angular") && w.contains("rest")));
}

#[test]
fn one_noisy_first_sample_is_no_false_not_at_rest() {
    let mut rows = open(
        60.0,
        &continuous::grid(60.0, 50.0),
        Twist::new(0.0, 0.0),
        0.005,
        2,
    );
    rows[0].measured.linear = 0.05;
    let (id, _) = identify_rows(&rows);
    assert_accurate("at rest, one noisy first sample", &id);
    assert!(
        !id.warnings.iter().any(|w| w.contains("rest")),
        "{:?}",
        id.warnings
    );
}

#[test]
fn jittered_and_100_hz_logs_are_fit_at_their_own_times() {
    let mut jitter = continuous::Normal::new(9);
    let times: Vec<f64> = continuous::grid(60.0, 50.0)
        .iter()
        .enumerate()
        .map(|(k, t)| {
            if k == 0 {
                *t
            } else {
                t + 0.006 * (2.0 * (jitter.sample() * 0.4).tanh()).clamp(-1.0, 1.0)
            }
        })
        .collect();
    let rows = open(60.0, &times, Twist::new(0.0, 0.0), 0.002, 3);
    let (id, _) = identify_rows(&rows);
    assert_accurate("timestamps jittered ±6 ms", &id);
    let rows = open(
        60.0,
        &continuous::grid(60.0, 100.0),
        Twist::new(0.0, 0.0),
        0.002,
        4,
    );
    let (id, _) = identify_rows(&rows);
    assert_accurate("a 100 Hz log", &id);
    assert!((id.period_s - 0.01).abs() < 1e-6, "{}", id.period_s);
    let rows = open(
        60.0,
        &continuous::grid(60.0, 10.0),
        Twist::new(0.0, 0.0),
        0.002,
        4,
    );
    let (id, _) = identify_rows(&rows);
    assert!(
        id.warnings
            .iter()
            .any(|w| w.contains("slower than the controller")),
        "{:?}",
        id.warnings
    );
}

#[test]
fn missing_rows_are_a_gap_fit_as_segments() {
    let times: Vec<f64> = continuous::grid(60.0, 50.0)
        .into_iter()
        .filter(|t| !(20.0..25.0).contains(t))
        .collect();
    let rows = open(60.0, &times, Twist::new(0.0, 0.0), 0.002, 5);
    let (id, _) = identify_rows(&rows);
    assert_accurate("5 s of rows missing", &id);
    assert_eq!(id.segments, 2);
    assert!(
        id.warnings.iter().any(|w| w.contains("gap")),
        "{:?}",
        id.warnings
    );
}

#[test]
fn a_saturating_plant_is_warned() {
    let mut robot = Robot::new(TRUTH, Twist::new(0.0, 0.0), 6);
    robot.limit = Some(1.0);
    let commands = continuous::steps(60.0, 6, Twist::new(1.6, 0.8), Twist::new(0.0, 0.0));
    let rows = continuous::open_loop(
        &mut robot,
        &continuous::grid(60.0, 50.0),
        &commands,
        0.002,
        6,
    );
    let (id, _) = identify_rows(&rows);
    assert!(
        id.warnings
            .iter()
            .any(|w| w.contains("channel=linear") && w.contains("saturat")),
        "{:?}",
        id.warnings
    );
}

/// A PI loop at 50 Hz on the continuous robot, setpoints from `setpoint(t)`.
fn closed_loop(
    seconds: f64,
    setpoint: &dyn Fn(f64) -> Twist<f64>,
    disturbance: Option<(f64, f64)>,
    seed: u64,
) -> Vec<Row> {
    let mut robot = Robot::new(TRUTH, Twist::new(0.0, 0.0), seed);
    robot.disturbance = disturbance;
    let mut noise = continuous::Normal::new(seed ^ 7);
    let (kp, ki) = (0.8, 4.0);
    let mut integral = Twist::new(0.0, 0.0);
    continuous::grid(seconds, 50.0)
        .into_iter()
        .map(|t| {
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
            Row {
                t,
                command: u,
                measured: m,
            }
        })
        .collect()
}

#[test]
fn a_closed_loop_log_is_warned() {
    let steps = continuous::steps(60.0, 8, Twist::new(0.8, 0.8), Twist::new(0.0, 0.0));
    let rows = closed_loop(60.0, &steps, Some((0.1, 2.0)), 8);
    let (id, _) = identify_rows(&rows);
    assert!(
        id.warnings.iter().any(|w| w.contains("closed loop")) || !id.refusals.is_empty(),
        "warnings {:?} refusals {:?}",
        id.warnings,
        id.refusals
    );
    assert!(
        id.warnings.iter().any(|w| w.contains("closed loop")),
        "{:?}",
        id.warnings
    );
}

#[test]
fn an_open_loop_log_with_a_disturbance_is_not_called_closed_loop() {
    let mut robot = Robot::new(TRUTH, Twist::new(0.0, 0.0), 10);
    robot.disturbance = Some((0.1, 2.0));
    let commands = continuous::steps(60.0, 10, Twist::new(1.0, 1.0), Twist::new(0.0, 0.0));
    let rows = continuous::open_loop(
        &mut robot,
        &continuous::grid(60.0, 50.0),
        &commands,
        0.002,
        10,
    );
    let (id, _) = identify_rows(&rows);
    assert!(
        !id.warnings.iter().any(|w| w.contains("closed loop")),
        "{:?}",
        id.warnings
    );
}

#[test]
fn regulation_at_a_constant_setpoint_is_refused() {
    let rows = closed_loop(
        60.0,
        &|t| {
            Twist::new(
                if t < 0.5 { 0.0 } else { 0.3 },
                if t < 0.5 { 0.0 } else { 0.2 },
            )
        },
        Some((0.1, 2.0)),
        11,
    );
    let (id, _) = identify_rows(&rows);
    assert!(
        !id.refusals.is_empty(),
        "{:?} {:?}",
        id.fit_percent,
        id.warnings
    );
}

#[test]
fn one_step_and_a_tiny_one_is_refused() {
    let commands = |t: f64| {
        let level = if t < 10.0 {
            0.0
        } else if t < 50.0 {
            1.0
        } else {
            1.0 + 1e-9
        };
        Twist::new(level, level)
    };
    let mut robot = Robot::new(TRUTH, Twist::new(0.0, 0.0), 12);
    let rows = continuous::open_loop(
        &mut robot,
        &continuous::grid(60.0, 50.0),
        &commands,
        0.0,
        12,
    );
    let (id, _) = identify_rows(&rows);
    assert!(
        id.refusals
            .iter()
            .any(|r| r.contains("too little excitation")),
        "{:?}",
        id.refusals
    );
}

#[test]
fn a_husky_factor_at_its_search_bound_is_refused() {
    let base = plant_model::HuskyParams::default();
    let mut p = base;
    p.mass_kg *= 2.98;
    let refusals = tuner_host::identify::husky_fit::at_bound(&p, &base);
    assert!(
        refusals.iter().any(|r| r.contains("mass_kg")),
        "{refusals:?}"
    );
    p.mass_kg = base.mass_kg * 2.5;
    assert!(tuner_host::identify::husky_fit::at_bound(&p, &base).is_empty());
}

/// Each ±2σ interval covers the truth in at least 90 % of 50 noisy seeds.
#[test]
fn the_intervals_cover_the_truth() {
    let mut covered = [[0_u32; 3]; 2];
    let seeds = 50;
    for seed in 0..seeds {
        let rows = open(
            30.0,
            &continuous::grid(30.0, 50.0),
            Twist::new(0.0, 0.0),
            0.01,
            100 + seed,
        );
        let (id, _) = identify_rows(&rows);
        let (fit, std) = (id.channels.unwrap(), id.std.unwrap());
        for (c, (t, f, s)) in [
            (TRUTH.linear, fit.linear, std.linear),
            (TRUTH.angular, fit.angular, std.angular),
        ]
        .into_iter()
        .enumerate()
        {
            let inside = |truth: f64, found: f64, sd: f64| (truth - found).abs() <= 2.0 * sd;
            let Lag {
                gain,
                time_constant_s,
                dead_time_s,
            } = t;
            covered[c][0] += u32::from(inside(gain, f.gain, s.gain));
            covered[c][1] += u32::from(inside(
                time_constant_s,
                f.time_constant_s,
                s.time_constant_s,
            ));
            covered[c][2] += u32::from(inside(
                dead_time_s,
                f.dead_time_samples * 0.02,
                s.dead_time_samples * 0.02,
            ));
        }
    }
    println!(
        "coverage of ±2σ over {seeds} seeds (K, τ, θ): linear {:?}, angular {:?}",
        covered[0], covered[1]
    );
    for (c, name) in covered.iter().zip(["linear", "angular"]) {
        for (n, p) in c.iter().zip(["gain", "time constant", "dead time"]) {
            assert!(
                f64::from(*n) >= 0.9 * seeds as f64,
                "{name} {p}: {n} of {seeds}"
            );
        }
    }
}
