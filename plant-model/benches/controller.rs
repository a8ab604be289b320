//! The controller alone on the two setups the tuner runs (`controller_setup`: the textbook
//! loop of `fopdt`/`morse-like`/`sopdt`, the Husky's firmware-grade loop), as issue 14's
//! "in the loop as in the bench" compares: one `Pid<f32>` updated 1000 times in a chain
//! (each update waits for the last, as in pid-nostd's own bench), eight `Pid<f32>` side by
//! side, and `PidLanes<8>` (the tuner's lanes). Time per iteration / 1000 is the time per
//! update (per lane-update for eight).
//!
//! `cargo bench -p plant-model --bench controller -- --warm-up-time 1 --measurement-time 3`
#![allow(missing_docs, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use pid_nostd::{Gains, Pid, PidConfig, PidLanes};
use plant_model::controller_setup::{husky_loop, textbook_loop};
use std::hint::black_box;

const SAMPLES: usize = 1000;
const SETPOINT: f32 = 0.3;

/// A measurement that rises toward the setpoint with a disturbance, so the output
/// saturates now and then.
fn measurements() -> Vec<f32> {
    (0..SAMPLES)
        .map(|k| {
            let t = k as f32 * 0.02;
            let disturbance = if (300..400).contains(&k) { -0.8 } else { 0.0 };
            SETPOINT * (1.0 - (-t / 0.5).exp()) + disturbance + 0.01 * (t * 7.0).sin()
        })
        .collect()
}

/// A setup's name, its loop (with gains in), and gains typical of a tuned run.
type Setup = (&'static str, fn(Gains<f32>) -> PidConfig<f32>, Gains<f32>);

fn setups() -> [Setup; 2] {
    [
        ("textbook", textbook_loop, Gains::new(0.8, 0.05, 0.004)),
        ("husky", husky_loop, Gains::new(1.5, 6.0, 0.01)),
    ]
}

fn controller(c: &mut Criterion) {
    let inputs = measurements();
    for (name, setup, gains) in setups() {
        let mut group = c.benchmark_group(format!("controller_{name}"));
        group.throughput(Throughput::Elements(SAMPLES as u64));
        let mut one = Pid::new(setup(gains)).expect("valid setup");
        group.bench_function(BenchmarkId::new("Pid-chained", SAMPLES), |b| {
            b.iter(|| {
                for &y in &inputs {
                    black_box(one.update(black_box(SETPOINT), black_box(y)));
                }
            })
        });
        let scaled = |i: usize| {
            let s = 0.5 + 0.1 * i as f32;
            Gains::new(gains.kp * s, gains.ki * s, gains.kd * s)
        };
        let mut eight: [Pid<f32>; 8] =
            core::array::from_fn(|i| Pid::new(setup(scaled(i))).expect("valid setup"));
        group.throughput(Throughput::Elements(8 * SAMPLES as u64));
        group.bench_function(BenchmarkId::new("Pid-x8", SAMPLES), |b| {
            b.iter(|| {
                for &y in &inputs {
                    for pid in eight.iter_mut() {
                        black_box(pid.update(black_box(SETPOINT), black_box(y)));
                    }
                }
            })
        });
        let mut lanes = PidLanes::from_lanes(&eight).expect("shared options");
        group.bench_function(BenchmarkId::new("PidLanes-8", SAMPLES), |b| {
            b.iter(|| {
                for &y in &inputs {
                    black_box(lanes.update(black_box([SETPOINT; 8]), black_box([y; 8])));
                }
            })
        });
        group.finish();
    }
}

criterion_group!(benches, controller);
criterion_main!(benches);
