//! What a comparison writes: `compare.csv` (one row per run, [`COMPARE_HEADER`]) and
//! `compare.md` (medians and spreads per algorithm).

use super::{anytime, CompareRow, COMPARE_HEADER, UNSEEN_VARIANTS};
use crate::genome::Channel;
use crate::margins::ChannelMargins;
use crate::outputs::atomic as output;
use crate::search::Algorithm;
use std::path::Path;

/// The `q`-quantile (0..=1) of `values` with linear interpolation; NaN for none.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let Some(last) = v.len().checked_sub(1) else {
        return f64::NAN;
    };
    let pos = q.clamp(0.0, 1.0) * last as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    let a = v.get(i).copied().unwrap_or(f64::NAN);
    let b = v.get(i + 1).copied().unwrap_or(a);
    a + frac * (b - a)
}

/// Linear + angular, in `f64`.
pub(super) fn sum(pair: (f32, f32)) -> f64 {
    f64::from(pair.0) + f64::from(pair.1)
}

/// The markdown summary of `rows` (see the module docs).
/// `max_ms`: the `--max-ms` bound every search ran under, if any.
pub fn markdown(
    rows: &[CompareRow],
    plant: &str,
    budget: u64,
    seeds: u64,
    max_ms: Option<f32>,
) -> String {
    let mut md = format!(
        "Plant `{plant}`, budget {budget} evaluations, seeds 1..={seeds}. AE = linear + angular.\n\
         Test: the paper's test route, nominal plant. Unseen variants: mean over {UNSEEN_VARIANTS} \
         plant variants (seeds not used in training) on the test route. Every AE in this \
         table is that of the gains the run emits, re-run from rest.\n\n"
    );
    if let Some(max_ms) = max_ms.filter(|m| m.is_finite()) {
        md.push_str(&format!(
            "Every search ran under `--max-ms {max_ms}`: a candidate whose Ms exceeded it was \
             infeasible (training score 1e30 × Ms). The classical rules are not searched: their \
             Ms is reported, not bounded.\n\n"
        ));
    }
    md.push_str(
        "| algorithm | evaluations | test AE median | test AE IQR | emitted gains' train AE median | unseen-variant AE median | unseen-variant AE IQR |\n\
         |---|---|---|---|---|---|---|\n",
    );
    let mut medians = Vec::new();
    for algorithm in Algorithm::ALL {
        let mine: Vec<&CompareRow> = rows.iter().filter(|r| r.algorithm == algorithm).collect();
        if mine.is_empty() {
            continue;
        }
        let test: Vec<f64> = mine.iter().map(|r| sum(r.ae_test)).collect();
        let train: Vec<f64> = mine.iter().map(|r| sum(r.ae_train)).collect();
        let unseen: Vec<f64> = mine.iter().map(|r| sum(r.unseen)).collect();
        let evals: Vec<f64> = mine.iter().map(|r| r.evaluations as f64).collect();
        let iqr = |v: &[f64]| quantile(v, 0.75) - quantile(v, 0.25);
        let cell = |v: f64| {
            if v.is_finite() {
                format!("{v:.4}")
            } else {
                "n/a".to_string()
            }
        };
        md.push_str(&format!(
            "| {} | {:.0} | {} | {} | {} | {} | {} |\n",
            mine.first().map_or("", |r| r.label.as_str()),
            quantile(&evals, 0.5),
            cell(quantile(&test, 0.5)),
            cell(iqr(&test)),
            cell(quantile(&train, 0.5)),
            cell(quantile(&unseen, 0.5)),
            cell(iqr(&unseen))
        ));
        medians.push((algorithm, quantile(&test, 0.5), quantile(&unseen, 0.5)));
    }
    let lowest = |pick: fn(&(Algorithm, f64, f64)) -> f64| {
        medians
            .iter()
            .filter(|m| pick(m).is_finite())
            .min_by(|a, b| pick(a).total_cmp(&pick(b)))
            .map_or("none", |m| m.0.name())
    };
    md.push_str(&format!(
        "\nLowest median test AE: {}. Lowest median unseen-variant AE: {}.\n",
        lowest(|m| m.1),
        lowest(|m| m.2)
    ));
    md.push_str(&anytime::failing_seeds_line(rows));
    md.push_str(&margins_table(rows));
    md.push_str(&anytime::markdown_table(
        rows,
        usize::try_from(budget).unwrap_or(usize::MAX),
    ));
    md
}

