//! Tuning on a budget: the warm start really starts at the SIMC gains and spends exactly
//! the budget, the anytime columns and table say what the history says, the seeds that
//! fail are named, the convergence figure is drawn, and the robust variants are the same
//! for the same seed.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use plant_model::{AnyPlant, Route};
use rand_core::SeedableRng;
use std::path::Path;
use std::process::{Command, Output};
use std::sync::atomic::AtomicBool;
use tuner_host::evaluation::objective;
use tuner_host::evaluation::{Evaluator, ScalarKind};
use tuner_host::genome::Genome;
use tuner_host::search::classical::{Classical, ExperimentSettings, Rule};
use tuner_host::search::ep::{EpSettings, Mutation};
use tuner_host::search::{self, Algorithm, Init, Limits, SearchBox, TunerRng};

const EP3: EpSettings = EpSettings {
    population: 20,
    mutation: Mutation::Scaled,
    elitist: false,
};

fn husky() -> AnyPlant {
    AnyPlant::preset("husky").unwrap()
}

fn simc_genome(plant: &AnyPlant) -> Genome {
    Classical::new(Rule::Simc, plant, &ExperimentSettings::default())
        .unwrap()
        .genome()
}

#[test]
fn a_warm_first_generation_is_the_simc_gains_and_points_close_around_them() {
    let plant = husky();
    let simc = simc_genome(&plant);
    for algorithm in [Algorithm::EpPlus, Algorithm::Ga, Algorithm::Pso] {
        let mut warm = algorithm
            .build_with(EP3, SearchBox::default(), &plant, Init::Simc)
            .unwrap();
        let mut cold = algorithm
            .build_with(EP3, SearchBox::default(), &plant, Init::Uniform)
            .unwrap();
        assert_eq!(
            warm.experiment_evaluations(),
            2,
            "{algorithm:?}: two step tests"
        );
        assert_eq!(cold.experiment_evaluations(), 0);
        let batch = warm.ask(&mut TunerRng::seed_from_u64(1));
        let uniform = cold.ask(&mut TunerRng::seed_from_u64(1));
        assert_eq!(
            batch[0], simc,
            "{algorithm:?}: the rule's own gains come first"
        );
        // Distance in decades from the SIMC gains, gene by gene.
        let decades = |g: &Genome| {
            g.0.iter()
                .zip(simc.0)
                .map(|(a, b)| (a / b).log10().abs())
                .fold(0.0_f64, f64::max)
        };
        let worst_warm = batch.iter().map(decades).fold(0.0, f64::max);
        let median_cold = {
            let mut d: Vec<f64> = uniform.iter().map(decades).collect();
            d.sort_by(f64::total_cmp);
            d[d.len() / 2]
        };
        // Spread 0.02 of six decades: 4.5 standard deviations is 0.54 decade.
        assert!(worst_warm < 0.6, "{algorithm:?}: {worst_warm} decades");
        assert!(
            median_cold > 1.0,
            "{algorithm:?}: a uniform start is far: {median_cold}"
        );
        assert!(batch.len() > 1 && batch[1..].iter().all(|g| *g != simc));
    }
}

#[test]
fn a_warm_search_spends_exactly_its_budget_and_never_loses_to_simc() {
    let plant = husky();
    let simc_ae = {
        let mut e = Evaluator::new(plant, Route::train(), ScalarKind::F32, false);
        e.evaluate(&[simc_genome(&plant)])[0].total()
    };
    for algorithm in [Algorithm::EpPlus, Algorithm::Ga, Algorithm::Pso] {
        for budget in [3, 25, 61] {
            let mut optimizer = algorithm
                .build_with(EP3, SearchBox::default(), &plant, Init::Simc)
                .unwrap();
            let mut evaluator = Evaluator::new(plant, Route::train(), ScalarKind::F32, false);
            let outcome = search::search(
                optimizer.as_mut(),
                &mut evaluator,
                7,
                Limits {
                    generations: usize::MAX,
                    evaluations: Some(budget),
                },
                &AtomicBool::new(false),
                &mut |_, _| {},
            )
            .unwrap();
            let scored: usize = outcome.history.iter().map(|g| g.individuals.len()).sum();
            assert_eq!(outcome.evaluations, budget, "{algorithm:?} {budget}");
            assert_eq!(
                scored + 2,
                budget,
                "{algorithm:?}: two step tests + the genomes"
            );
            assert!(
                outcome.fitness.total() <= simc_ae,
                "{algorithm:?} at {budget}: {} worse than SIMC's {simc_ae}",
                outcome.fitness.total()
            );
        }
    }
}

