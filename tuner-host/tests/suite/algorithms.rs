//! Every algorithm behind the one `Optimizer` interface: it finds the optimum of a cheap
//! analytic function, it tunes a FOPDT plant about as well as (or better than) the SIMC
//! rule whose gains are known in closed form, it spends exactly its budget, and the
//! classical rules measure what theory says they should.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

use plant_model::{AnyPlant, Fopdt, FopdtParams, Route};
use std::sync::atomic::AtomicBool;
use tuner_host::evaluation::{ClosedLoop, Evaluator, Objective, ScalarKind};
use tuner_host::genome::{Channel, Fitness, Genome};
use tuner_host::run::{self, RunSettings};
use tuner_host::search::classical::{self, ExperimentSettings, FopdtModel};
use tuner_host::search::ep::{EpSettings, Mutation};
use tuner_host::search::{self, Algorithm, Limits, SearchBox, Selection};

const EP3: EpSettings = EpSettings {
    population: 20,
    mutation: Mutation::Scaled,
    elitist: false,
};

/// The optimum of the analytic test function: inside the paper's initial box (so the
/// paper's EP can reach it) and inside the shared search box.
const TARGET: [f64; 6] = [0.1, 0.01, 0.001, 0.2, 0.02, 0.002];

/// A shifted sphere in log10 of the gains, per channel: 0 at `TARGET`, and 0.01 means
/// the gains are on average within a factor 10^0.058 ≈ 1.14 of it.
fn sphere(batch: &[Genome]) -> Vec<Fitness> {
    batch
        .iter()
        .map(|g| {
            let d = |i: usize| (g.0[i].max(1e-300).log10() - TARGET[i].log10()).powi(2);
            Fitness {
                linear: (d(0) + d(1) + d(2)) as f32,
                angular: (d(3) + d(4) + d(5)) as f32,
            }
        })
        .collect()
}

fn fopdt() -> AnyPlant {
    AnyPlant::Fopdt(Fopdt::new(FopdtParams::default(), FopdtParams::default()).unwrap())
}

fn search_sphere(algorithm: Algorithm, seed: u64, budget: usize) -> search::SearchOutcome {
    search_fn(algorithm, seed, budget, &mut sphere)
}

fn search_fn(
    algorithm: Algorithm,
    seed: u64,
    budget: usize,
    objective: &mut dyn Objective,
) -> search::SearchOutcome {
    let mut optimizer = algorithm
        .build(EP3, SearchBox::default(), &fopdt())
        .unwrap();
    let limits = Limits {
        generations: usize::MAX,
        evaluations: Some(budget),
    };
    search::search(
        optimizer.as_mut(),
        objective,
        seed,
        limits,
        &AtomicBool::new(false),
        &mut |_, _| {},
    )
    .unwrap()
}

#[test]
fn every_search_reaches_the_optimum_of_a_shifted_sphere() {
    // (algorithm, largest sphere value of the best at 2000 evaluations)
    let expected = [
        (Algorithm::EpPlus, 1e-4),
        (Algorithm::Ga, 0.05),
        (Algorithm::Pso, 1e-4),
        // The floor: 2000 points in six decades per gene land about half a decade away.
        (Algorithm::Random, 2.5),
        // The paper's EP stops once both channels are below 0.01.
        (Algorithm::Ep, 0.05),
    ];
    for (algorithm, bound) in expected {
        for seed in 1..=3 {
            let out = search_sphere(algorithm, seed, 2000);
            let total = out.fitness.total();
            assert!(
                total < bound,
                "{} seed {seed}: {total} >= {bound} at {:?}",
                algorithm.name(),
                out.best
            );
        }
    }
}