/// The median over seeds of `v`, infinities kept (an unstable loop's Ms is `inf`, a
/// missing crossover's margin too), NaN (no run) left out.
fn median_with_inf(values: impl Iterator<Item = f32>) -> f32 {
    let mut v: Vec<f32> = values.filter(|x| !x.is_nan()).collect();
    v.sort_by(f32::total_cmp);
    let n = v.len();
    match (v.get(n.saturating_sub(1) / 2), v.get(n / 2)) {
        (Some(&a), Some(&b)) if a == b => a,
        (Some(&a), Some(&b)) => a + 0.5 * (b - a),
        _ => f32::NAN,
    }
}

/// One channel's margins of `row`'s gains (`None`: the run produced none).
fn margins_of(row: &CompareRow, channel: Channel) -> Option<ChannelMargins> {
    row.margins.map(|m| match channel {
        Channel::Linear => m.linear,
        Channel::Angular => m.angular,
    })
}

/// The margins table of `compare.md`: per algorithm, the median over seeds of each
/// channel's gain margin, phase margin and Ms of the gains the runs emit.
fn margins_table(rows: &[CompareRow]) -> String {
    let mut md = String::from(
        "\nMargins of the emitted gains on the nominal plant (median over seeds; \
         docs/margins.md): gain margin GM in dB, phase margin PM in degrees, sensitivity peak \
         Ms (`inf`: unstable).\n\n\
         | algorithm | GM linear (dB) | PM linear (°) | Ms linear | GM angular (dB) | PM angular (°) | Ms angular |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
    );
    let cell = |v: f32, decimals: usize| {
        if v.is_finite() {
            format!("{v:.decimals$}")
        } else if v.is_nan() {
            "n/a".to_string()
        } else {
            format!("{v}")
        }
    };
    for algorithm in Algorithm::ALL {
        let mine: Vec<&CompareRow> = rows.iter().filter(|r| r.algorithm == algorithm).collect();
        let Some(first) = mine.first() else { continue };
        md.push_str(&format!("| {} |", first.label));
        for channel in Channel::BOTH {
            let of = |pick: fn(&ChannelMargins) -> f32| {
                median_with_inf(
                    mine.iter()
                        .map(|r| margins_of(r, channel).map_or(f32::NAN, |m| pick(&m))),
                )
            };
            let (gm, pm, ms) = (of(|m| m.gm_db), of(|m| m.pm_deg), of(|m| m.ms));
            md.push_str(&format!(
                " {} | {} | {} |",
                cell(gm, 1),
                cell(pm, 1),
                cell(ms, 2)
            ));
        }
        md.push('\n');
    }
    md
}

/// Writes `compare.csv` and `compare.md` into `dir`; `budget` is the comparison's
/// evaluation budget (anytime columns beyond it are empty).
///
/// # Errors
/// The first file that could not be written.
pub fn write(
    dir: &Path,
    rows: &[CompareRow],
    md: &str,
    budget: u64,
) -> Result<(), output::OutputError> {
    output::create_dir(dir)?;
    let f = |v: f32| format!("{v:?}");
    let budget = usize::try_from(budget).unwrap_or(usize::MAX);
    output::write_csv(
        &dir.join("compare.csv"),
        output::Durability::Synced,
        &COMPARE_HEADER,
        rows.iter().map(|r| {
            let mut row = vec![
                r.algorithm.name().to_string(),
                r.init.map_or(String::new(), |i| i.name().to_string()),
                r.seed.to_string(),
                r.evaluations.to_string(),
            ];
            for channel in Channel::BOTH {
                let g = r.gains.map(|g| g.gains(channel));
                row.extend(
                    [g.map(|g| g.kp), g.map(|g| g.ki), g.map(|g| g.kd)]
                        .map(|v| f(v.unwrap_or(f32::NAN))),
                );
            }
            row.extend(
                [
                    r.ae_train.0,
                    r.ae_train.1,
                    r.ae_test.0,
                    r.ae_test.1,
                    r.unseen.0,
                    r.unseen.1,
                ]
                .map(f),
            );
            row.extend(anytime::ANYTIME_BUDGETS.iter().map(|&b| {
                let v = anytime::best_after(r, b, budget);
                if v.is_finite() {
                    f(v)
                } else {
                    String::new()
                }
            }));
            for channel in Channel::BOTH {
                let m = margins_of(r, channel);
                row.extend(
                    [m.map(|m| m.gm_db), m.map(|m| m.pm_deg), m.map(|m| m.ms)]
                        .map(|v| f(v.unwrap_or(f32::NAN))),
                );
            }
            row.push(format!("{:.3}", r.wall_s));
            row
        }),
    )?;
    output::write_text(&dir.join("compare.md"), output::Durability::Synced, md)
}
