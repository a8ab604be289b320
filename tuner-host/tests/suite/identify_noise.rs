//! The measurement noise `identify` writes (`[noise]`), the ±2σ half widths it writes as
//! data (`[interval]`), and `tune --robust N` on the identified plant they make.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::cli::tuner_ok;
use crate::support::continuous::{self, Robot, Row, TRUTH};
use pid_nostd::Twist;
use std::path::Path;
use std::process::Command;

fn noisy_log(noise: f64, seed: u64) -> Vec<Row> {
    let mut robot = Robot::new(TRUTH, Twist::new(0.0, 0.0), seed);
    let commands = continuous::steps(60.0, seed, Twist::new(1.0, 1.0), Twist::new(0.0, 0.0));
    continuous::open_loop(
        &mut robot,
        &continuous::grid(60.0, 50.0),
        &commands,
        noise,
        seed,
    )
}

fn identify_to(dir: &Path, rows: &[Row]) -> toml::Table {
    std::fs::write(dir.join("log.csv"), continuous::csv(rows)).unwrap();
    tuner_ok(
        &[
            "identify",
            "--log",
            "log.csv",
            "--command",
            "effort",
            "--out",
            "id.toml",
        ],
        dir,
    );
    std::fs::read_to_string(dir.join("id.toml"))
        .unwrap()
        .parse()
        .unwrap()
}

fn float(table: &toml::Table, path: &[&str]) -> f64 {
    let mut v = &table[path[0]];
    for key in &path[1..] {
        v = &v[*key];
    }
    v.as_float().unwrap_or_else(|| panic!("{path:?}: {v:?}"))
}

#[test]
fn the_measurement_noise_is_written_within_ten_percent_and_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let table = identify_to(dir.path(), &noisy_log(0.01, 3));
    for channel in ["linear_std", "angular_std"] {
        let std = float(&table, &["noise", channel]);
        assert!((std / 0.01 - 1.0).abs() < 0.1, "{channel} {std}");
    }
    // Its half widths cover the truth (the intervals' own coverage is tested elsewhere).
    let k = float(&table, &["linear", "gain"]);
    let half = float(&table, &["interval", "linear", "gain"]);
    assert!(half > 0.0 && half < 0.05, "{half}");
    assert!((k - TRUTH.linear.gain).abs() < 2.0 * half, "{k} ± {half}");
    // The tuner reads the file back: the noise is on its plant.
    use tuner_host::evaluation::plants::{load, PlantName};
    let plant = load(PlantName::Fopdt, Some(&dir.path().join("id.toml"))).unwrap();
    let plant_model::AnyPlant::Fopdt(p) = plant else {
        panic!("{plant:?}")
    };
    assert_eq!(
        p.noise().linear_std,
        float(&table, &["noise", "linear_std"]) as f32
    );
}

#[test]
fn a_noise_free_log_writes_no_noise() {
    let dir = tempfile::tempdir().unwrap();
    let table = identify_to(dir.path(), &noisy_log(0.0, 4));
    assert_eq!(float(&table, &["noise", "linear_std"]), 0.0);
    assert_eq!(float(&table, &["noise", "angular_std"]), 0.0);
}

#[test]
fn robust_tuning_samples_an_identified_plant_and_refuses_one_without_intervals() {
    let dir = tempfile::tempdir().unwrap();
    identify_to(dir.path(), &noisy_log(0.01, 5));
    let tune = |config: &str, out: &str| {
        Command::new(env!("CARGO_BIN_EXE_tuner-host"))
            .args([
                "--algorithm",
                "random",
                "--budget",
                "30",
                "--plant",
                "fopdt",
                "--plant-config",
                config,
                "--robust",
                "3",
                "--out",
                out,
                "--emit",
                &format!("{out}/gains.rs"),
            ])
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let o = tune("id.toml", "robust");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // The gains file carries the plant's noise, for the firmware to rebuild it.
    let gains = std::fs::read_to_string(dir.path().join("robust/gains.rs")).unwrap();
    assert!(gains.contains("// noise.linear_std = 0.0"), "{gains}");
    // The same file without its [interval] tables: refused, naming the table.
    let text = std::fs::read_to_string(dir.path().join("id.toml")).unwrap();
    let cut: String = text
        .split("\n[")
        .filter(|t| !t.starts_with("interval."))
        .collect::<Vec<_>>()
        .join("\n[");
    std::fs::write(dir.path().join("bare.toml"), cut).unwrap();
    let o = tune("bare.toml", "bare");
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("[interval]"), "{err}");
    assert!(!dir.path().join("bare").exists());
}

