//! The physics-engine Husky of `examples/sim` (Bullet through PyPI `pybullet`, on Cyclone
//! DDS through PyPI `cyclonedds`) as the robot of the own-robot path: its step test is a
//! log `identify` fits, and in lockstep it is a robot `ros2 evaluate --lockstep` runs on,
//! the same bytes every time. Each simulator is a child killed when its test ends (and
//! stops by itself after a minute); loopback only, a ROS domain of its own per test.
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

const BIN: &str = env!("CARGO_BIN_EXE_tuner-host");

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A child process killed on drop, so a failing test leaves no simulator running.
struct Process(Child);

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn python() -> String {
    std::env::var("PYTHON").unwrap_or_else(|_| "python3".into())
}

fn sim_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/sim")
}

/// Whether the simulator's Python packages are installed; in CI they must be.
fn have_sim() -> bool {
    let ok = Command::new(python())
        .args(["-c", "import pybullet, cyclonedds"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have the simulator's packages (pip install -r examples/sim/requirements.txt)"
        );
        eprintln!(
            "skipped: `{} -c 'import pybullet, cyclonedds'` failed \
             (pip install -r examples/sim/requirements.txt)",
            python()
        );
    }
    ok
}

fn sim(args: &[&str]) -> Command {
    let mut c = Command::new(python());
    c.arg(sim_dir().join("husky_sim.py")).args(args);
    c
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

/// One `ros2 evaluate --lockstep` of the committed gains on the simulator on `domain`:
/// its first stdout line and its step-response CSV.
fn evaluate(dir: &Path, domain: &str, csv: &str) -> (String, Vec<u8>) {
    let gains = sim_dir().join("gains_morse.rs");
    let gains = gains.to_str().expect("a UTF-8 path");
    let o = run(
        &[
            "ros2",
            "evaluate",
            "--gains",
            gains,
            "--route",
            "train",
            "--lockstep",
            "--domain-id",
            domain,
            "--csv",
            csv,
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let first = stdout(&o).lines().next().unwrap_or_default().to_string();
    (
        first,
        std::fs::read(dir.join(csv)).expect("the CSV is written"),
    )
}

#[test]
fn lockstep_evaluate_on_the_physics_husky_completes_and_repeats_byte_for_byte() {
    let _one = serial();
    if !have_sim() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let domain = "191";
    let _sim = Process(
        sim(&["--lockstep", "--domain-id", domain, "--seconds", "60"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("the simulator starts"),
    );
    let (line, csv) = evaluate(dir.path(), domain, "first.csv");
    // The route ran to its end and the robot tracked it: finite, and far under the AE of
    // a robot that did not move (the setpoint's mean magnitude, 0.3).
    for key in ["ae_linear", "ae_angular"] {
        let ae = field(&line, key);
        assert!(ae.is_finite() && ae < 0.2, "{line}");
    }
    // The 6 s route at 50 Hz: a header and 300 rows.
    assert_eq!(String::from_utf8_lossy(&csv).lines().count(), 301);
    // The second episode starts where the first did (the simulator goes back to its
    // start state at rest), and the same commands give the same physics: the same
    // episode, bytes and all.
    let (again, csv_again) = evaluate(dir.path(), domain, "second.csv");
    assert_eq!(line, again);
    assert!(csv == csv_again, "the two runs' CSVs differ");
}

#[test]
fn the_step_test_is_a_log_identify_fits() {
    let _one = serial();
    if !have_sim() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let log = dir.path().join("step.csv");
    let o = sim(&[
        "--step-test",
        log.to_str().expect("UTF-8"),
        // The whole minute: identify's gates ask for 3 changes in the held-out 30 % too.
        "--step-seconds",
        "60",
    ])
    .output()
    .expect("the step test runs");
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(
        &[
            "identify",
            "--log",
            "step.csv",
            "--model",
            "fopdt",
            "--command",
            "velocity",
            "--out",
            "id.toml",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let line = |channel: &str| {
        out.lines()
            .find(|l| l.starts_with(&format!("channel={channel} ")))
            .unwrap_or_else(|| panic!("no {channel} line in {out}"))
            .to_string()
    };
    // A Husky commanded in m/s goes at about the commanded speed, within a fraction of a
    // second; the fit explains most of the held-out log.
    let linear = line("linear");
    assert!((0.8..1.1).contains(&field(&linear, "gain")), "{linear}");
    assert!(field(&linear, "time_constant_s") < 0.5, "{linear}");
    assert!(field(&linear, "fit_percent") > 70.0, "{linear}");
    let angular = line("angular");
    assert!(field(&angular, "gain") > 0.3, "{angular}");
    assert!(field(&angular, "fit_percent") > 30.0, "{angular}");
    assert!(dir.path().join("id.toml").exists());
}

/// The three paths of docs/sim.md at a small budget, through the script that makes its
/// table (a minute or two; the page's figures are `--budget 200`). Prints the table.
#[test]
#[ignore = "a benchmark (minutes): cargo test -p tuner-host --features ros2 --test ros2_sim -- --ignored"]
fn the_own_robot_path_script_scores_every_path_live() {
    let _one = serial();
    if !have_sim() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let o = Command::new("bash")
        .arg(sim_dir().join("own_robot_path.sh"))
        .args(["--budget", "10", "--bin", BIN, "--dir"])
        .arg(dir.path())
        .env("SIM_DOMAIN_ID", "193")
        .output()
        .expect("the script runs");
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    println!("{table}");
    let rows: Vec<&str> = table.lines().skip(2).collect();
    assert_eq!(rows.len(), 3, "{table}");
    for row in rows {
        // `| path | l / a | l / a |`: four finite AE figures per row.
        let figures: Vec<f64> = row
            .split('|')
            .skip(2)
            .flat_map(|cell| cell.split('/'))
            .filter_map(|v| v.trim().parse().ok())
            .collect();
        assert_eq!(figures.len(), 4, "{row}");
        assert!(figures.iter().all(|v| v.is_finite() && *v < 1.0), "{row}");
    }
}

/// The own-robot path with `ros2 excite` as its step test (issue 27: "ros2 excite produces
/// a PLANT.toml on which the one-loop issue's path holds"): the step test on the physics
/// Husky in lockstep, identified; gains tuned on that PLANT.toml under the robustness
/// bound of docs/own-robot.md; those gains run live on a fresh simulator track the
/// training route and repeat what they did offline within a factor (the model is rough:
/// a skid-steer's turning is no linear lag).
#[test]
fn ros2_excite_on_the_physics_husky_gives_a_plant_whose_gains_track_it_live() {
    let _one = serial();
    if !have_sim() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let domain = "194";
    let spawn_sim = || {
        Process(
            sim(&["--lockstep", "--domain-id", domain, "--seconds", "120"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("the simulator starts"),
        )
    };
    let sim_for_excite = spawn_sim();
    let o = run(
        &[
            "ros2",
            "excite",
            "--lockstep",
            "--domain-id",
            domain,
            "--out",
            "id.toml",
        ],
        dir.path(),
    );
    drop(sim_for_excite);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for channel in ["linear", "angular"] {
        let line = out
            .lines()
            .find(|l| l.starts_with(&format!("channel={channel} ")))
            .unwrap_or_else(|| panic!("no {channel} line in {out}"))
            .to_string();
        // The Husky goes at about the commanded speed (linear) and turns at a gain under
        // one; identify's own gate already held the fit over 50 %.
        assert!((0.6..1.3).contains(&field(&line, "gain")), "{line}");
        assert!(field(&line, "fit_percent") > 50.0, "{line}");
    }
    let o = run(
        &[
            "--algorithm",
            "ep-plus",
            "--plant",
            "fopdt",
            "--plant-config",
            "id.toml",
            "--max-ms",
            "1.4",
            "--budget",
            "600",
            "--emit",
            "gains.rs",
            "--out",
            "tune",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let _sim = spawn_sim();
    let o = run(
        &[
            "ros2",
            "evaluate",
            "--lockstep",
            "--gains",
            "gains.rs",
            "--route",
            "train",
            "--domain-id",
            domain,
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let line = stdout(&o).lines().next().unwrap_or_default().to_string();
    // Tracked: the committed morse-like gains score 0.04 / 0.05 here; a robot that did
    // not move scores 0.3 per channel.
    for key in ["ae_linear", "ae_angular"] {
        let ae = field(&line, key);
        assert!(ae.is_finite() && ae < 0.06, "{line}");
    }
}
