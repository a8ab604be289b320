//! The files of a run's output directory (`generations.csv`, `summary.csv`, `summary.md`,
//! `step_train.csv`, `step_test.csv`, SPEC §5) and the gains file's contents.

use super::atomic::{self, Durability, OutputError};
use super::emit::{self, GainsFile, Provenance};
use super::float_text;
use crate::evaluation::ClosedLoop;
use crate::genome::Channel;
use crate::run::{RunResult, RunSettings};
use crate::search::ep_plus::EpPlusSettings;
use crate::search::ga::GaSettings;
use crate::verdict::Verdict;
use plant_model::Sample;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// One CSV field formatted in place, with room for any `usize`, any `f32` in `{:?}` form
/// and any `f32` in `{:.2}` form (at most 20, 15 and 43 bytes), so writing one of those
/// cannot fail (longer text would be refused with `fmt::Error`, not cut).
#[derive(Clone, Copy)]
struct Field {
    bytes: [u8; 48],
    len: usize,
}

impl Default for Field {
    fn default() -> Self {
        Self {
            bytes: [0; 48],
            len: 0,
        }
    }
}

impl std::fmt::Write for Field {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        let room = self.bytes.get_mut(self.len..end).ok_or(std::fmt::Error)?;
        room.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl AsRef<[u8]> for Field {
    fn as_ref(&self) -> &[u8] {
        self.bytes.get(..self.len).unwrap_or_default()
    }
}

/// The gains file of a run, with its verdict's warnings and notes in the header.
pub fn gains_file(
    settings: &RunSettings,
    plant: &str,
    result: &RunResult,
    verdict: &Verdict,
) -> GainsFile {
    GainsFile {
        provenance: Provenance {
            command: settings.command.clone(),
            experiment: settings.experiment,
            algorithm: settings.algorithm.clone(),
            seed: settings.seed,
            generations: result.history.len(),
            population: settings.population,
        },
        plant: plant.to_string(),
        plant_params: Vec::new(),
        routes: Vec::new(),
        scalar: settings.scalar,
        ae_train: result.ae_train,
        ae_test: result.ae_test,
        config: result.config,
        ae_live: None,
        ae_live_robots: Vec::new(),
        warnings: verdict.warnings.clone(),
        notes: verdict.notes.clone(),
        robustness: verdict.robustness.clone(),
    }
}

/// Columns of `step_*.csv`.
pub const STEP_HEADER: [&str; 7] = [
    "t",
    "setpoint_linear",
    "measured_linear",
    "command_linear",
    "setpoint_angular",
    "measured_angular",
    "command_angular",
];

/// Writes a step response as CSV.
///
/// # Errors
/// As [`atomic::write_atomic`].
pub fn write_step_csv(
    path: &Path,
    durability: Durability,
    samples: &[Sample],
) -> Result<(), OutputError> {
    atomic::write_csv(
        path,
        durability,
        &STEP_HEADER,
        samples.iter().map(|s| {
            // Time on the 50 Hz grid (0.02 s), printed as such rather than as the f32
            // product (0.060000002); every signal in shortest round-trip form.
            let signals = [
                s.setpoint.linear,
                s.measurement.linear,
                s.command.linear,
                s.setpoint.angular,
                s.measurement.angular,
                s.command.angular,
            ];
            let mut row = [Field::default(); 7];
            let [t, values @ ..] = &mut row;
            let _ = write!(t, "{:.2}", s.t_s);
            let mut buffer = ryu::Buffer::new();
            for (field, v) in values.iter_mut().zip(signals) {
                let _ = float_text::write_debug_f32(field, &mut buffer, v);
            }
            row
        }),
    )
}

/// Columns of `generations.csv`.
pub const GENERATIONS_HEADER: [&str; 12] = [
    "generation",
    "individual",
    "kp_linear",
    "ki_linear",
    "kd_linear",
    "kp_angular",
    "ki_angular",
    "kd_angular",
    "ae_linear",
    "ae_angular",
    "best_linear",
    "best_angular",
];

/// What a results table calls the run: `Experiment <N> on <plant>` for the paper's EP
/// (one of its experiment presets), `<algorithm> on <plant>` for any other search.
pub fn run_name(settings: &RunSettings, plant: &str) -> String {
    match settings.algorithm.split_whitespace().next() {
        Some("ep") | None => format!("Experiment {} on {plant}", settings.experiment),
        Some(algorithm) => format!("{algorithm} on {plant}"),
    }
}

/// The paper's Table 3 for one run, as markdown: its first column names the run
/// ([`run_name`]).
pub fn summary_markdown(settings: &RunSettings, plant: &str, result: &RunResult) -> String {
    let run = run_name(settings, plant);
    let mut md = String::from(
        "| Run | Type | k_p | k_i | k_d | AE train | AE test |\n|---|---|---|---|---|---|---|\n",
    );
    for channel in Channel::BOTH {
        let g = result.best.gains(channel);
        let name = match channel {
            Channel::Linear => "Linear",
            Channel::Angular => "Angular",
        };
        md.push_str(&format!(
            "| {run} | {name} | {:.2e} | {:.2e} | {:.2e} | {:.4} | {:.4} |\n",
            g.kp,
            g.ki,
            g.kd,
            result.ae_train.of(channel),
            result.ae_test.of(channel)
        ));
    }
    md
}

/// How many generations the run had and of how many individuals, saying where a
/// generation differs from `settings.population` and why: `100 of 20 individuals`, or
/// `98 of 20 individuals, except 40 at generation 0 (the first generation) and 40 at
/// generation 59 (a restart: ...)`.
pub fn generations_text(settings: &RunSettings, result: &RunResult) -> String {
    let population = settings.population;
    let last = result.history.len().saturating_sub(1);
    let algorithm = settings
        .algorithm
        .split_whitespace()
        .next()
        .unwrap_or_default();
    let why = |i: usize, size: usize| -> String {
        if i == 0 {
            " (the first generation)".to_string()
        } else if i == last && size < population {
            " (the last, cut to the evaluation budget)".to_string()
        } else if algorithm == "ep-plus" {
            // EP+ draws a fresh first generation once every pool has been emptied, after
            // `patience` generations without progress (search::ep_plus).
            format!(
                " (a restart: every pool had stalled for {} generations)",
                EpPlusSettings::default().patience
            )
        } else if algorithm == "ga" {
            format!(
                " (the {} elites carried over without a new evaluation)",
                GaSettings::default().elites
            )
        } else {
            String::new()
        }
    };
    // (size, why, generations) of the generations that differ, by first appearance.
    let mut odd: Vec<(usize, String, Vec<usize>)> = Vec::new();
    for (i, generation) in result.history.iter().enumerate() {
        let size = generation.individuals.len();
        if size == population {
            continue;
        }
        let reason = why(i, size);
        match odd.iter_mut().find(|(s, r, _)| *s == size && *r == reason) {
            Some((_, _, at)) => at.push(i),
            None => odd.push((size, reason, vec![i])),
        }
    }
    let mut text = format!("{} of {population} individuals", result.history.len());
    let parts: Vec<String> = odd
        .iter()
        .map(|(size, reason, at)| {
            let plural = if at.len() == 1 { "" } else { "s" };
            format!("{size} at generation{plural} {}{reason}", ranges(at))
        })
        .collect();
    if !parts.is_empty() {
        let _ = write!(text, ", except {}", join_and(&parts));
    }
    text
}

/// Ascending generation numbers as ranges: `0 and 59`, `1–38`, `3, 7–9 and 12`.
fn ranges(at: &[usize]) -> String {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for &i in at {
        match runs.last_mut() {
            Some((_, end)) if *end + 1 == i => *end = i,
            _ => runs.push((i, i)),
        }
    }
    let items: Vec<String> = runs
        .iter()
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}–{b}")
            }
        })
        .collect();
    join_and(&items)
}