#[test]
fn robust_variants_lie_within_the_intervals_and_follow_the_seed() {
    use plant_model::{AnyPlant, Fopdt, FopdtParams, SensorNoise};
    use tuner_host::evaluation::objective::variant_within;
    use tuner_host::evaluation::plants::{HalfWidths, Intervals};
    let nominal = AnyPlant::Fopdt(
        Fopdt::new(FopdtParams::default(), FopdtParams::default())
            .unwrap()
            .with_noise(SensorNoise::new(0.01, 0.02, 0))
            .unwrap(),
    );
    let half = HalfWidths {
        gain: 0.1,
        time_constant_s: 0.05,
        time_constant2_s: 0.0,
        dead_time_s: 0.01,
    };
    let intervals = Intervals {
        linear: half,
        angular: half,
    };
    let mut gains = Vec::new();
    for seed in 0..50 {
        let v = variant_within(&nominal, seed, &intervals).unwrap();
        assert_eq!(v, variant_within(&nominal, seed, &intervals).unwrap());
        let AnyPlant::Fopdt(p) = v else { panic!() };
        let (c, d) = (p.params().linear, FopdtParams::default());
        assert!((c.gain - d.gain).abs() <= 0.1 + 1e-6, "{c:?}");
        assert!((c.time_constant_s - d.time_constant_s).abs() <= 0.05 + 1e-6);
        assert!((c.dead_time_s - d.dead_time_s).abs() <= 0.01 + 1e-6);
        assert_eq!(p.noise().linear_std, 0.01);
        assert_eq!(p.noise().seed, seed);
        gains.push(c.gain);
    }
    // Spread over the interval, not stuck at the nominal.
    let (lo, hi) = gains
        .iter()
        .fold((f32::MAX, f32::MIN), |(l, h), &g| (l.min(g), h.max(g)));
    assert!(lo < 0.93 && hi > 1.07, "{lo} {hi}");
}

/// A robot whose measurement falls when its command rises (a motor wired backwards):
/// refused by name, nothing written; `--force` writes it with the refusal as a warning.
#[test]
fn a_negative_gain_is_refused_with_the_sign_to_check() {
    let mut truth = TRUTH;
    truth.angular.gain = -0.8;
    let mut robot = Robot::new(truth, Twist::new(0.0, 0.0), 6);
    let commands = continuous::steps(60.0, 6, Twist::new(1.0, 1.0), Twist::new(0.0, 0.0));
    let rows = continuous::open_loop(
        &mut robot,
        &continuous::grid(60.0, 50.0),
        &commands,
        0.002,
        6,
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("log.csv"), continuous::csv(&rows)).unwrap();
    let run = |force: bool| {
        let mut args = vec![
            "identify",
            "--log",
            "log.csv",
            "--command",
            "effort",
            "--out",
            "id.toml",
        ];
        if force {
            args.push("--force");
        }
        Command::new(env!("CARGO_BIN_EXE_tuner-host"))
            .args(&args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let o = run(false);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("channel=angular: the identified gain is -0.") && err.contains("negative"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        !err.contains("channel=linear: the identified gain"),
        "{err}"
    );
    assert!(!dir.path().join("id.toml").exists());
    let o = run(true);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stderr)
        .contains("warning: --force: channel=angular: the identified gain"));
}

/// `--routes-out`: a routes file spanning the log's speeds, which `--routes` reads.
#[test]
fn identify_suggests_routes_the_tuner_accepts() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("log.csv"),
        continuous::csv(&noisy_log(0.005, 8)),
    )
    .unwrap();
    tuner_ok(
        &[
            "identify",
            "--log",
            "log.csv",
            "--command",
            "effort",
            "--out",
            "id.toml",
            "--routes-out",
            "routes.toml",
        ],
        dir.path(),
    );
    let text = std::fs::read_to_string(dir.path().join("routes.toml")).unwrap();
    let routes = tuner_host::routes::Routes::parse(&text).unwrap();
    // The steps are uniform in ±1 through gains 0.95 and 0.8: the train route's two
    // levels span most of that, one negative and one positive on each channel.
    let train = routes.train.segments();
    assert_eq!(train.len(), 2);
    for (lo, hi, k) in [
        (train[0].linear, train[1].linear, TRUTH.linear.gain),
        (train[0].angular, train[1].angular, TRUTH.angular.gain),
    ] {
        assert!(lo < -0.5 * k as f32 && lo > -k as f32, "{text}");
        assert!(hi > 0.5 * k as f32 && hi < k as f32, "{text}");
    }
    let o = tuner_ok(
        &[
            "--plant",
            "fopdt",
            "--plant-config",
            "id.toml",
            "--routes",
            "routes.toml",
            "--algorithm",
            "random",
            "--budget",
            "20",
            "--out",
            "run",
        ],
        dir.path(),
    );
    assert!(!o.stdout.is_empty());
}
