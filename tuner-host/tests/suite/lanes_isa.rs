//! The lane loops compiled for AVX2 give the very bits of the baseline (SSE2) build and of
//! each configuration's lone scalar episode: populations on every preset, of sizes that
//! fill 1, 2, 4 and 8 lanes, with gains from tame to saturating the output.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use plant_model::{AnyPlant, Fopdt, FopdtParams, Route};
use tuner_host::evaluation::lanes::{fitness_from_rest_on, LaneIsa};
use tuner_host::evaluation::{ClosedLoop, ScalarKind};
use tuner_host::genome::{Fitness, Genome};

/// A population of `n` genomes from `seed` (xorshift64*): gains spread over orders of
/// magnitude, every seventh one large enough to hold the output on its limits.
fn population(seed: u64, n: usize) -> Vec<Genome> {
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|i| {
            let scale = if i % 7 == 3 { 1.0e4 } else { 1.0 };
            let mut genes = [0.0; 6];
            for (g, gene) in genes.iter_mut().enumerate() {
                let top = [2.0, 1.0, 0.05][g % 3] * scale;
                *gene = top * uniform() * uniform();
            }
            Genome(genes)
        })
        .collect()
}

fn bits(fitness: &[Fitness]) -> Vec<(u32, u32)> {
    fitness
        .iter()
        .map(|f| (f.linear.to_bits(), f.angular.to_bits()))
        .collect()
}

#[test]
fn avx2_lanes_equal_the_baseline_lanes_and_lone_episodes_bit_for_bit() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        assert_eq!(
            LaneIsa::best(),
            LaneIsa::Avx2,
            "AVX2 is there but not chosen"
        );
    } else {
        eprintln!("this processor has no AVX2: both runs below are the baseline");
    }
    let route = Route::train();
    let (mut values, mut distinct) = (0, std::collections::HashSet::new());
    // Every preset, and FOPDTs the presets are not: `loud` (gain 10⁷, so saturating lanes
    // diverge beside healthy ones), a fractional dead time of 2.5 samples and the longest
    // history (62.5 samples), which a --plant-config can ask for.
    let fopdt = |gain: f32, dead_time_s: f32| {
        let p = FopdtParams {
            gain,
            dead_time_s,
            ..FopdtParams::default()
        };
        AnyPlant::Fopdt(Fopdt::new(p, p).unwrap())
    };
    let mut plants: Vec<(&str, AnyPlant)> = AnyPlant::PRESETS
        .iter()
        .map(|name| (*name, AnyPlant::preset(name).unwrap()))
        .collect();
    plants.push(("loud", fopdt(1.0e7, 0.04)));
    plants.push(("fraction", fopdt(1.0, 0.05)));
    plants.push(("longest", fopdt(1.0, 1.25)));
    let mut diverged = 0;
    for (name, plant) in plants {
        for scalar in [ScalarKind::F32, ScalarKind::I16f16] {
            let closed_loop = ClosedLoop::new(plant, scalar);
            for (seed, n) in [(1, 23), (2, 8), (3, 4), (4, 3), (5, 2), (6, 1)] {
                let configs: Vec<_> = population(seed, n)
                    .iter()
                    .map(|g| closed_loop.config_for(g))
                    .collect();
                let baseline =
                    fitness_from_rest_on(LaneIsa::Baseline, scalar, &plant, &configs, &route);
                let avx2 = fitness_from_rest_on(LaneIsa::Avx2, scalar, &plant, &configs, &route);
                let lone: Vec<Fitness> = configs
                    .iter()
                    .map(|c| closed_loop.fitness_from_rest(c, &route))
                    .collect();
                let what = format!("{name}, {scalar:?}, seed {seed}, {n} genomes");
                assert_eq!(
                    bits(&avx2),
                    bits(&baseline),
                    "{what}: AVX2 against baseline"
                );
                assert_eq!(bits(&baseline), bits(&lone), "{what}: lanes against lone");
                values += lone.len();
                diverged += lone
                    .iter()
                    .filter(|f| f.linear >= 1.0e5 || f.angular >= 1.0e5)
                    .count();
                distinct.extend(bits(&lone));
            }
        }
    }
    // Diverged lanes were among them (their hand-over and scoring blends ran).
    assert!(diverged > 0, "no lane diverged");
    // Not a comparison of constants: nearly every genome scores differently.
    assert!(
        distinct.len() * 10 > values * 9,
        "{} distinct of {values}",
        distinct.len()
    );
}
