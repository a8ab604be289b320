//! What the results tables say (issue 28, first use 5 and 6; issue 26 in `compare`): each
//! table names the algorithm and the plant, the report's generation count adds up to the
//! evaluations it ran, compare's two "best" numbers say which is which, compare.csv and
//! compare.md carry each winner's margins (those `evaluate` prints for the same gains),
//! and `compare --max-ms` bounds every search.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str], cwd: &Path) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn tuner-host");
    assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
    o
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).expect("a file the run writes")
}

/// Individuals per generation, from `generations.csv`.
fn sizes(out: &Path) -> BTreeMap<usize, usize> {
    let mut sizes = BTreeMap::new();
    for line in read(&out.join("generations.csv")).lines().skip(1) {
        let generation: usize = line.split(',').next().unwrap().parse().unwrap();
        *sizes.entry(generation).or_insert(0) += 1;
    }
    sizes
}

/// The report's `- generations: ...` line.
fn generations_line(out: &Path) -> String {
    read(&out.join("report.md"))
        .lines()
        .find(|l| l.starts_with("- generations: "))
        .unwrap()
        .to_string()
}

#[test]
fn every_results_table_names_the_algorithm_and_the_plant() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--algorithm",
        "ep-plus",
        "--plant",
        "fopdt",
        "--budget",
        "60",
        "--out",
        "o",
    ];
    let stdout = text(&run(&args, dir.path()).stdout);
    let report = read(&dir.path().join("o/report.md"));
    let summary = read(&dir.path().join("o/summary.md"));
    for (what, table) in [
        ("stdout", &stdout),
        ("report.md", &report),
        ("summary.md", &summary),
    ] {
        assert!(
            table.contains("| Run | Type | k_p |")
                && table.contains("| ep-plus on fopdt | Linear |")
                && table.contains("| ep-plus on fopdt | Angular |"),
            "{what}: {table}"
        );
        assert!(!table.contains("| 3 | Linear"), "{what}: {table}");
    }
    // A run that is one of the paper's experiments keeps its name.
    let args = [
        "--experiment",
        "1",
        "--plant",
        "morse-like",
        "--generations",
        "2",
        "--out",
        "p",
    ];
    let stdout = text(&run(&args, dir.path()).stdout);
    assert!(
        stdout.contains("| Experiment 1 on morse-like | Linear |"),
        "{stdout}"
    );
    let report = read(&dir.path().join("p/report.md"));
    assert!(
        report.contains("| Experiment 1 on morse-like | Angular |"),
        "{report}"
    );
    // summary.csv's columns stay (SPEC §5): the experiment number, not the run's name.
    let csv = read(&dir.path().join("p/summary.csv"));
    assert!(
        csv.starts_with("experiment,channel,kp,ki,kd,ae_train,ae_test\n1,linear,"),
        "{csv}"
    );
}

#[test]
fn the_report_s_generation_count_says_what_ran_and_adds_up_to_its_evaluations() {
    let dir = tempfile::tempdir().unwrap();
    // EP+ on the Husky at 2000 evaluations: a first generation of 40, then 20 a
    // generation, and one restart of 40 (issue 28 saw `98 of 20 individuals`).
    run(
        &[
            "--algorithm",
            "ep-plus",
            "--budget",
            "2000",
            "--out",
            "o",
            "-q",
        ],
        dir.path(),
    );
    let out = dir.path().join("o");
    let sizes = sizes(&out);
    let odd: Vec<(usize, usize)> = sizes
        .iter()
        .filter(|(_, n)| **n != 20)
        .map(|(g, n)| (*g, *n))
        .collect();
    assert_eq!(odd.len(), 2, "{odd:?}");
    assert_eq!(odd[0], (0, 40));
    let (restart, size) = odd[1];
    assert_eq!(size, 40);
    let total: usize = sizes.values().sum();
    assert_eq!(total, 2000);
    assert_eq!(
        generations_line(&out),
        format!(
            "- generations: {} of 20 individuals, except 40 at generation 0 (the first \
             generation) and 40 at generation {restart} (a restart: every pool had stalled \
             for 10 generations); {total} evaluations",
            sizes.len()
        )
    );
    // GA keeps its elites unscored and cuts its last generation to the budget.
    run(
        &[
            "--algorithm",
            "ga",
            "--plant",
            "fopdt",
            "--budget",
            "210",
            "--out",
            "g",
            "-q",
        ],
        dir.path(),
    );
    let out = dir.path().join("g");
    let sizes: Vec<usize> = self::sizes(&out).into_values().collect();
    assert_eq!(sizes, [50, 48, 48, 48, 16]);
    assert_eq!(
        generations_line(&out),
        "- generations: 5 of 50 individuals, except 48 at generations 1–3 (the 2 elites \
         carried over without a new evaluation) and 16 at generation 4 (the last, cut to the \
         evaluation budget); 210 evaluations"
    );
    let summary = read(&out.join("summary.md"));
    assert!(
        summary.ends_with("generations: 5 of 50 individuals, except 48 at generations 1–3 (the 2 elites carried over without a new evaluation) and 16 at generation 4 (the last, cut to the evaluation budget)\n"),
        "{summary}"
    );
}

