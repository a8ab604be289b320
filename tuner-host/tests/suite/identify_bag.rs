//! ROS 2 bags: the committed fixture written by an independent writer (`rosbags`, see
//! fixtures/make_bag.py), and bags written here with every chunk compression, read and
//! identified; topics missing or of the wrong type are named.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::logs;
use pid_nostd::Twist;
use plant_model::{AnyPlant, Fopdt, FopdtParams};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tuner_host::identify::log::{Log, Stamps, Topics};
use tuner_host::identify::messages::{self, type_name, Odometry};
use tuner_host::identify::{identify, ModelKind};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/robot_fopdt.mcap")
}

fn fopdt_of(id: &tuner_host::identify::Identification) -> Twist<FopdtParams> {
    match id.plant {
        AnyPlant::Fopdt(p) => p.params(),
        other => panic!("not an fopdt: {other:?}"),
    }
}

#[test]
fn the_rosbags_fixture_is_read_resampled_and_identified() {
    let log = Log::read(&fixture(), &Topics::default()).unwrap();
    // Odometry from t = 3 ms to 12.003 s: the grid starts at the first odometry message.
    assert_eq!(log.len(), 601);
    let id = identify(&log, ModelKind::Fopdt, 0.3).unwrap();
    let found = fopdt_of(&id);
    // The truth of make_bag.py. The commands (20 Hz) change 3 ms before the grid sample
    // that holds them; the fit keeps their own times, so the dead time is the truth's.
    for (f, (gain, tau, theta)) in [
        (found.linear, (0.9, 0.3, 0.05)),
        (found.angular, (1.6, 0.2, 0.08)),
    ] {
        assert!((f.gain - gain).abs() <= 0.01 * gain, "{f:?}");
        assert!((f.time_constant_s - tau).abs() <= 0.02 * tau, "{f:?}");
        assert!((f.dead_time_s - theta).abs() <= 0.001, "{f:?}");
    }
    // Its held-out 30 % holds one step per channel: too few to score a model on.
    assert!(
        id.refusals
            .iter()
            .any(|r| r.contains("too little excitation") && r.contains("1 in the held-out part")),
        "{:?}",
        id.refusals
    );
    assert!(
        id.fit_percent.linear > 97.0 && id.fit_percent.angular > 97.0,
        "{:?}",
        id.fit_percent
    );
}

/// A bag of the FOPDT `truth` under steps, Twist commands at 50 Hz and odometry 5 ms
/// later, with `compression`.
fn write_bag(path: &Path, truth: Twist<FopdtParams>, compression: Option<mcap::Compression>) {
    let mut plant = Fopdt::new(truth.linear, truth.angular).unwrap();
    let commands = logs::steps(20.0, 3, Twist::new(1.0, 1.0));
    let measured = logs::run_open_loop(&mut plant, &commands);
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut writer = mcap::WriteOptions::new()
        .compression(compression)
        .profile("ros2")
        .create(file)
        .unwrap();
    let none = BTreeMap::new();
    let twist_schema = writer.add_schema(type_name::TWIST, "ros2msg", b"").unwrap();
    let odom_schema = writer
        .add_schema(type_name::ODOMETRY, "ros2msg", b"")
        .unwrap();
    let cmd = writer
        .add_channel(twist_schema, "/robot/cmd_vel", "cdr", &none)
        .unwrap();
    let odom = writer
        .add_channel(odom_schema, "/robot/odom", "cdr", &none)
        .unwrap();
    let start_ns = 50_000_000_000_u64;
    for (k, (u, y)) in commands.iter().zip(&measured).enumerate() {
        let t = start_ns + k as u64 * 20_000_000;
        let mut twist = messages::Twist::default();
        twist.linear.x = f64::from(u.linear);
        twist.angular.z = f64::from(u.angular);
        let mut o = Odometry::default();
        o.twist.twist.linear.x = f64::from(y.linear);
        o.twist.twist.angular.z = f64::from(y.angular);
        // The measurement of sample k is taken before command k is sent.
        for (channel, time, data) in [
            (odom, t, messages::encode(&o).unwrap()),
            (cmd, t + 5_000_000, messages::encode(&twist).unwrap()),
        ] {
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: k as u32,
                log_time: time,
                publish_time: time,
            };
            writer.write_to_known_channel(&header, &data).unwrap();
        }
    }
    writer.finish().unwrap();
}

