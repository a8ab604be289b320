//! The performance work must not change a single output byte: fixed-seed runs of every
//! evaluation path (the paper's EP on each preset, a large batch, I16F16, carry-over, GA,
//! EP+ on robust variants, `compare`) and `evaluate` are hashed file by file and compared
//! with `tests/golden/outputs.fnv`, recorded with the code of `main` at a7fb40f, before
//! the optimizations of issue 14 reached it. A deliberate change of results (not of speed)
//! rewrites it with `UPDATE_GOLDEN=1 cargo test -p tuner-host --test suite --
//! bit_identical::`; a speed-up never may. Rewritten once since, for prose only: the
//! verdict paragraph of `report.md` (every `report.md` hash, no other file) now names the
//! three swings and the periodicity test that the check has required since 826bd0b.
//! Rewritten again for added lines only (issue 26, margins): `evaluate`'s two `margins`
//! lines, and in `gains.rs` and `report.md` those lines, the `verdict:` line and the
//! margins' warnings; every `generations.csv`, `summary.csv`, `step_*.csv` and
//! `compare.md` hash is unchanged, so every result is. Rewritten again for prose (issue 28,
//! first use 5 and 6; issue 26 in compare): the results tables of `report.md` and
//! `summary.md` name the run (`Experiment 3 on husky`, `ga on husky`) and their
//! generation count says where a generation differs from the population; `compare.md`
//! labels its train numbers and adds the margins table. Every `report.md`, `summary.md`
//! and the `compare.md` hash changed, no other file: gains files, CSVs and `evaluate`
//! are byte-equal.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// (name, arguments). Every run writes into `out/` and `gains.rs` of its own directory.
const RUNS: &[(&str, &str)] = &[
    ("husky-exp3", "--experiment 3 --seed 1"),
    (
        "fopdt-exp3",
        "--experiment 3 --plant fopdt --seed 1 --threads 1",
    ),
    (
        "fopdt-2000x2",
        "--plant fopdt --population 2000 --generations 2 --seed 3",
    ),
    (
        "morse-exp1",
        "--experiment 1 --plant morse-like --generations 30 --seed 2",
    ),
    (
        "husky-i16f16",
        "--scalar i16f16 --generations 20 --population 7 --seed 4",
    ),
    (
        "morse-carry-over",
        "--plant morse-like --carry-over --generations 20 --seed 5",
    ),
    (
        "husky-ga",
        "--algorithm ga --budget 300 --seed 6 --threads 2",
    ),
    (
        "husky-ep-plus-robust",
        "--algorithm ep-plus --budget 120 --robust 2 --seed 7",
    ),
];

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn tuner(args: &[&str], cwd: &Path) -> Vec<u8> {
    let o = Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn tuner-host");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o.stdout
}

/// Every file under `dir`, sorted, with its hash.
fn hash_tree(dir: &Path, prefix: &str, lines: &mut Vec<String>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            hash_tree(&path, &format!("{prefix}{name}/"), lines);
        } else {
            let bytes = std::fs::read(&path).unwrap();
            lines.push(format!("{prefix}{name} {:016x}", fnv1a(&bytes)));
        }
    }
}

fn outputs() -> String {
    let mut lines = Vec::new();
    for (name, args) in RUNS {
        let dir = tempfile::tempdir().unwrap();
        let mut all: Vec<&str> = args.split_whitespace().collect();
        all.extend_from_slice(&["--quiet", "--out", "out"]);
        if !args.contains("--carry-over") {
            all.extend_from_slice(&["--emit", "gains.rs"]);
        }
        tuner(&all, dir.path());
        let mut files = Vec::new();
        hash_tree(dir.path(), "", &mut files);
        if dir.path().join("gains.rs").exists() {
            for route in ["train", "test"] {
                let args = ["evaluate", "--gains", "gains.rs", "--route", route];
                let stdout = tuner(&args, dir.path());
                files.push(format!("evaluate-{route} {:016x}", fnv1a(&stdout)));
            }
        }
        lines.extend(files.into_iter().map(|f| format!("{name} {f}")));
    }
    let dir = tempfile::tempdir().unwrap();
    let compare = [
        "compare", "--plant", "fopdt", "--seeds", "2", "--budget", "200", "--out", "out",
    ];
    tuner(&compare, dir.path());
    // `compare.csv` has a wall-clock column; its other columns are covered by compare.md.
    let md = std::fs::read(dir.path().join("out/compare.md")).unwrap();
    lines.push(format!("compare compare.md {:016x}", fnv1a(&md)));
    let mut text = String::new();
    for line in lines {
        writeln!(text, "{line}").unwrap();
    }
    text
}

#[test]
fn fixed_seed_outputs_are_byte_for_byte_those_recorded_before_the_optimizations() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/outputs.fnv");
    let actual = outputs();
    if std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        std::fs::write(&path, &actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap();
    let differ: Vec<_> = expected
        .lines()
        .zip(actual.lines())
        .filter(|(e, a)| e != a)
        .map(|(e, _)| e.rsplit_once(' ').map_or(e, |(what, _)| what))
        .collect();
    assert!(
        differ.is_empty() && expected.lines().count() == actual.lines().count(),
        "outputs differ from {}: {differ:?}",
        path.display()
    );
}
