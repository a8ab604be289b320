//! Experiment 3 on `husky` (2000 evaluations) with 1 and 2 threads, against the bare
//! episodes it runs — the very same 2000 genomes plus the two scoring runs of the winner,
//! straight through `plant_model::run_episode` — so the difference is the tuner's cost.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use pid_nostd::{DualPid, DualPidConfig};
use plant_model::{run_episode, AnyPlant, Route};
use rayon::prelude::*;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use tuner_host::evaluation::plants::{self, PlantName};
use tuner_host::evaluation::{ClosedLoop, Evaluator, ScalarKind};
use tuner_host::run::{self, RunResult, RunSettings};
use tuner_host::search::ep::{Ep, EpSettings, Mutation};

fn settings() -> RunSettings {
    RunSettings {
        experiment: 3,
        generations: 100,
        population: 20,
        algorithm: "ep".into(),
        seed: 1,
        command: String::new(),
        scalar: ScalarKind::F32,
    }
}

fn experiment_3(threads: usize) -> RunResult {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let plant = plants::load(PlantName::Husky, None).unwrap();
    let mut evaluator = Evaluator::new(plant, Route::train(), ScalarKind::F32, false);
    let mut ep = Ep::new(EpSettings {
        population: 20,
        mutation: Mutation::Scaled,
        elitist: false,
    });
    let stop = AtomicBool::new(false);
    pool.install(|| run::run(&settings(), &mut ep, &mut evaluator, &stop, &mut |_, _| {}))
        .unwrap()
}

/// One bare episode: build the controller, run the route, return the AE sum.
fn bare(plant: &AnyPlant, config: &DualPidConfig<f32>, route: &Route) -> f32 {
    let mut pid = DualPid::new(*config).unwrap();
    let mut plant = *plant;
    let report = run_episode(&mut pid, &mut plant, route);
    report.linear.ae + report.angular.ae
}

fn bench(c: &mut Criterion) {
    let plant = plants::load(PlantName::Husky, None).unwrap();
    let closed_loop = ClosedLoop::new(plant, ScalarKind::F32);
    // The episodes experiment 3 runs: every individual on the train route, then the
    // winner on train and test.
    let result = experiment_3(1);
    let mut work: Vec<(DualPidConfig<f32>, Route)> = result
        .history
        .iter()
        .flat_map(|g| g.individuals.iter())
        .map(|(genome, _)| (closed_loop.config_for(genome), Route::train()))
        .collect();
    work.push((result.config, Route::train()));
    work.push((result.config, Route::test()));
    assert_eq!(work.len(), 2002);

    let mut group = c.benchmark_group("experiment3_husky");
    group.sample_size(10);
    group.bench_function("tuner_1_thread", |b| b.iter(|| black_box(experiment_3(1))));
    group.bench_function("tuner_2_threads", |b| b.iter(|| black_box(experiment_3(2))));
    group.bench_function("bare_episodes_1_thread", |b| {
        b.iter(|| {
            work.iter()
                .map(|(config, route)| bare(&plant, black_box(config), route))
                .sum::<f32>()
        })
    });
    let pool2 = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    group.bench_function("bare_episodes_2_threads", |b| {
        b.iter(|| {
            pool2.install(|| {
                work.par_iter()
                    .map(|(config, route)| bare(&plant, black_box(config), route))
                    .sum::<f32>()
            })
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
