//! `tuner-host ros2 tune` and `ros2 evaluate` on a fleet (issue 29, docs/fleet.md): two
//! `ros2 robot --lockstep` processes under their own namespaces on one domain, the tuner
//! driving both. Each test has its own domain (201 up); every child is killed when a test
//! ends. One test at a time: two cores hold two lockstep robots and the tuner.
#![cfg(all(feature = "ros2", unix))]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Arc, Mutex, MutexGuard};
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

/// A lockstep `morse-like` robot under `namespace` on `domain`.
fn robot(domain: u16, namespace: &str) -> Process {
    let d = domain.to_string();
    Process(
        Command::new(BIN)
            .args(["ros2", "robot", "--plant", "morse-like", "--lockstep"])
            .args(["--domain-id", &d, "--namespace", namespace])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("robot starts"),
    )
}

fn tuner(args: &[&str], domain: u16) -> Command {
    tuner_on(args, domain, &["--namespace", "/r0", "--namespace", "/r1"])
}

/// `tuner-host ros2 ARGS` in lockstep on `domain`, the robots given by `robots` (the
/// options naming them).
fn tuner_on(args: &[&str], domain: u16, robots: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.arg("ros2")
        .args(args)
        .args(["--lockstep", "--domain-id", &domain.to_string()])
        .args(robots)
        // The fleet's mechanics, not the live safety's rules (tests/ros2.rs has those):
        // the few candidates of a short run may oscillate, and must still score.
        .args(["--abort-oscillation", "inf", "--abort-rms", "inf"]);
    c
}

fn run(args: &[&str], domain: u16, dir: &Path) -> Output {
    tuner(args, domain)
        .current_dir(dir)
        .output()
        .expect("tuner-host runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The rows of `episodes.csv`, split, without the header (checked).
fn episodes(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).expect("episodes.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header[8], "ae_linear");
    assert_eq!(header.last(), Some(&"robot"));
    lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn bags(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, Iterator::count)
}

#[test]
fn spread_and_fleet_worst_tune_on_two_lockstep_robots() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    let domain = 201;
    let _r0 = robot(domain, "/r0");
    let _r1 = robot(domain, "/r1");
    let args = ["tune", "--budget", "6", "--out", "spread", "--log", "bags"];
    let o = run(
        &[&args[..], &["--quiet", "--emit", "gains.rs"]].concat(),
        domain,
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = episodes(&dir.path().join("spread/episodes.csv"));
    assert_eq!(rows.len(), 6, "{rows:?}");
    assert!(
        rows.iter().all(|r| r[17] == "/r0" || r[17] == "/r1"),
        "{rows:?}"
    );
    // One folder of bags per robot, one bag per episode.
    let (b0, b1) = (
        bags(&dir.path().join("bags/r0")),
        bags(&dir.path().join("bags/r1")),
    );
    assert_eq!(b0 + b1, 6);
    // Both robots were ready and ran (none dropped at the start).
    assert!(b0 > 0 && b1 > 0, "{b0} {b1}: {}", stderr(&o));
    assert!(!stderr(&o).contains("fleet: dropped"), "{}", stderr(&o));
    let on = |ns: &str| rows.iter().filter(|r| r[17] == ns).count();
    assert_eq!((on("/r0"), on("/r1")), (b0, b1));
}

#[test]
fn fleet_worst_runs_every_candidate_on_every_robot() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    let domain = 205;
    let _r0 = robot(domain, "/r0");
    let _r1 = robot(domain, "/r1");
    let o = run(
        &[
            "tune", "--budget", "4", "--fleet", "worst", "--out", "worst", "--quiet",
        ],
        domain,
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = episodes(&dir.path().join("worst/episodes.csv"));
    // Every candidate on both robots: identical robots give it the same AE on each.
    assert_eq!(rows.len(), 8, "{rows:?}");
    for pair in rows.chunks(2) {
        assert_eq!((pair[0][17].as_str(), pair[1][17].as_str()), ("/r0", "/r1"));
        assert_eq!(pair[0][2..10], pair[1][2..10], "{pair:?}");
    }
}

#[test]
fn evaluate_on_two_robots_prints_a_line_each_in_the_order_given() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    // Gains tuned offline (the fleet's own tune is the test above), and fresh robots.
    let tuned = Command::new(BIN)
        .args([
            "--algorithm",
            "ep-plus",
            "--plant",
            "morse-like",
            "--budget",
            "100",
        ])
        .args(["--emit", "gains.rs", "--out", "offline", "--quiet"])
        .current_dir(dir.path())
        .output()
        .expect("tune");
    assert!(tuned.status.success(), "{}", stderr(&tuned));
    let domain = 204;
    let _r0 = robot(domain, "/r0");
    let _r1 = robot(domain, "/r1");
    // The gains on both robots: a line each, in the order given, each the line the
    // one-robot evaluate prints first (identical lockstep robots, the same episode).
    let o = run(&["evaluate", "--gains", "gains.rs"], domain, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let one = Command::new(BIN)
        .args(["ros2", "evaluate", "--gains", "gains.rs", "--lockstep"])
        .args(["--abort-oscillation", "inf", "--abort-rms", "inf"])
        .args(["--domain-id", "204", "--namespace", "/r1"])
        .current_dir(dir.path())
        .output()
        .expect("evaluate");
    assert!(one.status.success(), "{}", stderr(&one));
    let single = String::from_utf8_lossy(&one.stdout);
    let single = single.lines().next().expect("a line");
    assert!(single.starts_with("route=train ae_linear="), "{single}");
    let text = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines,
        [format!("robot=/r0 {single}"), format!("robot=/r1 {single}")]
    );
}

/// Rows without the timing columns (wall-clock measurements, never the same twice).
fn without_timing(rows: &[Vec<String>]) -> Vec<Vec<String>> {
    rows.iter().map(|r| [&r[..12], &r[17..]].concat()).collect()
}

#[test]
fn deterministic_spread_gives_the_same_bytes_twice() {
    let _one = serial();
    let domain = 202;
    let _r0 = robot(domain, "/r0");
    let _r1 = robot(domain, "/r1");
    let mut outputs = Vec::new();
    // Two folders, the same command line (the gains file records it).
    for _ in 0..2 {
        let dir = tempfile::tempdir().expect("tempdir");
        let o = run(
            &[
                "tune",
                "--budget",
                "6",
                "--deterministic",
                "--quiet",
                "--out",
                "out",
                "--emit",
                "gains.rs",
            ],
            domain,
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let rows = episodes(&dir.path().join("out/episodes.csv"));
        assert_eq!(rows.len(), 6);
        // Candidate i on robot i mod 2.
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r[17], format!("/r{}", i % 2), "{r:?}");
        }
        let text = std::fs::read(dir.path().join("gains.rs")).expect("gains written");
        outputs.push((without_timing(&rows), text));
    }
    assert_eq!(outputs[0].0, outputs[1].0);
    assert!(outputs[0].1 == outputs[1].1, "the gains files differ");
}

