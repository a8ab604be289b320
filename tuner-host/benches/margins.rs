//! One candidate's margins (both channels), and its Ms alone (what `--max-ms` computes),
//! on a plant whose response is already computed,
//! against one training episode's cost; and computing a plant's response (once per run).
//!
//! `cargo bench -p tuner-host --bench margins -- --sample-size 20`
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use pid_nostd::Gains;
use plant_model::controller_setup::default_controller;
use plant_model::AnyPlant;
use std::hint::black_box;
use tuner_host::evaluation::{ClosedLoop, ScalarKind};
use tuner_host::genome::Channel;
use tuner_host::margins::{LoopForm, PlantResponse};

fn margins(c: &mut Criterion) {
    for name in ["fopdt", "sopdt", "husky"] {
        let plant = AnyPlant::preset(name).unwrap();
        let response = PlantResponse::new(&plant).unwrap();
        let config = default_controller(
            &plant,
            Gains::new(1.0, 2.0, 0.01),
            Gains::new(1.0, 2.0, 0.01),
        );
        c.bench_function(&format!("margins one candidate {name}"), |b| {
            b.iter(|| black_box(response.margins(black_box(&config), LoopForm::Effort)));
        });
        // What `--max-ms` asks of each candidate: Ms alone, both channels.
        c.bench_function(&format!("ms one candidate {name}"), |b| {
            b.iter(|| {
                let config = black_box(&config);
                black_box((
                    response.channel_ms(Channel::Linear, &config.linear, LoopForm::Effort, 1.6),
                    response.channel_ms(Channel::Angular, &config.angular, LoopForm::Effort, 1.6),
                ))
            });
        });
        // The cost they are measured against: one training episode of the same gains.
        let closed_loop = ClosedLoop::new(plant, ScalarKind::F32);
        let route = plant_model::Route::train();
        c.bench_function(&format!("episode {name}"), |b| {
            b.iter(|| black_box(closed_loop.fitness_from_rest(black_box(&config), &route)));
        });
        c.bench_function(&format!("plant response {name}"), |b| {
            b.iter(|| black_box(PlantResponse::new(black_box(&plant)).unwrap()));
        });
    }
}

criterion_group!(benches, margins);
criterion_main!(benches);
