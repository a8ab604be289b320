//! `--plot`: the figures parse, show the series they promise, do not change silently, and
//! are drawn on a machine with no terminal and no font; `report.md` reproduces its run.
//!
//! **Counting series.** plotters' SVG backend writes each line series as one `<polyline>`
//! with a point per sample. Axis ticks, legend keys and the step figure's marks are
//! `<polyline>`s of exactly two points, so a *line series* here is a `<polyline>` with
//! three points or more (the runs below have at least three generations). A band (the
//! population's min–max) is one `<polygon>`. In `compare.svg` a box is the one `<rect>`
//! with no fill and the boxes' blue outline, and every run is one `<circle>`.
//!
//! **Golden files.** `tests/golden/*.svg` are the figures of a tiny fixed-seed run (and
//! of fixed comparison rows), compared byte for byte. When a change to the figures, the
//! search or the plant is deliberate, regenerate them with
//! `UPDATE_GOLDEN=1 cargo test -p tuner-host --test suite -- plot::`, look at them, and commit them
//! with the change.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The tiny run of the golden files.
const TINY: [&str; 10] = [
    "--experiment",
    "2",
    "--plant",
    "morse-like",
    "--generations",
    "3",
    "--population",
    "4",
    "--seed",
    "1",
];

const RUN_FIGURES: [&str; 4] = ["params.svg", "ae.svg", "step.svg", "margins.svg"];