/// `a`, `a and b`, `a, b and c`.
fn join_and(items: &[String]) -> String {
    match items.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

/// Writes `generations.csv`, `summary.csv`, `summary.md`, `step_train.csv` and
/// `step_test.csv` into `dir` (created if needed), each with `durability`.
///
/// # Errors
/// The first file that could not be written.
pub fn write_outputs(
    dir: &Path,
    durability: Durability,
    settings: &RunSettings,
    closed_loop: &ClosedLoop,
    result: &RunResult,
) -> Result<(), OutputError> {
    atomic::create_dir(dir)?;
    // 12 numbers a row, 240 000 at a population of 2000 over 10 generations: written as
    // they are formatted, into one line buffer, in the `{:?}` text (float_text). Every
    // field is a number (digits, `.`, `-`, `e`, `NaN`, `inf`) and every header name a
    // plain word, so nothing is quoted: the bytes the csv writer wrote, without its
    // per-field work or a row of fields moved through an iterator (a fifth of the file's
    // cost). A generation's best so far is the same on each of its rows: formatted once.
    atomic::write_atomic(&dir.join("generations.csv"), durability, |w| {
        let mut line = GENERATIONS_HEADER.join(",");
        line.push('\n');
        w.write_all(line.as_bytes())?;
        let mut buffer = ryu::Buffer::new();
        let mut best = String::new();
        for (gi, gen) in result.history.iter().enumerate() {
            best.clear();
            for v in [gen.best_so_far.linear, gen.best_so_far.angular] {
                best.push(',');
                let _ = float_text::write_debug_f32(&mut best, &mut buffer, v);
            }
            for (ii, (genome, fit)) in gen.individuals.iter().enumerate() {
                line.clear();
                let _ = write!(line, "{gi},{ii}");
                let numbers = genome.0.iter().map(|&v| v as f32);
                for v in numbers.chain([fit.linear, fit.angular]) {
                    line.push(',');
                    let _ = float_text::write_debug_f32(&mut line, &mut buffer, v);
                }
                line.push_str(&best);
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
        }
        Ok(())
    })?;
    let summary_rows = Channel::BOTH.map(|channel| {
        let g = result.best.gains(channel);
        vec![
            settings.experiment.to_string(),
            channel.name().to_string(),
            format!("{:?}", g.kp),
            format!("{:?}", g.ki),
            format!("{:?}", g.kd),
            format!("{:?}", result.ae_train.of(channel)),
            format!("{:?}", result.ae_test.of(channel)),
        ]
    });
    atomic::write_csv(
        &dir.join("summary.csv"),
        durability,
        &[
            "experiment",
            "channel",
            "kp",
            "ki",
            "kd",
            "ae_train",
            "ae_test",
        ],
        summary_rows,
    )?;
    atomic::write_text(
        &dir.join("summary.md"),
        durability,
        &format!(
            "{}\nseed {}, {}, generations: {}\n",
            summary_markdown(settings, closed_loop.plant().name(), result),
            settings.seed,
            settings.algorithm,
            generations_text(settings, result)
        ),
    )?;
    for (name, route) in [
        ("step_train.csv", crate::routes::train()),
        ("step_test.csv", crate::routes::test()),
    ] {
        // The best config was already built once, so a ConfigError cannot happen here;
        // writing an empty response would still be honest about it.
        let samples = closed_loop
            .step_response(&result.config, &route)
            .map(|(_, s)| s)
            .unwrap_or_default();
        write_step_csv(&dir.join(name), durability, &samples)?;
    }
    Ok(())
}

/// Writes the gains file atomically, in the form its name asks for ([`emit::Form::of`]).
///
/// # Errors
/// As [`atomic::write_atomic`].
pub fn write_gains(path: &Path, file: &GainsFile) -> Result<(), OutputError> {
    atomic::write_text(path, Durability::Synced, &emit::Form::of(path).render(file))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A field holds the same text as `format!`, for the longest numbers there are.
    #[test]
    fn a_field_holds_what_format_writes() {
        let floats = [
            -f32::MIN_POSITIVE,
            -1.1754942e-38,
            -3.4028235e38,
            -1.0e-45,
            f32::MAX,
            0.1,
            -0.0,
            f32::NAN,
        ];
        for v in floats {
            let mut field = Field::default();
            write!(field, "{v:?}").unwrap();
            assert_eq!(field.as_ref(), format!("{v:?}").as_bytes());
        }
        for v in [-f32::MAX, 5.98, -0.0] {
            let mut field = Field::default();
            write!(field, "{v:.2}").unwrap();
            assert_eq!(field.as_ref(), format!("{v:.2}").as_bytes());
        }
        let mut field = Field::default();
        write!(field, "{}", usize::MAX).unwrap();
        assert_eq!(field.as_ref(), usize::MAX.to_string().as_bytes());
        assert!(write!(field, "{}", "x".repeat(29)).is_err());
    }
}
