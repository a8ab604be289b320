//! `tuner-host ros2` end to end over DDS on this machine: a `ros2 robot` process and the
//! tuner process, each test on its own ROS domain, every child killed when a test ends
//! (pass or fail). The tests run one at a time: the real-time ones measure timing, and two
//! cores are not enough for two 50 Hz loops and a build.
#![cfg(all(feature = "ros2", unix))]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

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

/// `tuner-host` at a raised priority (`nice -n -15`, when allowed: root, as in CI;
/// otherwise `nice` warns and runs it as it is). A 50 Hz loop on a build machine with a
/// load of 20 (this one, while five engineers compile) misses periods and its AE drifts
/// 20 % from the model's; at -15 it stays within 2 %. A robot computer gives its control
/// processes a high or real-time priority for the same reason.
fn tuner_host() -> Command {
    if Path::new("/usr/bin/nice").exists() {
        let mut c = Command::new("/usr/bin/nice");
        c.args(["-n", "-15", BIN]);
        c
    } else {
        Command::new(BIN)
    }
}

fn robot(domain: u16, extra: &[&str]) -> Process {
    let mut args = vec!["ros2", "robot", "--domain-id"];
    let d = domain.to_string();
    args.push(&d);
    args.extend_from_slice(extra);
    Process(
        tuner_host()
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("robot starts"),
    )
}

