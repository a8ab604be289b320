//! `tuner-host compare` and `--algorithm` end to end: the specified columns, one row per
//! algorithm and seed, exact budgets, the same numbers for any thread count, and the
//! objective options.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn tuner-host")
}

/// compare.csv without its `wall_s` column (the one timing).
fn without_wall(csv: &str) -> String {
    csv.lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

fn compare(dir: &Path, threads: &str, extra: &[&str]) -> String {
    let mut args = vec![
        "compare",
        "--plant",
        "husky",
        "--seeds",
        "2",
        "--budget",
        "150",
        "--out",
        "cmp",
        "--threads",
        threads,
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = run(&args, dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(dir.join("cmp/compare.csv")).unwrap()
}

#[test]
fn compare_writes_one_row_per_algorithm_and_seed_the_same_for_any_thread_count() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let one = compare(a.path(), "1", &[]);
    let two = compare(b.path(), "2", &[]);
    assert_eq!(without_wall(&one), without_wall(&two));
    let mut lines = one.lines();
    assert_eq!(
        lines.next(),
        Some("algorithm,init,seed,evaluations,kp_linear,ki_linear,kd_linear,kp_angular,ki_angular,kd_angular,ae_train_linear,ae_train_angular,ae_test_linear,ae_test_angular,ae_unseen_linear,ae_unseen_angular,\
              train_ae_after_25,train_ae_after_50,train_ae_after_100,train_ae_after_200,\
              train_ae_after_400,train_ae_after_1000,train_ae_after_2000,\
              gm_db_linear,pm_deg_linear,ms_linear,gm_db_angular,pm_deg_angular,ms_angular,wall_s")
    );
    let full: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(full.len(), 7 * 2);
    for row in &full {
        assert_eq!(row.len(), 30);
        let takes_init = matches!(row[0], "ga" | "pso" | "ep-plus");
        assert_eq!(row[1], if takes_init { "uniform" } else { "" });
    }
    // Without `init`, the anytime columns (budget.rs checks those) and the margins
    // (results_tables.rs).
    let rows: Vec<Vec<&str>> = full
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.drain(16..29);
            r.remove(1);
            r
        })
        .collect();
    let names = [
        "ep",
        "ga",
        "pso",
        "random",
        "ziegler-nichols",
        "simc",
        "ep-plus",
    ];
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 16);
        assert_eq!(row[0], names[i / 2]);
        assert_eq!(row[1], ["1", "2"][i % 2]);
        let expected = if matches!(row[0], "ziegler-nichols" | "simc") {
            "3"
        } else {
            "150"
        };
        assert_eq!(row[2], expected, "{row:?}");
        for v in &row[3..15] {
            let x: f64 = v.parse().unwrap();
            assert!(x.is_finite() && x >= 0.0, "{row:?}");
        }
    }
    // A row is enough to pick a winner: its gains are what `tune` emits for that
    // algorithm and seed, its AEs that file's header.
    let ep_plus = rows
        .iter()
        .find(|r| r[0] == "ep-plus" && r[1] == "1")
        .unwrap();
    let o = run(
        &[
            "--algorithm",
            "ep-plus",
            "--seed",
            "1",
            "--budget",
            "150",
            "--emit",
            "g.rs",
            "--out",
            "run",
            "-q",
        ],
        a.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let gains = std::fs::read_to_string(a.path().join("g.rs")).unwrap();
    let constant = |name: &str| {
        let prefix =
            format!("pub const {name}: ::pid_nostd::Gains<f32> = ::pid_nostd::Gains::new(");
        gains
            .lines()
            .find_map(|l| l.strip_prefix(prefix.as_str()))
            .and_then(|r| r.strip_suffix(");"))
            .unwrap()
            .split(", ")
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    assert_eq!(ep_plus[3..6].to_vec(), constant("LINEAR"));
    assert_eq!(ep_plus[6..9].to_vec(), constant("ANGULAR"));
    assert!(gains.contains(&format!(
        "// AE test: linear={} angular={}\n",
        ep_plus[11], ep_plus[12]
    )));
    let md = std::fs::read_to_string(a.path().join("cmp/compare.md")).unwrap();
    assert!(md.contains("| ep-plus |") && md.contains("unseen-variant AE median"));
}

#[test]
fn compare_takes_the_objective_options_for_every_algorithm() {
    let dir = tempfile::tempdir().unwrap();
    let csv = compare(
        dir.path(),
        "2",
        &[
            "--fitness",
            "segmented",
            "--robust",
            "2",
            "--route-set",
            "dynamic:1",
        ],
    );
    assert_eq!(csv.lines().count(), 1 + 7 * 2);
}

#[test]
fn any_algorithm_tunes_and_emits_a_file_evaluate_reproduces() {
    let dir = tempfile::tempdir().unwrap();
    for algorithm in ["ga", "pso", "random", "ziegler-nichols", "simc", "ep-plus"] {
        let o = run(
            &[
                "--algorithm",
                algorithm,
                "--budget",
                "60",
                "--fitness",
                "mse",
                "--robust",
                "2",
                "--out",
                "out",
                "--emit",
                "gains.rs",
                "--quiet",
            ],
            dir.path(),
        );
        assert!(
            o.status.success(),
            "{algorithm}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let gains = std::fs::read_to_string(dir.path().join("gains.rs")).unwrap();
        let header = gains
            .lines()
            .find(|l| l.starts_with("// AE test: "))
            .unwrap()
            .trim_start_matches("// AE test: ")
            .to_string();
        let e = run(
            &["evaluate", "--gains", "gains.rs", "--route", "test"],
            dir.path(),
        );
        let first = String::from_utf8_lossy(&e.stdout)
            .lines()
            .next()
            .unwrap()
            .to_string();
        assert_eq!(
            first.trim_start_matches("route=test ").replace("ae_", ""),
            header,
            "{algorithm}: reported AE is the paper's, nominal plant, from rest"
        );
        let generations = std::fs::read_to_string(dir.path().join("out/generations.csv")).unwrap();
        let evaluated = generations.lines().count() - 1;
        let expected = if matches!(algorithm, "ziegler-nichols" | "simc") {
            1
        } else {
            60
        };
        assert_eq!(evaluated, expected, "{algorithm}");
    }
}

#[test]
fn objective_errors_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["--robust", "2", "--plant", "fopdt"], "variants"),
        (vec!["--route-set", "dynamic:0"], "dynamic:0"),
        (vec!["--route-set", "moon"], "moon"),
        (
            vec!["--algorithm", "ga", "--population", "5"],
            "--population",
        ),
        (vec!["--carry-over", "--fitness", "mse"], "--carry-over"),
    ] {
        let o = run(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        // clap's value errors keep clap's whole message; the tool's own are one line.
        if !err.starts_with("error: ") {
            assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        }
    }
}