/// A subscriber of `topic` on `domain`, as a robot would be, remembering the newest
/// command (by stamp).
struct CommandWatcher {
    seen: Arc<Mutex<Option<(u64, f64, f64)>>>,
    stop: Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl CommandWatcher {
    fn new(domain: u16, topic: &str) -> Self {
        use tuner_host::ros2::link::{CommandSubscription, CommandType, Participant, Topics};
        let seen = Arc::new(Mutex::new(None));
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let (s, st) = (seen.clone(), stop.clone());
        let topic = topic.to_string();
        let thread = std::thread::spawn(move || {
            let mut participant = Participant::join(domain, "watcher").expect("DDS");
            let topics = Topics {
                domain_id: domain,
                cmd: topic,
                odom: "/unused_odom".into(),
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
        std::thread::sleep(Duration::from_millis(300));
        let g = self
            .seen
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        g.map(|(_, l, a)| (l, a))
    }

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

#[test]
fn a_robot_killed_mid_run_is_dropped_and_the_run_finishes_on_the_other() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    let domain = 203;
    let w0 = CommandWatcher::new(domain, "/r0/cmd_vel");
    let w1 = CommandWatcher::new(domain, "/r1/cmd_vel");
    let _r0 = robot(domain, "/r0");
    let mut r1 = robot(domain, "/r1");
    let child = tuner(
        &["tune", "--budget", "20", "--out", "out", "--quiet"],
        domain,
    )
    .current_dir(dir.path())
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .spawn()
    .expect("tuner starts");
    let mut tuner = Process(child);
    if !w1.wait_for_commands(Duration::from_secs(20)) {
        let _ = tuner.0.kill();
        let mut err = String::new();
        if let Some(mut e) = tuner.0.stderr.take() {
            use std::io::Read as _;
            let _ = e.read_to_string(&mut err);
        }
        panic!("no commands on /r1 within 20 s: {err}");
    }
    std::thread::sleep(Duration::from_millis(500));
    r1.0.kill().expect("kill /r1");
    let started = Instant::now();
    let status = loop {
        if let Some(s) = tuner.0.try_wait().expect("wait") {
            break s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(240),
            "still running"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut err = String::new();
    if let Some(mut e) = tuner.0.stderr.take() {
        use std::io::Read as _;
        let _ = e.read_to_string(&mut err);
    }
    assert!(status.success(), "{err}");
    let dropped: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("fleet: dropped"))
        .collect();
    assert_eq!(dropped.len(), 1, "{err}");
    assert!(
        dropped[0].contains("/r1") && dropped[0].contains("/r1/odom"),
        "{err}"
    );
    // Every candidate finished, the ones after the drop on /r0.
    let rows = episodes(&dir.path().join("out/episodes.csv"));
    assert_eq!(rows.len(), 20, "{rows:?}");
    assert_eq!(rows.last().map(|r| r[17].as_str()), Some("/r0"));
    assert_eq!(w0.last_command(), Some((0.0, 0.0)), "/r0 left moving");
    assert_eq!(w1.last_command(), Some((0.0, 0.0)), "/r1 left moving");
}

/// Four lockstep robots named by `--robots`: spread runs every candidate once, on all
/// four; `--fleet mean` runs every candidate on every robot, and the gains file has each
/// robot's live AE lines, in the order given; `ros2 evaluate --robots` prints a line per
/// robot in that order.
///
/// Ignored in CI: on this loaded 2-core machine (2026-12-22, load average 12-16 from
/// other builds) one of four fresh robots sometimes sent no odometry to its tuner
/// participant within the 10 s discovery window (8 participants on one domain): the one
/// `--fleet mean` run tried stopped before any episode, naming the robot. Run with
/// `-- --ignored`.
#[test]
#[ignore = "slow DDS discovery of 8 participants on a loaded machine (see the comment)"]
fn spread_and_fleet_mean_on_four_lockstep_robots_named_by_robots() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    let domain = 206;
    let names = ["/r0", "/r1", "/r2", "/r3"];
    let _robots: Vec<Process> = names.iter().map(|n| robot(domain, n)).collect();
    let list = ["--robots", "/r0,/r1,/r2,/r3"];
    let go = |args: &[&str]| {
        let o = tuner_on(args, domain, &list)
            .current_dir(dir.path())
            .output()
            .expect("tuner-host runs");
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(!stderr(&o).contains("fleet: dropped"), "{}", stderr(&o));
        o
    };
    go(&["tune", "--budget", "8", "--out", "spread", "--quiet"]);
    let rows = episodes(&dir.path().join("spread/episodes.csv"));
    assert_eq!(rows.len(), 8, "{rows:?}");
    assert!(
        rows.iter().all(|r| names.contains(&r[17].as_str())),
        "{rows:?}"
    );
    let fleet = [
        "tune", "--budget", "2", "--fleet", "mean", "--out", "mean", "--quiet",
    ];
    go(&[&fleet[..], &["--emit", "gains.rs"]].concat());
    let rows = episodes(&dir.path().join("mean/episodes.csv"));
    assert_eq!(rows.len(), 8, "{rows:?}");
    for four in rows.chunks(4) {
        let on: Vec<&str> = four.iter().map(|r| r[17].as_str()).collect();
        assert_eq!(on, names);
    }
    let gains = std::fs::read_to_string(dir.path().join("gains.rs")).expect("gains.rs");
    let robot_lines: Vec<&str> = gains
        .lines()
        .filter(|l| l.starts_with("// AE train live robot="))
        .collect();
    assert_eq!(robot_lines.len(), 4, "{gains}");
    for (line, name) in robot_lines.iter().zip(names) {
        assert!(
            line.starts_with(&format!("// AE train live robot={name}: linear=")),
            "{line}"
        );
    }
    let o = go(&["evaluate", "--gains", "gains.rs"]);
    let text = String::from_utf8_lossy(&o.stdout);
    let on: Vec<&str> = text
        .lines()
        .map(|l| l.split(' ').next().unwrap_or(""))
        .collect();
    assert_eq!(
        on,
        ["robot=/r0", "robot=/r1", "robot=/r2", "robot=/r3"],
        "{text}"
    );
}

/// `--robots` with `--namespace` is refused, and so is a list entry that is not a
/// namespace, before any robot is looked for.
#[test]
fn robots_refuses_namespace_with_it_and_names_a_bad_entry() {
    for (robots, what) in [
        (
            &["--robots", "/r0,/r1", "--namespace", "/r2"][..],
            "--namespace",
        ),
        (&["--robots", "/r0,r1"][..], "\"r1\""),
        (&["--robots", "/r0,/r0"][..], "given twice"),
    ] {
        let o = tuner_on(&["evaluate", "--gains", "none.rs"], 207, robots)
            .output()
            .expect("tuner-host runs");
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(what), "{what}: {}", stderr(&o));
    }
}

/// `ros2 tune --max-ms` bounds the search on the model, as `tune --max-ms` does: with a
/// bound no controller meets, the verdict names it (the warning the offline tuner gives).
#[test]
fn ros2_tune_max_ms_is_the_bound_of_the_verdict() {
    let _one = serial();
    let dir = tempfile::tempdir().expect("tempdir");
    let domain = 208;
    let _r0 = robot(domain, "/r0");
    let o = tuner_on(
        &[
            "tune", "--budget", "4", "--out", "o", "--quiet", "--max-ms", "1.01",
        ],
        domain,
        &["--namespace", "/r0"],
    )
    .current_dir(dir.path())
    .output()
    .expect("tuner-host runs");
    assert!(o.status.success(), "{}", stderr(&o));
    let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(all.contains("> 1.01 (the sensitivity peak"), "{all}");
}