/// compare.csv as (header, rows).
fn compare_csv(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let csv = read(&dir.join("compare.csv"));
    let mut lines = csv.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// The `key=value` fields of `evaluate`'s `margins channel=<channel>` line.
fn evaluate_margins(stdout: &str, channel: &str) -> BTreeMap<String, f32> {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(&format!("margins channel={channel} ")))
        .unwrap();
    line.split_whitespace()
        .skip(2)
        .map(|kv| {
            let (k, v) = kv.split_once('=').unwrap();
            (k.to_string(), v.parse().unwrap())
        })
        .collect()
}

#[test]
fn compare_labels_its_two_best_numbers_and_gives_each_winner_s_margins_as_evaluate_does() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(
        &[
            "compare", "--plant", "fopdt", "--seeds", "1", "--budget", "100", "--out", "c",
        ],
        dir.path(),
    );
    let stdout = text(&o.stdout);
    // The table's train AE is the emitted gains'; the anytime table's is the best genome
    // evaluated: each says so, and why ep's differ.
    assert!(
        stdout.contains("| emitted gains' train AE median |"),
        "{stdout}"
    );
    assert!(
        stdout.contains("the best evaluated genome's training score"),
        "{stdout}"
    );
    assert!(stdout.contains("for every search but ep"), "{stdout}");
    // The margins table, one row per algorithm.
    assert!(
        stdout.contains("| algorithm | GM linear (dB) | PM linear (°) | Ms linear | GM angular (dB) | PM angular (°) | Ms angular |"),
        "{stdout}"
    );
    let (header, rows) = compare_csv(&dir.path().join("c"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let ep_plus = rows.iter().find(|r| r[0] == "ep-plus").unwrap();
    // The same gains, emitted by `tune` and read back by `evaluate`: the same margins.
    run(
        &[
            "--algorithm",
            "ep-plus",
            "--plant",
            "fopdt",
            "--seed",
            "1",
            "--budget",
            "100",
            "--out",
            "t",
            "--emit",
            "g.rs",
            "-q",
        ],
        dir.path(),
    );
    let evaluate = text(&run(&["evaluate", "--gains", "g.rs"], dir.path()).stdout);
    for channel in ["linear", "angular"] {
        let m = evaluate_margins(&evaluate, channel);
        for (column, key) in [("gm_db", "gm_db"), ("pm_deg", "pm_deg"), ("ms", "ms")] {
            let csv: f32 = ep_plus[col(&format!("{column}_{channel}"))]
                .parse()
                .unwrap();
            assert_eq!(
                csv, m[key],
                "{column}_{channel}: compare.csv against evaluate"
            );
        }
    }
    let ms = ep_plus[col("ms_linear")].parse::<f32>().unwrap();
    assert!(
        stdout.contains("| ep-plus | ") && stdout.contains(&format!("{ms:.2} |")),
        "{stdout}"
    );
}

#[test]
fn compare_max_ms_bounds_every_search() {
    let dir = tempfile::tempdir().unwrap();
    let bound = 1.6_f32;
    let o = run(
        &[
            "compare", "--plant", "fopdt", "--seeds", "1", "--budget", "200", "--out", "c",
            "--max-ms", "1.6",
        ],
        dir.path(),
    );
    assert!(text(&o.stdout).contains("under `--max-ms 1.6`"));
    run(
        &[
            "compare", "--plant", "fopdt", "--seeds", "1", "--budget", "200", "--out", "free", "-q",
        ],
        dir.path(),
    );
    let ms = |dir: &Path| {
        let (header, rows) = compare_csv(dir);
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        rows.iter()
            .filter(|r| !matches!(r[0].as_str(), "simc" | "ziegler-nichols"))
            .map(|r| {
                let m = |c: &str| r[col(c)].parse::<f32>().unwrap();
                (r[0].clone(), m("ms_linear").max(m("ms_angular")))
            })
            .collect::<Vec<_>>()
    };
    let bounded = ms(&dir.path().join("c"));
    let free = ms(&dir.path().join("free"));
    assert_eq!(bounded.len(), 5);
    for (algorithm, peak) in &bounded {
        assert!(
            *peak <= bound,
            "{algorithm}: Ms {peak} over --max-ms {bound}"
        );
    }
    // The bound changed something: without it some search's winner is above it.
    assert!(free.iter().any(|(_, peak)| *peak > bound), "{free:?}");
    // A bound that no loop can meet is a usage error naming the value.
    let o = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(["compare", "--out", "x", "--max-ms", "0.5"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("\"0.5\": a sensitivity peak bound is a number above 1"));
    assert!(!dir.path().join("x").exists());
}