#[test]
fn the_budget_is_spent_exactly() {
    // 2003 is no multiple of any batch size (20, 50, 40): the last batch is cut. The
    // sphere is lifted by 1 so that the paper's EP's stop rule (AE < 0.01) cannot end it.
    let mut lifted = |batch: &[Genome]| {
        sphere(batch)
            .into_iter()
            .map(|f| Fitness {
                linear: f.linear + 1.0,
                angular: f.angular + 1.0,
            })
            .collect::<Vec<_>>()
    };
    for algorithm in [
        Algorithm::Ep,
        Algorithm::Ga,
        Algorithm::Pso,
        Algorithm::Random,
        Algorithm::EpPlus,
    ] {
        let out = search_fn(algorithm, 7, 2003, &mut lifted);
        let scored: usize = out.history.iter().map(|g| g.individuals.len()).sum();
        assert_eq!(out.evaluations, 2003, "{}", algorithm.name());
        assert_eq!(scored, 2003, "{}", algorithm.name());
    }
    // The classical rules: two plant experiments and one scoring of their gains.
    for algorithm in [Algorithm::ZieglerNichols, Algorithm::Simc] {
        let out = search_sphere(algorithm, 7, 2000);
        assert_eq!(out.evaluations, 3, "{}", algorithm.name());
        assert_eq!(out.history.len(), 1);
    }
}

#[test]
fn simc_returns_the_closed_form_gains_of_a_fopdt_plant() {
    // K = 1, τ = 0.25 s, θ = 0.04 s; improved SIMC with τc = θ:
    // τ' = τ + θ/3, Kc = τ'/(K·2θ), τI = min(τ', 8θ), τD = θ/3, then series → parallel.
    for (gain, tau, theta) in [(1.0, 0.25, 0.04), (2.0, 0.5, 0.1), (0.5, 0.1, 0.02)] {
        let p = FopdtParams {
            gain,
            time_constant_s: tau,
            dead_time_s: theta,
        };
        let plant = AnyPlant::Fopdt(Fopdt::new(p, p).unwrap());
        let (k, t, th) = (f64::from(gain), f64::from(tau), f64::from(theta));
        let tau1 = t + th / 3.0;
        let kc = tau1 / (k * 2.0 * th);
        let ti = tau1.min(8.0 * th);
        let td = th / 3.0;
        let expected = [kc * (1.0 + td / ti), kc / ti, kc * td];
        let settings = ExperimentSettings {
            step_samples: 1000,
            ..ExperimentSettings::default()
        };
        let model = classical::step_experiment(&plant, Channel::Linear, &settings).unwrap();
        for (got, want) in [
            (model.gain, k),
            (model.time_constant_s, t),
            (model.dead_time_s, th),
        ] {
            assert!((got - want).abs() < 1e-3 * want.max(0.1), "fit {model:?}");
        }
        let got = classical::simc_gains(&model);
        for (g, e) in got.iter().zip(expected) {
            assert!((g - e).abs() < 5e-3 * e, "simc {got:?} vs {expected:?}");
        }
    }
    assert_eq!(
        classical::simc_gains(&FopdtModel {
            gain: 1.0,
            time_constant_s: 0.25,
            dead_time_s: 0.04
        })
        .map(|g| (g * 1e4).round() / 1e4),
        [3.4583, 12.5, 0.0439]
    );
}

#[test]
fn the_relay_finds_the_ultimate_point_of_a_fopdt_plant() {
    // Continuous FOPDT with θ plus half a sample of zero-order hold: the phase crossover
    // ω solves atan(ωτ) + ω·θ_eff = π, and Ku = sqrt(1 + (ωτ)²)/K. The relay's describing
    // function is an approximation (it ignores the square wave's harmonics, and the relay
    // acts only at the 50 Hz samples): it underestimates Ku by about a quarter here.
    let (k, tau, theta) = (1.0_f64, 0.25_f64, 0.04_f64 + 0.01);
    let mut w = 1.0;
    for _ in 0..200 {
        let f = (w * tau).atan() + w * theta - std::f64::consts::PI;
        let df = tau / (1.0 + (w * tau).powi(2)) + theta;
        w -= f / df;
    }
    let (ku, tu) = (
        (1.0 + (w * tau).powi(2)).sqrt() / k,
        2.0 * std::f64::consts::PI / w,
    );
    let point =
        classical::relay_experiment(&fopdt(), Channel::Linear, &ExperimentSettings::default())
            .unwrap();
    assert!((point.gain / ku - 1.0).abs() < 0.3, "{point:?} vs Ku {ku}");
    assert!(
        (point.period_s / tu - 1.0).abs() < 0.2,
        "{point:?} vs Tu {tu}"
    );
}

