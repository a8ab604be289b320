//! `tuner-host compare` on `husky`: 7 algorithms × 5 seeds × 2000 evaluations (plus the
//! robust scoring of each result on 16 unseen variants), with 1 and 2 threads.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use clap::Parser;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use tuner_host::commands::compare::{self, CompareArgs};

#[derive(Parser)]
struct Wrapper {
    #[command(flatten)]
    args: CompareArgs,
}

fn args() -> CompareArgs {
    Wrapper::try_parse_from([
        "compare", "--seeds", "5", "--budget", "2000", "--out", "unused",
    ])
    .unwrap()
    .args
}

fn full_compare(threads: usize) -> usize {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let args = args();
    pool.install(|| compare::compare_runs(&args)).unwrap().len()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("compare_husky_7x5x2000");
    group.sample_size(10);
    group.bench_function("1_thread", |b| b.iter(|| black_box(full_compare(1))));
    group.bench_function("2_threads", |b| b.iter(|| black_box(full_compare(2))));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
