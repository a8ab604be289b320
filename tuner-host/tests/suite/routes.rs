//! `--routes FILE`: a train and a test route of the user's own are tuned on, embedded in
//! the gains file (`ROUTES`) and replayed by `evaluate`; a bad file is refused before any
//! work; a setpoint the plant cannot reach gets a `note:`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::path::Path;
use std::process::{Command, Output};

/// Faster than the paper's ±0.3 m/s: a train route of three steps, a test route with a ramp.
const ROUTES: &str = "\
[[train]]
duration_s = 2.0
linear = 1.0
angular = -0.8
[[train]]
duration_s = 2.0
linear = -1.2
angular = 0.5
[[train]]
duration_s = 1.0
linear = 0.0
angular = 0.0
[[test]]
duration_s = 3.0
linear = 1.5
angular = 1.0
shape = \"ramp\"
[[test]]
duration_s = 2.0
linear = 1.5
angular = 1.0
";

fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn tuner-host")
}

fn tune(dir: &Path, emit: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "--plant",
        "fopdt",
        "--algorithm",
        "ep-plus",
        "--budget",
        "60",
        "--seed",
        "4",
        "--out",
        "out",
        "--quiet",
        "--emit",
        emit,
    ];
    args.extend_from_slice(extra);
    run(&args, dir)
}

/// The header line `// AE <route>: linear=.. angular=..` as `evaluate` prints it.
fn header_ae(text: &str, route: &str) -> String {
    let ae = text
        .lines()
        .find_map(|l| l.strip_prefix(&format!("// AE {route}: ")))
        .unwrap();
    let (l, a) = ae.split_once(' ').unwrap();
    format!("route={route} ae_{l} ae_{a}")
}

fn evaluate_line(dir: &Path, gains: &str, route: &str) -> String {
    let o = run(&["evaluate", "--gains", gains, "--route", route], dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8(o.stdout).unwrap();
    out.lines().next().unwrap().to_string()
}

#[test]
fn own_routes_are_tuned_on_embedded_and_replayed_by_evaluate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("routes.toml"), ROUTES).unwrap();
    let own = ["--routes", "routes.toml"];
    for emit in ["gains.rs", "gains.h"] {
        let o = tune(d, emit, &own);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = tune(d, "paper.rs", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rs = std::fs::read_to_string(d.join("gains.rs")).unwrap();
    let h = std::fs::read_to_string(d.join("gains.h")).unwrap();
    let paper = std::fs::read_to_string(d.join("paper.rs")).unwrap();
    assert!(rs.contains("\npub const ROUTES: &[u32] = &[\n    0x00000003, // train segments = 3\n"));
    assert!(rs.contains("// test[0].linear = 1.5\n"), "{rs}");
    assert!(
        rs.contains("// test[0].shape = 1 (0 step, 1 ramp)\n"),
        "{rs}"
    );
    assert!(h.contains("\nstatic const uint32_t GAINS_ROUTES[] = {\n"));
    assert!(h.contains("\n#define GAINS_ROUTES_LEN 21u\n"), "{h}");
    // A file without routes of its own has no ROUTES (its bytes are as before).
    assert!(!paper.contains("ROUTES"));
    for route in ["train", "test"] {
        // The run was measured on the file's routes, not the paper's...
        assert_ne!(header_ae(&rs, route), header_ae(&paper, route));
        // ... and `evaluate` replays those very routes, from either file.
        assert_eq!(evaluate_line(d, "gains.rs", route), header_ae(&rs, route));
        assert_eq!(evaluate_line(d, "gains.h", route), header_ae(&h, route));
    }
}

#[test]
fn a_bad_routes_file_is_one_line_exit_2_and_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (
            ROUTES.replacen("duration_s = 2.0", "duration_s = 0.001", 1),
            "0.001",
        ),
        (
            ROUTES.replacen("angular = 0.5", "angular = nan", 1),
            "angular",
        ),
        (ROUTES.replacen("linear = 0.0", "speed = 0.0", 1), "speed"),
        (ROUTES.replace("[[test]]", "[[tset]]"), "tset"),
        // More segments than a route holds, and so than the firmwares' `ROUTES` reader
        // takes (32 a route: plant_model::MAX_SEGMENTS, MAX_ROUTES_WORDS).
        (
            "[[train]]\nduration_s = 0.1\nlinear = 0.8\nangular = 0.5\n".repeat(33)
                + "[[test]]\nduration_s = 1.0\nlinear = 0.8\nangular = 0.5\n",
            "a route needs 1 to 32 segments (it has 33)",
        ),
    ];
    for (text, named) in cases {
        std::fs::write(d.join("bad.toml"), &text).unwrap();
        let o = tune(d, "gains.rs", &["--routes", "bad.toml"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("--routes bad.toml") && err.contains(named),
            "{err}"
        );
        assert!(!d.join("gains.rs").exists() && !d.join("out").exists());
    }
}