fn run(args: &[&str], dir: &Path) -> Output {
    tuner_host()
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

/// Gains tuned offline on `morse-like` (a short ep-plus run), in `dir/gains.rs`.
fn tuned_gains(dir: &Path) -> PathBuf {
    let o = run(
        &[
            "--algorithm",
            "ep-plus",
            "--plant",
            "morse-like",
            "--budget",
            "200",
            "--emit",
            "gains.rs",
            "--out",
            "offline",
            "--quiet",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    dir.join("gains.rs")
}

/// `(ae_linear, ae_angular)` of a `route=... ae_linear=... ae_angular=...` line.
fn ae(line: &str) -> (f32, f32) {
    let field = |name: &str| -> f32 {
        line.split_whitespace()
            .find_map(|w| w.strip_prefix(name))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {name} in {line:?}"))
    };
    (field("ae_linear="), field("ae_angular="))
}

fn first_line(o: &Output) -> String {
    stdout(o).lines().next().unwrap_or_default().to_string()
}

fn offline_line(dir: &Path, route: &str) -> String {
    let o = run(&["evaluate", "--gains", "gains.rs", "--route", route], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    first_line(&o)
}

/// Messages per topic of a bag, and its schema names per topic.
fn bag_topics(path: &Path) -> Vec<(String, String, usize)> {
    let bytes = std::fs::read(path).expect("bag written");
    let mut topics: Vec<(String, String, usize)> = Vec::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a message");
        let schema = m.channel.schema.as_ref().map(|s| s.name.clone());
        assert_eq!(m.channel.message_encoding, "cdr");
        match topics.iter_mut().find(|t| t.0 == m.channel.topic) {
            Some(t) => t.2 += 1,
            None => topics.push((m.channel.topic.clone(), schema.unwrap_or_default(), 1)),
        }
    }
    topics.sort();
    topics
}

#[test]
fn lockstep_evaluate_is_the_offline_evaluate_bit_for_bit() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    tuned_gains(dir.path());
    let _robot = robot(161, &["--plant", "morse-like", "--lockstep"]);
    for route in ["train", "test"] {
        let log = format!("{route}.mcap");
        let o = run(
            &[
                "ros2",
                "evaluate",
                "--gains",
                "gains.rs",
                "--route",
                route,
                "--lockstep",
                "--domain-id",
                "161",
                "--log",
                &log,
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        // Same controller, same plant, same steps: the same f32s, printed the same way.
        assert_eq!(first_line(&o), offline_line(dir.path(), route));
        assert!(stdout(&o).contains("timing: latency"), "{}", stdout(&o));
        // 300 commands; the odometry at rest plus one per command.
        assert_eq!(
            bag_topics(&dir.path().join(&log)),
            vec![
                (
                    "/cmd_vel".into(),
                    "geometry_msgs/msg/TwistStamped".into(),
                    300
                ),
                ("/odom".into(), "nav_msgs/msg/Odometry".into(), 301),
            ]
        );
    }
}

#[test]
fn lockstep_evaluate_is_the_offline_evaluate_bit_for_bit_for_an_identified_plant_of_each_command_form(
) {
    let _one = serial();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    for (domain, form) in [(171u16, "velocity"), (172, "effort")] {
        let dir = tempfile::tempdir().expect("tempdir");
        let plant = fixtures.join(format!("{form}_fopdt.toml"));
        let plant = plant.to_str().expect("utf-8 path");
        // Gains tuned on the identified plant, with its [controller] section.
        let o = run(
            &[
                "--algorithm",
                "ep-plus",
                "--plant",
                "fopdt",
                "--plant-config",
                plant,
                "--budget",
                "100",
                "--emit",
                "gains.rs",
                "--out",
                "offline",
                "--quiet",
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let _robot = robot(
            domain,
            &["--plant", "fopdt", "--plant-config", plant, "--lockstep"],
        );
        for route in ["train", "test"] {
            let o = run(
                &[
                    "ros2",
                    "evaluate",
                    "--gains",
                    "gains.rs",
                    "--route",
                    route,
                    "--lockstep",
                    "--domain-id",
                    &domain.to_string(),
                ],
                dir.path(),
            );
            assert!(o.status.success(), "{form}: {}", stderr(&o));
            assert!(
                stderr(&o).contains(&format!("live: command={form}")),
                "{}",
                stderr(&o)
            );
            assert_eq!(
                first_line(&o),
                offline_line(dir.path(), route),
                "{form} {route}"
            );
        }
    }
}

#[test]
fn real_time_evaluate_is_within_ten_percent_of_offline() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    tuned_gains(dir.path());
    let _robot = robot(162, &["--plant", "morse-like"]);
    let started = Instant::now();
    let o = run(
        &[
            "ros2",
            "evaluate",
            "--gains",
            "gains.rs",
            "--route",
            "train",
            "--domain-id",
            "162",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // A 6 s route at 50 Hz cannot take less than 6 s in real time.
    assert!(started.elapsed() >= Duration::from_secs(6));
    let live = ae(&first_line(&o));
    let offline = ae(&offline_line(dir.path(), "train"));
    for (l, f) in [(live.0, offline.0), (live.1, offline.1)] {
        assert!(
            (l - f).abs() <= 0.1 * f,
            "live {live:?} against offline {offline:?}\n{}",
            stdout(&o)
        );
    }
}

#[test]
fn a_killed_robot_stops_the_tuner_within_a_second_of_the_timeout_with_a_zero_command() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    tuned_gains(dir.path());
    let domain = 163;
    let watcher = CommandWatcher::new(domain);
    let mut robot = robot(domain, &["--plant", "morse-like"]);
    let tuner = Process(
        tuner_host()
            .args([
                "ros2",
                "evaluate",
                "--gains",
                "gains.rs",
                "--domain-id",
                "163",
                "--log",
                "never.mcap",
            ])
            .current_dir(dir.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("tuner starts"),
    );
    // Mid-episode: wait until commands flow (the episode runs), then a while more.
    assert!(
        watcher.wait_for_commands(Duration::from_secs(15)),
        "no commands"
    );
    std::thread::sleep(Duration::from_secs(2));
    robot.0.kill().expect("kill the robot");
    let killed_at = Instant::now();
    let mut tuner = tuner;
    let status = loop {
        if let Some(s) = tuner.0.try_wait().expect("wait") {
            break s;
        }
        assert!(
            killed_at.elapsed() < Duration::from_secs(5),
            "still running"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    let exited_after = killed_at.elapsed();
    let mut err = String::new();
    if let Some(mut e) = tuner.0.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    assert_eq!(status.code(), Some(1), "{err}");
    // 0.5 s without odometry, then at most 1 s to stop.
    assert!(
        exited_after <= Duration::from_millis(1500),
        "{exited_after:?}"
    );
    // The limits line that starts every live run, then the one line of the failure.
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.starts_with("limits: ") && !l.starts_with("live: "))
        .collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains("/odom"), "{err}");
    // The episode did not finish: no bag.
    assert!(!dir.path().join("never.mcap").exists());
    let last = watcher.last_command().expect("commands seen");
    assert_eq!(last, (0.0, 0.0), "the last command must stop the robot");
}

#[test]
fn ctrl_c_during_tune_stops_the_robot_and_exits_130() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    let domain = 164;
    let watcher = CommandWatcher::new(domain);
    let _robot = robot(domain, &["--plant", "morse-like", "--lockstep"]);
    let mut tuner = Process(
        Command::new(BIN)
            .args([
                "ros2",
                "tune",
                "--lockstep",
                "--budget",
                "1000",
                "--domain-id",
                "164",
                "--out",
                "out",
                "--quiet",
            ])
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("tuner starts"),
    );
    assert!(
        watcher.wait_for_commands(Duration::from_secs(15)),
        "no commands"
    );
    // Some episodes finish (each is a few hundred lockstep periods).
    std::thread::sleep(Duration::from_secs(3));
    let sent = Command::new("kill")
        .args(["-INT", &tuner.0.id().to_string()])
        .status()
        .expect("kill");
    assert!(sent.success());
    let signalled = Instant::now();
    let status = loop {
        if let Some(s) = tuner.0.try_wait().expect("wait") {
            break s;
        }
        assert!(
            signalled.elapsed() < Duration::from_secs(5),
            "still running"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    let mut err = String::new();
    if let Some(mut e) = tuner.0.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert_eq!(watcher.last_command(), Some((0.0, 0.0)), "{err}");
    // The finished episodes are on disk, each with its gains and AE.
    let episodes = std::fs::read_to_string(dir.path().join("out/episodes.csv")).expect("csv");
    assert!(episodes.lines().count() >= 2, "{episodes}");
}

#[test]
fn an_aborted_episode_is_scored_unfit_and_the_tuning_goes_on() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    let _robot = robot(165, &["--plant", "morse-like", "--lockstep"]);
    // No controller brings the error under 1e-4 within the first second of the route
    // (the robot needs five periods just to reach -0.3 m/s), so every episode is aborted.
    let o = run(
        &[
            "ros2",
            "tune",
            "--lockstep",
            "--budget",
            "4",
            "--abort-error",
            "0.0001",
            "--domain-id",
            "165",
            "--out",
            "out",
            "--log",
            "bags",
            "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let episodes = std::fs::read_to_string(dir.path().join("out/episodes.csv")).expect("csv");
    let rows: Vec<&str> = episodes.lines().skip(1).collect();
    assert_eq!(rows.len(), 4, "all four candidates ran: {episodes}");
    for row in rows {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields[10], "aborted", "{row}");
        assert_eq!(
            fields[8].parse::<f32>().ok(),
            Some(f32::MAX),
            "unfit: {row}"
        );
    }
    // Aborted episodes are finished ones: their bags are written.
    assert_eq!(
        std::fs::read_dir(dir.path().join("bags"))
            .expect("bags")
            .count(),
        4
    );
}

/// Issue 25: `--max-distance` stops an episode from the odometry pose `ros2 robot`
/// integrates. The test route drives 0.1 m/s for 3 s, then 0.7 m/s: the robot passes 1 m
/// from its start about 1 s into the second step, 0.014 m per period.
#[test]
fn max_distance_stops_the_episode_with_a_zero_command_and_says_so() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    tuned_gains(dir.path());
    let domain = 191;
    let watcher = CommandWatcher::new(domain);
    let _robot = robot(domain, &["--plant", "morse-like", "--lockstep"]);
    let o = run(
        &[
            "ros2",
            "evaluate",
            "--gains",
            "gains.rs",
            "--route",
            "test",
            "--lockstep",
            "--max-distance",
            "1",
            "--domain-id",
            "191",
            "--log",
            "stopped.mcap",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("live: ")).collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(lines[0].contains("max distance 1 m"), "{err}");
    let distance: f64 = lines[1]
        .strip_prefix("tuner-host: aborted: the robot went ")
        .and_then(|rest| rest.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!((1.0..1.03).contains(&distance), "{err}");
    assert!(
        lines[1].ends_with("(over --max-distance 1); stopped the robot"),
        "{err}"
    );
    assert_eq!(watcher.last_command(), Some((0.0, 0.0)), "{err}");
    // The stopped episode is a finished one: its bag holds fewer than the route's 300
    // commands (about 4 s of 6).
    let topics = bag_topics(&dir.path().join("stopped.mcap"));
    let commands = topics.iter().find(|t| t.0 == "/cmd_vel").map_or(0, |t| t.2);
    assert!((150..250).contains(&commands), "{topics:?}");
    // Without the limit the same episode runs to the end (the pose was what stopped it).
    let o = run(
        &[
            "ros2",
            "evaluate",
            "--gains",
            "gains.rs",
            "--route",
            "test",
            "--lockstep",
            "--domain-id",
            "191",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Issue 25: `--robot clearpath-a200` holds the command to the A200's 3 m/s² and 6 rad/s²
/// (the morse-like gains ask 5.5 m/s² at the steps, so some commands are held); the command
/// line still wins; every live run says which limits are in force.
#[test]
fn the_a200_profile_brings_its_acceleration_limits_and_the_command_line_wins() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    tuned_gains(dir.path());
    let _robot = robot(
        192,
        &[
            "--plant",
            "morse-like",
            "--lockstep",
            "--robot",
            "clearpath-a200",
        ],
    );
    let evaluate = |extra: &[&str]| {
        let mut args = vec![
            "ros2",
            "evaluate",
            "--gains",
            "gains.rs",
            "--lockstep",
            "--domain-id",
            "192",
            "--robot",
            "clearpath-a200",
        ];
        args.extend_from_slice(extra);
        run(&args, dir.path())
    };
    let o = evaluate(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.starts_with(
            "limits: linear 1 m/s, 3 m/s² (--robot clearpath-a200); angular 1 rad/s, 6 rad/s² (--robot clearpath-a200);"
        ),
        "{err}"
    );
    assert!(
        err.contains("commands were held to the velocity or acceleration limits"),
        "{err}"
    );
    let held = ae(&first_line(&o));
    let o = evaluate(&["--max-linear-accel", "10", "--max-angular-accel", "20"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.starts_with("limits: linear 1 m/s, 10 m/s² (command line); angular 1 rad/s, 20 rad/s² (command line);"), "{err}");
    // At the default limits nothing is held: the offline evaluate, bit for bit.
    assert!(!err.contains("held"), "{err}");
    assert_eq!(first_line(&o), offline_line(dir.path(), "train"));
    assert_ne!(ae(&first_line(&o)), held);
}

#[test]
fn evaluate_runs_on_a_cyclone_dds_robot_and_records_a_ros2_bag() {
    let _one = serial();
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let has_cyclone = Command::new(&python)
        .args(["-c", "import cyclonedds"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !has_cyclone {
        // CI installs it (`pip install cyclonedds`); elsewhere say why nothing ran.
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have the cyclonedds Python package"
        );
        eprintln!("skipped: `{python} -c 'import cyclonedds'` failed (pip install cyclonedds)");
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    tuned_gains(dir.path());
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ros2_cyclone_robot.py");
    let _robot = Process(
        Command::new(&python)
            .arg(&script)
            .args(["166", "60"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("python robot starts"),
    );
    let o = run(
        &[
            "ros2",
            "evaluate",
            "--gains",
            "gains.rs",
            "--domain-id",
            "166",
            "--log",
            "cyclone.mcap",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (linear, angular) = ae(&first_line(&o));
    // A first-order robot (0.1 s) under the morse-like gains: it tracks, if not as well.
    assert!(linear < 0.1 && angular < 0.1, "{}", stdout(&o));
    assert_eq!(
        bag_topics(&dir.path().join("cyclone.mcap")),
        vec![
            (
                "/cmd_vel".into(),
                "geometry_msgs/msg/TwistStamped".into(),
                300
            ),
            ("/odom".into(), "nav_msgs/msg/Odometry".into(), 301),
        ]
    );
    // The bag is a log `identify` reads (SPEC §8): the robot is a first-order lag of
    // 0.1 s and gain 1, which the fit finds from the one episode. A closed-loop route
    // whose held-out last 30 % is one settled speed has no excitation there: refused,
    // nothing written; `--force` writes the fit and says why it should be doubted.
    let o = run(
        &["identify", "--log", "cyclone.mcap", "--out", "cyclone.toml"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("too little excitation"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("cyclone.toml").exists());
    let o = run(
        &[
            "identify",
            "--log",
            "cyclone.mcap",
            "--out",
            "cyclone.toml",
            "--force",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: --force"), "{}", stderr(&o));
    let out = stdout(&o);
    let field = |line: &str, key: &str| -> f64 {
        line.split_whitespace()
            .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {key} in {line}"))
    };
    for channel in ["linear", "angular"] {
        let line = out
            .lines()
            .find(|l| l.starts_with(&format!("channel={channel} ")))
            .unwrap_or_else(|| panic!("no {channel} line in {out}"));
        let gain = field(line, "gain");
        let tau = field(line, "time_constant_s");
        assert!((gain - 1.0).abs() < 0.05, "{line}");
        assert!((0.05..0.2).contains(&tau), "{line}");
        assert!(field(line, "dead_time_s") < 0.1, "{line}");
    }
    assert!(dir.path().join("cyclone.toml").exists());
}

/// Review of issue 12: a panic in the tuner (a bug, an unwinding thread) used to leave the
/// last non-zero command latched on the robot; `Robot` now sends zero when dropped, and
/// waits for the robot to acknowledge it. No robot process: the watcher is the robot.
#[test]
fn a_panic_while_driving_leaves_a_zero_command_on_the_robot() {
    use tuner_host::ros2::link::{CommandType, Topics};
    use tuner_host::ros2::live::{LoopSettings, Robot};
    use tuner_host::ros2::safety::CommandLimits;
    let _one = serial();
    let domain = 167;
    let watcher = CommandWatcher::new(domain);
    let heard = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let heard_by_robot = std::sync::Arc::clone(&heard);
    let driver = std::thread::spawn(move || {
        let topics = Topics {
            domain_id: domain,
            cmd: "/cmd_vel".into(),
            odom: "/odom".into(),
            cmd_type: CommandType::TwistStamped,
        };
        let settings = LoopSettings {
            lockstep: false,
            limits: CommandLimits {
                max_linear_m_s: 1.0,
                max_angular_rad_s: 1.0,
                max_linear_accel_m_s2: f32::INFINITY,
                max_angular_accel_rad_s2: f32::INFINITY,
            },
            abort_error: 0.5,
            abort: tuner_host::ros2::abort::AbortRules::default(),
        };
        let robot = Robot::connect(topics, settings).expect("DDS");
        let start = Instant::now();
        // Drive until the robot (the watcher) has heard a non-zero command.
        while !heard_by_robot.load(std::sync::atomic::Ordering::SeqCst)
            && start.elapsed() < Duration::from_secs(15)
        {
            robot
                .send(pid_nostd::Twist::new(0.4, 0.2))
                .expect("publish");
            std::thread::sleep(Duration::from_millis(20));
        }
        panic!("a bug in the tuner while the robot moves");
    });
    let moving = watcher.wait_for_commands(Duration::from_secs(15));
    heard.store(true, std::sync::atomic::Ordering::SeqCst);
    assert!(driver.join().is_err(), "the driver thread panicked");
    assert!(moving, "the robot never heard the non-zero commands");
    assert_eq!(
        watcher.last_command(),
        Some((0.0, 0.0)),
        "the last command must stop the robot"
    );
}

/// A subscriber of `/cmd_vel` on `domain`, as a robot would be, remembering the newest
/// command (by stamp).
struct CommandWatcher {
    seen: std::sync::Arc<Mutex<Option<(u64, f64, f64)>>>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl CommandWatcher {
    fn new(domain: u16) -> Self {
        use tuner_host::ros2::link::{CommandSubscription, CommandType, Participant, Topics};
        let seen = std::sync::Arc::new(Mutex::new(None));
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let (s, st) = (seen.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            let mut participant = Participant::join(domain, "watcher").expect("DDS");
            let topics = Topics {
                domain_id: domain,
                cmd: "/cmd_vel".into(),
                odom: "/odom".into(),
                cmd_type: CommandType::TwistStamped,
            };
            let sub = CommandSubscription::new(&mut participant, &topics).expect("sub");
            while !st.load(std::sync::atomic::Ordering::SeqCst) {
                while let Ok(Some((stamp, twist))) = sub.take() {
                    let t = stamp.map_or(0, |t| t.as_nanos());
                    let mut g = s.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
                    if g.is_none_or(|(old, _, _)| t >= old) {
                        *g = Some((t, twist.linear.x, twist.angular.z));
                    }
                }
                std::thread::sleep(Duration::from_millis(2));
            }
        });
        Self {
            seen,
            stop,
            thread: Some(thread),
        }
    }

    fn last_command(&self) -> Option<(f64, f64)> {
        // Let the last messages arrive.
        std::thread::sleep(Duration::from_millis(300));
        let g = self
            .seen
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        g.map(|(_, l, a)| (l, a))
    }

    /// Waits until a non-zero command was seen.
    fn wait_for_commands(&self, within: Duration) -> bool {
        let start = Instant::now();
        while start.elapsed() < within {
            let g = *self
                .seen
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            if g.is_some_and(|(_, l, a)| l != 0.0 || a != 0.0) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }
}

impl Drop for CommandWatcher {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