/// `tuner-host` with no terminal (stdin from /dev/null, output piped), no font
/// configuration, an empty home and nothing else of the caller's environment.
fn bare_tuner(home: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tuner-host"));
    c.env_clear()
        .env("HOME", home)
        .env("FONTCONFIG_FILE", "/dev/null")
        .env("XDG_DATA_HOME", home)
        .env("XDG_CONFIG_HOME", home)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

fn check(o: &Output) {
    assert!(
        o.status.success(),
        "tuner-host failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Runs the tiny run with `--plot` into `dir/out` and returns that directory.
fn tiny_run(dir: &Path, extra: &[&str]) -> PathBuf {
    let home = dir.join("home");
    std::fs::create_dir_all(&home).unwrap();
    let out = dir.join("out");
    let o = bare_tuner(&home)
        .args(TINY)
        .args(["--out".as_ref(), out.as_os_str()])
        .args(extra)
        .output()
        .unwrap();
    check(&o);
    out
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Line series, bands and every text of an SVG (see the module docs).
struct Figure {
    line_series: usize,
    bands: usize,
    texts: Vec<String>,
}

fn figure(svg: &str) -> Figure {
    let doc = roxmltree::Document::parse(svg).expect("the SVG is well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let elements = || doc.descendants().filter(|n| n.is_element());
    Figure {
        line_series: elements()
            .filter(|n| n.has_tag_name("polyline"))
            .filter(|n| {
                n.attribute("points")
                    .unwrap_or("")
                    .split_whitespace()
                    .count()
                    >= 3
            })
            .count(),
        bands: elements().filter(|n| n.has_tag_name("polygon")).count(),
        texts: elements()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text())
            .map(str::to_string)
            .collect(),
    }
}

fn has_text(f: &Figure, needle: &str) -> bool {
    f.texts.iter().any(|t| t.contains(needle))
}

#[test]
fn each_run_figure_parses_and_shows_its_series_titles_and_units() {
    let dir = tempfile::tempdir().unwrap();
    let out = tiny_run(dir.path(), &["--plot"]);

    let params = figure(&read(&out.join("params.svg")));
    // Two channels × k_p, k_i, k_d.
    assert_eq!(params.line_series, 6);
    for t in [
        "PID gains",
        "Linear velocity",
        "Angular velocity",
        "generation",
        "k_p",
    ] {
        assert!(has_text(&params, t), "params.svg has no {t:?}");
    }

    let ae = figure(&read(&out.join("ae.svg")));
    // Per channel: the best so far and the median (lines), the min–max band.
    assert_eq!((ae.line_series, ae.bands), (4, 2));
    for t in [
        "AE over generations",
        "(m/s",
        "(rad/s",
        "best AE so far",
        "min–max",
    ] {
        assert!(has_text(&ae, t), "ae.svg has no {t:?}");
    }

    let step = figure(&read(&out.join("step.svg")));
    // Two channels × two routes × desired, measured, command.
    assert_eq!(step.line_series, 12);
    for t in [
        "train route",
        "test route",
        "time (s)",
        "velocity (m/s)",
        "velocity (rad/s)",
        "command u",
        "rise ",
        "overshoot ",
        "steady-state error ",
    ] {
        assert!(has_text(&step, t), "step.svg has no {t:?}");
    }

    // Written atomically: no temporary file is left beside them.
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "temporary file left: {name}");
    }
}

/// `margins.svg`: per channel a Nyquist panel (L, the 1/Ms circle about −1, the unit
/// circle, the −1 point) and a Bode panel (magnitude and phase, the GM and PM marks),
/// captioned with the figures of the run's `margins` lines.
#[test]
fn margins_svg_draws_nyquist_with_the_ms_circle_and_bode_with_gm_and_pm() {
    let dir = tempfile::tempdir().unwrap();
    let out = tiny_run(dir.path(), &["--plot"]);
    let svg = read(&out.join("margins.svg"));
    let f = figure(&svg);
    for t in [
        "linear: Nyquist of L, Ms = ",
        "angular: Nyquist of L, Ms = ",
        "(circle: radius 1/Ms about −1)",
        "linear: Bode of L, GM = ",
        "angular: Bode of L, GM = ",
        "PM = ",
        "−1",
        "Re L",
        "|L| (dB)",
        "phase of L (°)",
        "frequency (rad/s)",
        "1/Ms circle about −1; GM",
    ] {
        assert!(has_text(&f, t), "margins.svg has no {t:?}: {:?}", f.texts);
    }
    // Per channel: L and its mirror, the 1/Ms circle, the unit circle, |L| and the phase.
    assert!(f.line_series >= 12, "{} line series", f.line_series);
    // The captions carry the run's own figures.
    let report = read(&out.join("report.md"));
    let ms = report
        .lines()
        .find(|l| l.starts_with("margins channel=linear "))
        .and_then(|l| l.split(' ').find_map(|kv| kv.strip_prefix("ms=")))
        .map(|v| v.parse::<f64>().unwrap())
        .expect("a margins line in report.md");
    let caption = f
        .texts
        .iter()
        .map(|t| t.trim())
        .find(|t| t.starts_with("linear: Nyquist of L, Ms = "))
        .unwrap();
    let shown: f64 = caption
        .trim_start_matches("linear: Nyquist of L, Ms = ")
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((shown - ms).abs() <= 0.01 * ms, "{caption} against ms={ms}");
}

#[test]
fn compare_svg_has_one_box_per_algorithm_and_a_dot_per_finished_run() {
    let rows: Vec<(String, f32)> = [
        ("ep", 0.036),
        ("ep", 0.041),
        ("ep", 0.039),
        ("random", 0.13),
        ("random", f32::NAN), // a failed run: no dot
        ("random", 0.19),
        ("simc", 0.107),
    ]
    .iter()
    .map(|(a, v)| (a.to_string(), *v))
    .collect();
    let svg = tuner_host::outputs::plot::compare_svg_string(&rows).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let boxes = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect"))
        .filter(|n| n.attribute("fill") == Some("none") && n.attribute("stroke") == Some("#0072B2"))
        .count();
    let dots = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle"))
        .count();
    assert_eq!((boxes, dots), (3, 6));
    let f = figure(&svg);
    for t in ["ep", "random", "simc", "test AE", "algorithm"] {
        assert!(has_text(&f, t), "compare.svg has no {t:?}");
    }
    golden("compare.svg", &svg);
}

#[test]
fn compare_plot_writes_a_valid_compare_svg() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let o = bare_tuner(dir.path())
        .args([
            "compare",
            "--plant",
            "morse-like",
            "--seeds",
            "2",
            "--budget",
            "24",
        ])
        .args(["--out".as_ref(), out.as_os_str()])
        .args(["--plot", "--quiet"])
        .output()
        .unwrap();
    check(&o);
    let svg = read(&out.join("compare.svg"));
    let doc = roxmltree::Document::parse(&svg).unwrap();
    // Two seeds of every algorithm, each a dot.
    let runs = read(&out.join("compare.csv")).lines().count() - 1;
    let dots = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle"))
        .count();
    assert_eq!(dots, runs);
}

/// Compares `actual` with `tests/golden/<name>`, or rewrites it with `UPDATE_GOLDEN=1`.
fn golden(name: &str, actual: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; create it with UPDATE_GOLDEN=1 cargo test -p tuner-host --test suite -- plot::",
            path.display()
        )
    });
    assert!(
        expected == actual,
        "{name} differs from {}: if the change is deliberate, run \
         UPDATE_GOLDEN=1 cargo test -p tuner-host --test suite -- plot:: and review the new file",
        path.display()
    );
}

