//! `tuner-host ros2 excite` and `ros2 tune --init simc` end to end over DDS on this
//! machine: a lockstep `ros2 robot` serving a known FOPDT plant, the step test run on it,
//! identified, and the PLANT.toml used. Each test on its own ROS domain, every child
//! killed when it ends.
#![cfg(all(feature = "ros2", unix))]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Mutex, MutexGuard};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

const BIN: &str = env!("CARGO_BIN_EXE_tuner-host");

/// A child process killed on drop, so a failing test leaves no robot running.
struct Process(Child);

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The plant the robot serves: linear K 0.95, τ 0.25 s, θ 70 ms; angular K 0.80, τ
/// 0.15 s, θ 50 ms, velocity form.
fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/velocity_fopdt.toml")
}

fn robot(domain: u16) -> Process {
    let plant = fixture();
    Process(
        Command::new(BIN)
            .args([
                "ros2",
                "robot",
                "--lockstep",
                "--plant",
                "fopdt",
                "--plant-config",
            ])
            .arg(&plant)
            .args(["--domain-id", &domain.to_string()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("robot starts"),
    )
}

fn run(args: &[&str], dir: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("tuner-host runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The value of `key=` in a line of `key=value` words.
fn field(line: &str, key: &str) -> f64 {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(&format!("{key}=")))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no {key} in {line:?}"))
}

fn channel_line(out: &str, channel: &str) -> String {
    out.lines()
        .find(|l| l.starts_with(&format!("channel={channel} ")))
        .unwrap_or_else(|| panic!("no {channel} line in {out}"))
        .to_string()
}

#[test]
fn excite_on_a_lockstep_fopdt_robot_recovers_its_parameters_and_writes_a_plant_tune_takes() {
    let _one = serial();
    let domain = 211;
    let _robot = robot(domain);
    let dir = tempfile::tempdir().expect("tempdir");
    let d = domain.to_string();
    let o = run(
        &[
            "ros2",
            "excite",
            "--lockstep",
            "--domain-id",
            &d,
            "--out",
            "id.toml",
            // The shortest test it allows (36 holds and the rests): CI time.
            "--seconds",
            "38",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    // identify's bounds of issue 27: K 3 %, τ 5 %, θ half a sample (10 ms).
    for (channel, k, tau, theta) in [("linear", 0.95, 0.25, 0.07), ("angular", 0.80, 0.15, 0.05)] {
        let line = channel_line(&out, channel);
        assert!((field(&line, "gain") / k - 1.0).abs() < 0.03, "{line}");
        assert!(
            (field(&line, "time_constant_s") / tau - 1.0).abs() < 0.05,
            "{line}"
        );
        assert!((field(&line, "dead_time_s") - theta).abs() < 0.01, "{line}");
    }
    // The step test ran open loop, within the limits it printed, and the bag is kept.
    let err = stderr(&o);
    assert!(err.contains("excite: 38 s open loop"), "{err}");
    assert!(
        !err.contains("saturat"),
        "a ramped step test is no saturation: {err}"
    );
    assert!(dir.path().join("id.mcap").exists());
    let plant = std::fs::read_to_string(dir.path().join("id.toml")).expect("written");
    assert!(plant.contains("command = \"velocity\""), "{plant}");
    // The offline tuner takes the PLANT.toml.
    let o = run(
        &[
            "--algorithm",
            "simc",
            "--plant",
            "fopdt",
            "--plant-config",
            "id.toml",
            "--emit",
            "simc.rs",
            "--out",
            "simc",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("simc.rs").exists());
    // identify's gates hold: a refusal is exit 1 and no PLANT.toml (the bag is kept).
    let o = run(
        &[
            "ros2",
            "excite",
            "--lockstep",
            "--domain-id",
            &d,
            "--out",
            "refused.toml",
            "--seconds",
            "38",
            "--min-fit",
            "100.5",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("--min-fit 100.5"), "{}", stderr(&o));
    assert!(!dir.path().join("refused.toml").exists());
    assert!(dir.path().join("refused.mcap").exists());
}

#[test]
fn excite_refuses_bad_options_before_the_robot_moves() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (args, named) in [
        (&["--seconds", "10"][..], "--seconds 10"),
        (&["--linear", "1.5"][..], "--linear 1.5"),
        (&["--hold", "0"][..], "--hold 0"),
        (&["--out", "x.mcap"][..], "the same file as --out"),
    ] {
        let mut all = vec!["ros2", "excite", "--lockstep", "--domain-id", "213"];
        all.extend_from_slice(args);
        let o = run(&all, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(named), "{args:?}: {}", stderr(&o));
    }
    // ros2 tune --init simc: a budget the step test would use up, refused at once.
    let o = run(
        &[
            "ros2",
            "tune",
            "--lockstep",
            "--domain-id",
            "213",
            "--init",
            "simc",
            "--budget",
            "10",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("counts as 10 episodes"),
        "{}",
        stderr(&o)
    );
}

/// The gains of a gains file: `LINEAR`'s then `ANGULAR`'s `Gains::new(kp, ki, kd)`.
fn gains_of(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).expect("gains file");
    text.lines()
        .filter_map(|l| l.split_once("Gains::new(").map(|(_, rest)| rest))
        .flat_map(|rest| {
            rest.trim_end_matches(");")
                .split(',')
                .map(|v| v.trim().parse::<f64>().expect("a gain"))
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn tune_init_simc_runs_the_step_test_on_the_robot_counts_it_and_starts_from_its_simc_gains() {
    let _one = serial();
    let domain = 212;
    let _robot = robot(domain);
    let dir = tempfile::tempdir().expect("tempdir");
    let o = run(
        &[
            "ros2",
            "tune",
            "--lockstep",
            "--domain-id",
            &domain.to_string(),
            "--init",
            "simc",
            "--budget",
            "14",
            "--out",
            "run",
            "--emit",
            "live.rs",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("10 of the 14 episodes"), "{err}");
    let plant = dir.path().join("run/excite-plant.toml");
    assert!(plant.exists() && dir.path().join("run/excite.mcap").exists());
    // The step test is 10 of the 14: at most 4 candidates ran on the robot.
    let csv = std::fs::read_to_string(dir.path().join("run/episodes.csv")).expect("episodes");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!((1..=4).contains(&rows.len()), "{csv}");
    // The first candidate is the SIMC rule's gains on the identified plant without its
    // output range (velocity form: the rule then sees the integration the PID output
    // drives), as the offline `--algorithm simc` computes them on that file so edited.
    let text = std::fs::read_to_string(&plant).expect("the plant");
    let unlimited: String = text
        .lines()
        .map(|l| {
            if l.starts_with("output_min =") {
                "output_min = -inf".to_string()
            } else if l.starts_with("output_max =") {
                "output_max = inf".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.path().join("unlimited.toml"), unlimited).expect("written");
    let o = run(
        &[
            "--algorithm",
            "simc",
            "--plant",
            "fopdt",
            "--plant-config",
            "unlimited.toml",
            "--emit",
            "simc.rs",
            "--out",
            "simc",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let simc = gains_of(&dir.path().join("simc.rs"));
    assert_eq!(simc.len(), 6, "{simc:?}");
    let first: Vec<f64> = rows[0]
        .split(',')
        .skip(2)
        .take(6)
        .map(|v| v.parse().expect("a gain"))
        .collect();
    for (a, b) in first.iter().zip(&simc) {
        assert!(
            (a - b).abs() <= 1e-6 * b.abs().max(1e-6),
            "{first:?} vs {simc:?}"
        );
    }
}