#[test]
fn bags_with_each_chunk_compression_identify_the_same_plant() {
    let dir = tempfile::tempdir().unwrap();
    let p = |gain, tau, theta| FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: theta,
    };
    let truth = Twist::new(p(1.1, 0.35, 0.06), p(0.7, 0.12, 0.02));
    let topics = Topics {
        command: "/robot/cmd_vel".into(),
        odometry: "/robot/odom".into(),
        ..Topics::default()
    };
    let mut results = Vec::new();
    for (name, compression) in [
        ("none", None),
        ("zstd", Some(mcap::Compression::Zstd)),
        ("lz4", Some(mcap::Compression::Lz4)),
    ] {
        let path = dir.path().join(format!("{name}.mcap"));
        write_bag(&path, truth, compression);
        let log = Log::read(&path, &topics).unwrap();
        let found = fopdt_of(&identify(&log, ModelKind::Fopdt, 0.3).unwrap());
        for (f, t) in [(found.linear, truth.linear), (found.angular, truth.angular)] {
            assert!((f.gain - t.gain).abs() <= 1e-3 * t.gain, "{name}: {f:?}");
            assert!(
                (f.time_constant_s - t.time_constant_s).abs() <= 1e-3,
                "{name}: {f:?}"
            );
            // The grid starts at the first command, 5 ms after the odometry it followed:
            // the interpolated measurement is 5 ms later, the dead time 5 ms shorter.
            assert!(
                (f.dead_time_s - (t.dead_time_s - 0.005)).abs() <= 1e-3,
                "{name}: {f:?}"
            );
        }
        results.push(found);
    }
    assert!(results.windows(2).all(|w| w[0] == w[1]));
}

#[test]
fn a_missing_topic_is_named_with_the_topics_the_bag_has() {
    let topics = Topics {
        command: "/cmd_vel".into(),
        odometry: "/wheel/odom".into(),
        ..Topics::default()
    };
    let err = Log::read(&fixture(), &topics).unwrap_err().message;
    assert!(
        err.contains("no messages on the odometry topic `/wheel/odom`"),
        "{err}"
    );
    for present in [
        "/cmd_vel [geometry_msgs/msg/TwistStamped]",
        "/odom [nav_msgs/msg/Odometry]",
        "/diagnostics_note [std_msgs/msg/String]",
    ] {
        assert!(err.contains(present), "{err}");
    }
    assert!(!err.contains('\n'));

    let topics = Topics {
        command: "/diagnostics_note".into(),
        odometry: "/odom".into(),
        ..Topics::default()
    };
    let err = Log::read(&fixture(), &topics).unwrap_err().message;
    assert!(
        err.contains("`/diagnostics_note` has type `std_msgs/msg/String`"),
        "{err}"
    );
}

#[test]
fn a_file_that_is_not_mcap_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.mcap");
    std::fs::write(&path, b"t,command_linear\n0,1\n").unwrap();
    let err = Log::read(&path, &Topics::default()).unwrap_err().message;
    assert!(err.contains("broken.mcap") && err.contains("MCAP"), "{err}");
    // A bag cut short in the middle of a chunk.
    let bytes = std::fs::read(fixture()).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = Log::read(&path, &Topics::default()).unwrap_err().message;
    assert!(err.contains("broken.mcap") && !err.contains('\n'), "{err}");
}

/// make_bag.py --late: header stamps when each message was taken, log times later
/// (commands 1 ms, odometry 30-38 ms): `--stamps header` fits the truth, the log times
/// add the link's delay to the dead time; a plain `Twist` command has no stamp to use.
#[test]
fn header_stamps_undo_a_late_link_and_need_stamped_commands() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/robot_late.mcap");
    let read = |stamps| {
        let topics = Topics {
            stamps,
            ..Topics::default()
        };
        let log = Log::read(&path, &topics).unwrap();
        fopdt_of(&identify(&log, ModelKind::Fopdt, 0.3).unwrap())
    };
    let header = read(Stamps::Header);
    let receive = read(Stamps::Receive);
    for (h, r, (gain, tau, theta)) in [
        (header.linear, receive.linear, (0.9, 0.3, 0.05)),
        (header.angular, receive.angular, (1.6, 0.2, 0.08)),
    ] {
        assert!((h.gain - gain).abs() <= 0.01 * gain, "{h:?}");
        assert!((h.time_constant_s - tau).abs() <= 0.02 * tau, "{h:?}");
        assert!((h.dead_time_s - theta).abs() <= 0.001, "{h:?}");
        // The log times: about 33 ms more (30-38 ms late odometry, 1 ms late commands).
        let extra = r.dead_time_s - theta;
        assert!((0.025..0.045).contains(&extra), "{r:?}");
    }
    // The bags written here carry `Twist` commands: no header to take a stamp from.
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("twist.mcap");
    let p = FopdtParams::default();
    write_bag(&bag, Twist::new(p, p), None);
    let topics = Topics {
        command: "/robot/cmd_vel".into(),
        odometry: "/robot/odom".into(),
        stamps: Stamps::Header,
    };
    let err = Log::read(&bag, &topics).unwrap_err().message;
    assert!(
        err.contains("--stamps header")
            && err.contains("has no header")
            && err.contains("twist.mcap"),
        "{err}"
    );
}
