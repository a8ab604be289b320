//! `identify` on a simulated 10-minute log (steps on both channels, noise std 0.005):
//! `fopdt` and `sopdt` (goal ≤ 1 s each), and `husky` (goal ≤ 30 s; its fit reads at most
//! the first 60 s, `husky_fit::MAX_FIT_SAMPLES`, and simulates the whole log once for
//! `fit_percent`). One thread: the fits are sequential.
//!
//! `cargo bench -p tuner-host --bench identify -- --sample-size 10`
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/suite/support/logs.rs"]
mod logs;

use criterion::{criterion_group, criterion_main, Criterion};
use pid_nostd::Twist;
use plant_model::{
    Fopdt, FopdtParams, Husky, HuskyParams, Plant, SensorNoise, Sopdt, SopdtParams, VariantBounds,
};
use std::hint::black_box;
use tuner_host::identify::log::{Log, RawLog};
use tuner_host::identify::resample::Timed;
use tuner_host::identify::{identify, ModelKind};

const MINUTES: f64 = 10.0;

/// A `MINUTES` log of `plant` under steps of `amplitude`, as a reader would give it.
fn log_of(plant: &mut impl Plant, amplitude: Twist<f32>) -> Log {
    let commands = logs::steps(MINUTES * 60.0, 9, amplitude);
    let measured = logs::run_open_loop(plant, &commands);
    let timed = |k: usize, v: Twist<f32>| Timed {
        t_s: k as f64 * 0.02,
        value: Twist::new(f64::from(v.linear), f64::from(v.angular)),
    };
    let raw = RawLog {
        commands: commands
            .iter()
            .enumerate()
            .map(|(k, &u)| timed(k, u))
            .collect(),
        measurements: measured
            .iter()
            .enumerate()
            .map(|(k, &y)| timed(k, y))
            .collect(),
    };
    Log::from_raw(&raw).unwrap()
}

fn bench(c: &mut Criterion) {
    let noise = SensorNoise::new(0.005, 0.005, 9);
    let f = |gain, tau, theta| FopdtParams {
        gain,
        time_constant_s: tau,
        dead_time_s: theta,
    };
    let mut fopdt = Fopdt::new(f(1.3, 0.4, 0.05), f(2.2, 0.15, 0.09))
        .unwrap()
        .with_noise(noise)
        .unwrap();
    let s = |gain, tau, tau2, theta| SopdtParams {
        gain,
        time_constant_s: tau,
        time_constant2_s: tau2,
        dead_time_s: theta,
    };
    let mut sopdt = Sopdt::new(s(1.2, 0.5, 0.12, 0.03), s(2.0, 0.3, 0.2, 0.05))
        .unwrap()
        .with_noise(noise)
        .unwrap();
    let mut husky = Husky::new(HuskyParams {
        noise,
        ..HuskyParams::A200.variant(1, &VariantBounds::default())
    })
    .unwrap();
    let unit = Twist::new(1.0, 1.0);
    // Effort kept inside the linear range: |linear| + |angular| below 1 (README advice).
    let effort = Twist::new(0.5, 0.4);
    let cases = [
        ("fopdt 10 min", ModelKind::Fopdt, log_of(&mut fopdt, unit)),
        ("sopdt 10 min", ModelKind::Sopdt, log_of(&mut sopdt, unit)),
        ("husky 10 min", ModelKind::Husky, log_of(&mut husky, effort)),
    ];
    let mut group = c.benchmark_group("identify");
    for (name, model, log) in &cases {
        group.bench_function(*name, |b| {
            b.iter(|| identify(black_box(log), *model, 0.3).unwrap());
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
