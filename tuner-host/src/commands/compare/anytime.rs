//! What a comparison says about a *budget*: the best training score each run had after
//! 25, 50, … evaluations (read off the run's own history, so one run per algorithm and
//! seed gives every budget), the seeds that fail, and the curves of `convergence.svg`.

use super::{quantile, sum, CompareRow};
use crate::outputs::plot::{ConvergenceCurve, ConvergenceMarker};
use crate::search::Algorithm;
use crate::search::Generation;

/// The budgets of the anytime columns and table, evaluations.
pub const ANYTIME_BUDGETS: [usize; 7] = [25, 50, 100, 200, 400, 1000, 2000];

/// A seed "fails" when its train AE is more than this fraction above its algorithm's
/// median.
pub const FAILING_SEED_MARGIN: f64 = 0.10;

/// Best training score (linear + angular, the objective's) after each evaluation of a
/// run: entry `k` is the best among the genomes evaluated within the first `k + 1`
/// evaluations, the optimizer's own `experiments` counted first (NaN while only those
/// have run).
pub fn progress(history: &[Generation], experiments: usize) -> Vec<f32> {
    let mut out = vec![f32::NAN; experiments];
    let mut best = f32::INFINITY;
    for (_, fitness) in history.iter().flat_map(|g| &g.individuals) {
        best = best.min(fitness.total());
        out.push(best);
    }
    out
}

/// The best training score of `row` after `budget` evaluations: NaN beyond the
/// comparison's `run_budget` (never run) or before the first genome was evaluated; a run
/// that stopped early (a classical rule) keeps its final best.
pub fn best_after(row: &CompareRow, budget: usize, run_budget: usize) -> f32 {
    if budget > run_budget || budget == 0 {
        return f32::NAN;
    }
    row.progress
        .get(budget - 1)
        .or(row.progress.last())
        .copied()
        .unwrap_or(f32::NAN)
}

fn cell(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "n/a".to_string()
    }
}

/// The anytime table of `compare.md`: the median over seeds of each algorithm's best
/// train AE after each budget up to `run_budget`.
pub fn markdown_table(rows: &[CompareRow], run_budget: usize) -> String {
    let budgets: Vec<usize> = ANYTIME_BUDGETS
        .into_iter()
        .filter(|b| *b <= run_budget)
        .collect();
    if budgets.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "\nAnytime: median over seeds of the best evaluated genome's training score (train \
         AE, linear + angular, with the default objective) after N evaluations, read off each \
         run's history. With the default objective it equals the emitted gains' train AE \
         above for every search but ep, which emits the best linear triple paired with the \
         best angular triple (the paper's per-channel selection), a pairing it may never \
         have evaluated.\n\n\
         | algorithm |",
    );
    for b in &budgets {
        md.push_str(&format!(" {b} |"));
    }
    md.push_str("\n|---|");
    md.push_str(&"---:|".repeat(budgets.len()));
    md.push('\n');
    for algorithm in Algorithm::ALL {
        let mine: Vec<&CompareRow> = rows.iter().filter(|r| r.algorithm == algorithm).collect();
        if mine.is_empty() {
            continue;
        }
        md.push_str(&format!(
            "| {} |",
            mine.first().map_or("", |r| r.label.as_str())
        ));
        for b in &budgets {
            let values: Vec<f64> = mine
                .iter()
                .map(|r| f64::from(best_after(r, *b, run_budget)))
                .collect();
            md.push_str(&format!(" {} |", cell(quantile(&values, 0.5))));
        }
        md.push('\n');
    }
    md
}

/// The line naming every algorithm whose worst seed's train AE is more than
/// [`FAILING_SEED_MARGIN`] above its median (the seed, its AE and the median).
pub fn failing_seeds_line(rows: &[CompareRow]) -> String {
    let mut found = Vec::new();
    for algorithm in Algorithm::ALL {
        let mine: Vec<&CompareRow> = rows.iter().filter(|r| r.algorithm == algorithm).collect();
        let values: Vec<f64> = mine.iter().map(|r| sum(r.ae_train)).collect();
        let median = quantile(&values, 0.5);
        // A failed run (NaN) is the worst there is.
        let worst = mine
            .iter()
            .max_by(|a, b| {
                let key = |r: &CompareRow| {
                    let v = sum(r.ae_train);
                    if v.is_finite() {
                        v
                    } else {
                        f64::INFINITY
                    }
                };
                key(a).total_cmp(&key(b))
            })
            .copied();
        let Some(worst) = worst else { continue };
        let w = sum(worst.ae_train);
        if median.is_finite() && (!w.is_finite() || w > median * (1.0 + FAILING_SEED_MARGIN)) {
            found.push(format!(
                "{} (seed {}: {} against a median of {})",
                worst.label,
                worst.seed,
                cell(w),
                cell(median)
            ));
        }
    }
    let margin = FAILING_SEED_MARGIN * 100.0;
    if found.is_empty() {
        format!("Seeds that fail (train AE more than {margin:.0} % above the algorithm's median): none.\n")
    } else {
        format!(
            "Seeds that fail (train AE more than {margin:.0} % above the algorithm's median): {}.\n",
            found.join("; ")
        )
    }
}

/// Evaluation counts of the convergence curves: about 12 per decade from 3 to `budget`.
fn grid(budget: usize) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    let top = (budget.max(3) as f64).log10();
    let steps = ((top - 3f64.log10()) * 12.0).ceil().max(1.0) as usize;
    for i in 0..=steps {
        let v = 10f64.powf(3f64.log10() + (top - 3f64.log10()) * i as f64 / steps as f64);
        let n = (v.round() as usize).clamp(3, budget.max(3));
        if out.last() != Some(&n) {
            out.push(n);
        }
    }
    out
}

/// The curves (searches) and markers (classical rules) of `convergence.svg`.
pub fn convergence(
    rows: &[CompareRow],
    run_budget: usize,
) -> (Vec<ConvergenceCurve>, Vec<ConvergenceMarker>) {
    let (mut curves, mut markers) = (Vec::new(), Vec::new());
    let grid = grid(run_budget);
    for algorithm in Algorithm::ALL {
        let mine: Vec<&CompareRow> = rows.iter().filter(|r| r.algorithm == algorithm).collect();
        let Some(first) = mine.first() else { continue };
        if matches!(algorithm, Algorithm::Simc | Algorithm::ZieglerNichols) {
            let values: Vec<f64> = mine.iter().map(|r| sum(r.ae_train)).collect();
            let evaluations: Vec<f64> = mine.iter().map(|r| r.evaluations as f64).collect();
            markers.push(ConvergenceMarker {
                name: first.label.clone(),
                evaluations: quantile(&evaluations, 0.5),
                ae: quantile(&values, 0.5),
            });
            continue;
        }
        let points = grid
            .iter()
            .filter_map(|&n| {
                let values: Vec<f64> = mine
                    .iter()
                    .map(|r| f64::from(best_after(r, n, run_budget)))
                    .collect();
                let median = quantile(&values, 0.5);
                median.is_finite().then(|| {
                    (
                        n as f64,
                        quantile(&values, 0.25),
                        median,
                        quantile(&values, 0.75),
                    )
                })
            })
            .collect();
        curves.push(ConvergenceCurve {
            name: first.label.clone(),
            points,
        });
    }
    (curves, markers)
}