#[test]
fn a_setpoint_the_plant_cannot_reach_gets_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let far = ROUTES.replacen("linear = 1.5", "linear = 5000.0", 1);
    std::fs::write(d.join("far.toml"), far).unwrap();
    std::fs::write(d.join("near.toml"), ROUTES).unwrap();
    let note = |o: &Output| {
        String::from_utf8_lossy(&o.stderr)
            .lines()
            .filter(|l| l.starts_with("note: ") && l.contains("can reach ("))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    let o = tune(d, "far.rs", &["--routes", "far.toml"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let notes = note(&o);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("test route's segment 1 asks linear = 5000"),
        "{notes:?}"
    );
    // The note rides in the gains file's header too.
    let far = std::fs::read_to_string(d.join("far.rs")).unwrap();
    assert!(far.contains("// note: the test route's segment 1 asks linear = 5000"));
    let o = tune(d, "near.rs", &["--routes", "near.toml"]);
    assert!(note(&o).is_empty(), "{:?}", note(&o));
}

#[test]
fn compare_runs_on_the_routes_file_and_refuses_a_bad_one() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("routes.toml"), ROUTES).unwrap();
    let compare = |out: &str, extra: &[&str]| {
        let mut args = vec![
            "compare", "--plant", "fopdt", "--seeds", "1", "--budget", "40", "--out", out,
        ];
        args.extend_from_slice(extra);
        run(&args, d)
    };
    let o = compare("own", &["--routes", "routes.toml"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = compare("paper", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = |out: &str| std::fs::read_to_string(d.join(out).join("compare.md")).unwrap();
    assert_ne!(md("own"), md("paper"));
    std::fs::write(
        d.join("bad.toml"),
        ROUTES.replacen("linear = 1.0", "linear = \"fast\"", 1),
    )
    .unwrap();
    let o = compare("bad", &["--routes", "bad.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!d.join("bad").exists());
}

#[test]
fn the_words_give_back_the_routes_and_refuse_what_to_words_never_writes() {
    use tuner_host::routes::Routes;
    let routes = Routes::parse(ROUTES).unwrap();
    let words = routes.to_words();
    // The train count, then four words for each of the five segments.
    assert_eq!(words.len(), 21);
    assert_eq!(Routes::from_words(&words).unwrap(), routes);
    let mut bad = words.clone();
    bad[4] = 7;
    assert!(
        Routes::from_words(&bad)
            .unwrap_err()
            .contains("`shape`: must be 0 (step) or 1 (ramp)"),
        "{:?}",
        Routes::from_words(&bad)
    );
    assert!(Routes::from_words(&words[..6]).is_err());
    assert!(Routes::from_words(&[]).is_err());
    // A train count beyond the segments.
    let mut bad = words.clone();
    bad[0] = 9;
    assert!(Routes::from_words(&bad).is_err());
}