#[test]
fn the_tiny_run_draws_the_golden_figures_without_a_terminal_or_any_font() {
    // `bare_tuner`: no tty, FONTCONFIG_FILE=/dev/null, an empty HOME, no other variable.
    let dir = tempfile::tempdir().unwrap();
    let out = tiny_run(dir.path(), &["--plot"]);
    for name in RUN_FIGURES {
        golden(name, &read(&out.join(name)));
    }
}

#[test]
fn the_same_seed_gives_the_same_figures_whatever_the_thread_count() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let one = tiny_run(a.path(), &["--plot", "--threads", "1"]);
    let two = tiny_run(b.path(), &["--plot", "--threads", "2"]);
    for name in RUN_FIGURES {
        assert!(
            read(&one.join(name)) == read(&two.join(name)),
            "{name} depends on the thread count"
        );
    }
}

#[test]
fn report_embeds_the_figures_and_its_command_line_reproduces_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = tiny_run(dir.path(), &["--plot"]);
    let report = read(&out.join("report.md"));
    assert!(report.contains("seed: 1"), "{report}");
    assert!(report.contains("plant: `morse-like`"), "{report}");
    assert!(report.contains("| Run | Type | k_p | k_i | k_d | AE train | AE test |"));
    let links: Vec<&str> = report
        .split("](")
        .skip(1)
        .filter_map(|rest| rest.split(')').next())
        .collect();
    assert_eq!(links, RUN_FIGURES, "{report}");
    for link in &links {
        assert!(out.join(link).is_file(), "{link} is not beside report.md");
    }

    // The quoted command, run again (into the same directory), redraws the same bytes.
    let command = report
        .lines()
        .skip_while(|l| *l != "```sh")
        .nth(1)
        .expect("a command block");
    let words: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(words[0], "tuner-host");
    assert!(
        words.contains(&"--plot") && words.contains(&"--seed"),
        "{command}"
    );
    let before: Vec<String> = RUN_FIGURES.iter().map(|n| read(&out.join(n))).collect();
    std::fs::remove_file(out.join("params.svg")).unwrap();
    check(&bare_tuner(dir.path()).args(&words[1..]).output().unwrap());
    let after: Vec<String> = RUN_FIGURES.iter().map(|n| read(&out.join(n))).collect();
    assert!(
        before == after,
        "the report's command drew different figures"
    );
}

#[test]
fn without_plot_there_are_no_figures_and_the_report_says_how_to_get_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = tiny_run(dir.path(), &[]);
    for name in RUN_FIGURES {
        assert!(!out.join(name).exists(), "{name} drawn without --plot");
    }
    let report = read(&out.join("report.md"));
    assert!(report.contains("with `--plot`"), "{report}");
    assert!(!report.contains("]("), "{report}");
}