#[test]
fn robust_variants_are_the_same_for_the_same_seed() {
    let plant = husky();
    let a = objective::variant(&plant, 1_000_003).unwrap();
    let b = objective::variant(&plant, 1_000_003).unwrap();
    let c = objective::variant(&plant, 1_000_004).unwrap();
    let params = |p: &AnyPlant| match p {
        AnyPlant::Husky(h) => *h.params(),
        _ => panic!("a Husky variant"),
    };
    assert_eq!(params(&a), params(&b));
    assert_ne!(params(&a), params(&c));
    let nominal = params(&plant);
    assert!(params(&a).mass_kg >= nominal.mass_kg && params(&a).mass_kg <= nominal.mass_kg + 75.0);
    assert!((22.0..=29.0).contains(&params(&a).battery_voltage_v));
}

fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tuner-host"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn tuner-host")
}

#[test]
fn init_simc_is_refused_where_it_does_not_apply() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(&["--algorithm", "random", "--init", "simc"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--init"));
    assert!(!dir.path().join("runs").exists(), "nothing written");
}

#[test]
fn compare_records_the_anytime_columns_the_table_the_failing_seeds_and_the_figure() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(
        &[
            "compare", "--seeds", "2", "--budget", "100", "--init", "simc", "--out", "cmp",
            "--plot", "--quiet",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("cmp/compare.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let after: Vec<usize> = [25, 50, 100, 200, 400, 1000, 2000]
        .iter()
        .map(|n| col(&format!("train_ae_after_{n}")))
        .collect();
    let value = |row: &[&str], name: &str| row[col(name)].parse::<f64>().unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let simc_train = rows
        .iter()
        .filter(|r| r[0] == "simc")
        .map(|r| value(r, "ae_train_linear") + value(r, "ae_train_angular"))
        .next();
    assert!(simc_train.is_some());
    for row in &rows {
        let row = row.as_slice();
        let train = value(row, "ae_train_linear") + value(row, "ae_train_angular");
        let anytime: Vec<f64> = after[..3]
            .iter()
            .map(|&i| row[i].parse().unwrap())
            .collect();
        assert!(
            anytime.windows(2).all(|w| w[1] <= w[0]),
            "best so far never increases: {row:?}"
        );
        assert!(
            after[3..].iter().all(|&i| row[i].is_empty()),
            "beyond the budget: {row:?}"
        );
        let expected_init = match row[0] {
            "ga" | "pso" | "ep-plus" => "simc",
            _ => "",
        };
        assert_eq!(row[col("init")], expected_init, "{row:?}");
        match row[0] {
            // The rules spend 3 evaluations: every budget holds their one result.
            "simc" | "ziegler-nichols" => {
                assert!(
                    anytime.iter().all(|a| (a - train).abs() <= 1e-6 * train),
                    "{row:?}"
                );
            }
            // What a search reports is its best evaluated genome: the column at its budget.
            "ga" | "pso" | "ep-plus" | "random" => {
                let last: f64 = row[after[2]].parse().unwrap();
                assert!(
                    anytime[2] <= last && (last - train).abs() <= 1e-6 * train,
                    "{row:?}"
                );
            }
            _ => {}
        }
        if expected_init == "simc" {
            let at_25: f64 = row[after[0]].parse().unwrap();
            assert!(
                at_25 <= simc_train.unwrap_or(f64::INFINITY) + 1e-7,
                "{row:?}"
            );
        }
    }
    let md = std::fs::read_to_string(dir.path().join("cmp/compare.md")).unwrap();
    assert!(md.contains("| algorithm | 25 | 50 | 100 |"), "{md}");
    assert!(md.contains("| ep-plus (init simc) |"), "{md}");
    assert!(md.contains("Seeds that fail"), "{md}");
    let svg = std::fs::read_to_string(dir.path().join("cmp/convergence.svg")).unwrap();
    assert!(
        svg.contains("<polygon") && svg.contains("ep-plus (init simc)") && svg.contains("simc")
    );
}