fn tune_fopdt(algorithm: Algorithm, seed: u64) -> f32 {
    let plant = fopdt();
    let reporter = ClosedLoop::new(plant, ScalarKind::F32);
    let mut objective = Evaluator::new(plant, Route::train(), ScalarKind::F32, false);
    let mut optimizer = algorithm.build(EP3, SearchBox::default(), &plant).unwrap();
    let settings = RunSettings {
        experiment: 3,
        generations: usize::MAX,
        population: algorithm.batch(&EP3),
        algorithm: algorithm.name().into(),
        seed,
        command: String::new(),
        scalar: ScalarKind::F32,
    };
    let limits = Limits {
        generations: usize::MAX,
        evaluations: Some(2000),
    };
    let result = run::run_with(
        &settings,
        limits,
        optimizer.as_mut(),
        &mut objective,
        &reporter,
        &AtomicBool::new(false),
        &mut |_, _| {},
    )
    .unwrap();
    result.ae_train.total()
}

#[test]
fn every_algorithm_tunes_a_fopdt_plant_near_the_simc_gains() {
    let simc = tune_fopdt(Algorithm::Simc, 1);
    // SIMC is not AE-optimal, but a good AE tuner lands close to (or below) it.
    for (algorithm, factor) in [
        (Algorithm::EpPlus, 1.0),
        (Algorithm::Pso, 1.05),
        (Algorithm::Ga, 1.3),
        (Algorithm::Random, 2.5),
        (Algorithm::ZieglerNichols, 1.6),
        (Algorithm::Ep, 4.0),
    ] {
        let ae = tune_fopdt(algorithm, 2);
        assert!(
            ae <= simc * factor,
            "{}: AE {ae} > {factor} × SIMC's {simc}",
            algorithm.name()
        );
    }
}

/// What the figures and `generations.csv` show is the individual that is emitted: the last
/// generation's best is the run's, its best-so-far is that individual's score, the score
/// never rises (per channel for the per-channel selection, the sum otherwise), and the
/// score is one the individual (or, per channel, its triple) really got.
#[test]
fn every_algorithm_s_best_so_far_is_the_emitted_individual_s_and_never_rises() {
    let plant = fopdt();
    for algorithm in Algorithm::ALL {
        let mut objective = Evaluator::new(plant, Route::train(), ScalarKind::F32, false);
        let outcome = search_fn(algorithm, 3, 200, &mut objective);
        let name = algorithm.name();
        let last = outcome.history.last().unwrap();
        assert_eq!(last.best, outcome.best, "{name}");
        assert_eq!(last.best_so_far, outcome.fitness, "{name}");
        let scores: Vec<Fitness> = outcome.history.iter().map(|g| g.best_so_far).collect();
        let individuals = || outcome.history.iter().flat_map(|g| g.individuals.iter());
        match outcome.selection {
            Selection::PerChannel => {
                for channel in Channel::BOTH {
                    assert!(
                        scores
                            .windows(2)
                            .all(|w| w[1].of(channel) <= w[0].of(channel)),
                        "{name} {}: rose",
                        channel.name()
                    );
                    assert!(
                        individuals()
                            .any(|(g, f)| g.triple(channel) == outcome.best.triple(channel)
                                && f.of(channel) == outcome.fitness.of(channel)),
                        "{name}: the emitted {} triple was not evaluated with that AE",
                        channel.name()
                    );
                }
            }
            Selection::Total => {
                assert!(
                    scores.windows(2).all(|w| w[1].total() <= w[0].total()),
                    "{name}: the sum rose"
                );
                assert!(
                    individuals().any(|(g, f)| *g == outcome.best && *f == outcome.fitness),
                    "{name}: the emitted genome was not evaluated with that score"
                );
            }
        }
        let expected = if algorithm == Algorithm::Ep {
            Selection::PerChannel
        } else {
            Selection::Total
        };
        assert_eq!(outcome.selection, expected, "{name}");
    }
}
