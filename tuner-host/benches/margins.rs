//! One candidate's margins (both channels) on a plant whose response is already computed,
//! against one training episode's cost; and computing a plant's response (once per run).
//!
//! `cargo bench -p tuner-host --bench margins -- --sample-size 20`
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use pid_nostd::Gains;
use plant_model::controller_setup::default_controller;
use plant_model::AnyPlant;
use std::hint::black_box;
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
        c.bench_function(&format!("plant response {name}"), |b| {
            b.iter(|| black_box(PlantResponse::new(black_box(&plant)).unwrap()));
        });
    }
}

criterion_group!(benches, margins);
criterion_main!(benches);
