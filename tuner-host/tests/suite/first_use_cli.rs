//! What a new user hits first on the command line, each with a message that says what to
//! do: a `ros2` command in a build without the feature, a `--out` folder that does not
//! exist yet, a negative number.

use std::path::Path;
use std::process::{Command, Output};

fn tuner(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[cfg(not(feature = "ros2"))]
#[test]
fn ros2_without_the_feature_names_it_and_the_rebuild() {
    let dir = tempfile::tempdir().unwrap();
    let o = tuner(&["ros2", "robot", "--plant", "husky"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("cargo feature `ros2`"), "{err}");
    assert!(err.contains("--features ros2"), "{err}");
    assert!(!err.contains("unrecognized subcommand"), "{err}");
}

#[test]
fn identify_out_makes_its_missing_folder_only_after_the_fit() {
    let dir = tempfile::tempdir().unwrap();
    let bag = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/robot_noisy.mcap");
    let bag = bag.to_str().unwrap();
    let o = tuner(
        &["identify", "--log", bag, "--out", "runs/v/x.toml"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let toml = std::fs::read_to_string(dir.path().join("runs/v/x.toml")).unwrap();
    assert!(toml.contains("fopdt"), "{toml}");
    // A log that cannot be read leaves no folder behind.
    let o = tuner(
        &[
            "identify",
            "--log",
            "missing.csv",
            "--command",
            "effort",
            "--out",
            "new/x.toml",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!dir.path().join("new").exists());
}

#[test]
fn a_negative_number_is_refused_naming_the_value() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["--budget", "-5"][..],
        &["compare", "--seeds", "-2"],
        &["identify", "--log", "x.csv", "--validation", "-0.5"],
    ] {
        let o = tuner(args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        // clap's `invalid value '-5'` for an unsigned option, the option's own check for a
        // signed one (`--validation -0.5: must be between 0 and 1`): the value named either way.
        let value = args[args.len() - 1];
        assert!(err.contains(value), "{args:?}: {err}");
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    }
}
