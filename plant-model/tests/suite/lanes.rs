//! Lockstep lanes against lone episodes: `run_episodes` and `run_episodes_ae` give, lane
//! by lane, the bits `run_episode` gives for that controller alone, on every preset, for
//! populations that mix good, poor and diverging gains (a diverged lane stops stepping
//! while the others go on). `fopdt` plants also run as one [`FopdtLanes`] (the tuner's
//! structure of arrays), with dead times whole, fractional and at the history's end.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use core::any::TypeId;
use pid_nostd::fixed::types::I16F16;
use pid_nostd::{DualPid, DualPidLanes, Gains, Scalar};
use plant_model::controller_setup::default_controller;
use plant_model::{
    run_episode, run_episodes, run_episodes_ae, AnyPlant, Fopdt, FopdtLanes, FopdtParams, Route,
    SensorNoise,
};
use proptest::prelude::*;

const LANES: usize = 8;

fn controllers<T: Scalar>(plant: &AnyPlant, gains: &[[f32; 6]; LANES]) -> [DualPid<T>; LANES] {
    gains.map(|g| {
        let config = default_controller(
            plant,
            Gains::new(g[0], g[1], g[2]),
            Gains::new(g[3], g[4], g[5]),
        );
        DualPid::new(config.map(T::from_f32)).unwrap()
    })
}

/// The presets, then the FOPDT variants of [`plant`].
const PLANTS: [&str; 8] = [
    "husky",
    "morse-like",
    "fopdt",
    "sopdt",
    "loud",
    "fraction",
    "longest",
    "longest-whole",
];

/// A preset by name, or an FOPDT: `"loud"` of gain 10⁷, whose measurement passes the
/// divergence limit once the ±10 output saturates (the presets' own outputs are bounded);
/// `"fraction"` with 2.5 samples of dead time (linear) and 0.3 (angular); `"longest"`
/// with 62.5 samples (the longest fractional one) and `"longest-whole"` with 63.
fn plant(name: &str) -> AnyPlant {
    let fopdt = |gain: f32, linear_s: f32, angular_s: f32| {
        let p = |dead_time_s| FopdtParams {
            gain,
            dead_time_s,
            ..FopdtParams::default()
        };
        AnyPlant::Fopdt(Fopdt::new(p(linear_s), p(angular_s)).unwrap())
    };
    match name {
        "loud" => fopdt(1.0e7, 0.04, 0.04),
        "fraction" => fopdt(1.0, 0.05, 0.006),
        "longest" => fopdt(1.0, 1.25, 1.25),
        "longest-whole" => fopdt(1.0, 1.26, 1.26),
        _ => AnyPlant::preset(name).unwrap(),
    }
}

fn check<T: Scalar + 'static>(preset: &str, gains: &[[f32; 6]; LANES], route: &Route) {
    let plant = plant(preset);
    let alone: Vec<_> = controllers::<T>(&plant, gains)
        .iter_mut()
        .map(|pid| run_episode(pid, &mut plant.clone(), route))
        .collect();
    let together = run_episodes(
        &mut controllers::<T>(&plant, gains),
        &mut [plant; LANES],
        route,
    );
    let ae = run_episodes_ae(
        &mut controllers::<T>(&plant, gains),
        &mut [plant; LANES],
        route,
    );
    let is_f32 = TypeId::of::<T>() == TypeId::of::<f32>();
    // On f32, the same population as one DualPidLanes (what the tuner runs), twice: the
    // second episode must start from rest as the first did (the runner resets it).
    let on_lanes = is_f32.then(|| {
        let pids = controllers::<f32>(&plant, gains);
        let mut lanes = DualPidLanes::from_lanes(&pids).unwrap();
        let first = run_episodes_ae(&mut lanes, &mut [plant; LANES], route);
        let second = run_episodes_ae(&mut lanes, &mut [plant; LANES], route);
        (first, second)
    });
    // The tuner's way on `fopdt`: the plants as one structure of arrays (and on `f32` the
    // controllers as one `DualPidLanes`), twice on the same lanes (reset between).
    let soa = match plant {
        AnyPlant::Fopdt(p) => {
            let mut pids = controllers::<T>(&plant, gains);
            let f32_pids = is_f32.then(|| controllers::<f32>(&plant, gains));
            let mut lanes = FopdtLanes::from_rest(&[p; LANES]).unwrap();
            Some(match f32_pids.and_then(|p| DualPidLanes::from_lanes(&p)) {
                Some(mut c) => {
                    let first = run_episodes_ae(&mut c, &mut lanes, route);
                    (first, run_episodes_ae(&mut c, &mut lanes, route))
                }
                None => {
                    let first = run_episodes_ae(&mut pids, &mut lanes, route);
                    (first, run_episodes_ae(&mut pids, &mut lanes, route))
                }
            })
        }
        _ => None,
    };
    for i in 0..LANES {
        assert_eq!(together[i], alone[i], "{preset} lane {i}: {:?}", gains[i]);
        let runs = on_lanes.iter().map(|r| ("DualPidLanes", r));
        for (what, (first, second)) in runs.chain(soa.iter().map(|r| ("FopdtLanes", r))) {
            for (run, a) in [("first", first[i]), ("second", second[i])] {
                assert_eq!(
                    (a.linear.to_bits(), a.angular.to_bits(), a.diverged),
                    (
                        ae[i].linear.to_bits(),
                        ae[i].angular.to_bits(),
                        ae[i].diverged
                    ),
                    "{preset} lane {i}, {what}, {run} episode"
                );
            }
        }
        let (a, want) = (ae[i], &alone[i]);
        assert_eq!(
            a.linear.to_bits(),
            want.linear.ae.to_bits(),
            "{preset} lane {i}"
        );
        assert_eq!(
            a.angular.to_bits(),
            want.angular.ae.to_bits(),
            "{preset} lane {i}"
        );
        assert_eq!(a.diverged, want.diverged, "{preset} lane {i}");
        assert_eq!(a.reported_linear(), want.linear.reported_ae());
        assert_eq!(a.reported_angular(), want.angular.reported_ae());
    }
}

/// Gains from 10⁻⁸ of the paper's initial ranges up to 100× them: on the `loud` plant, a
/// population with lanes that diverge beside lanes that do not.
fn gains() -> impl Strategy<Value = [[f32; 6]; LANES]> {
    let scale = prop_oneof![Just(1e-8_f32), Just(1.0), Just(10.0), Just(100.0)];
    let one = (prop::array::uniform6(0.0_f32..1.0), scale).prop_map(|(u, s)| {
        [
            u[0] * s,
            u[1] * 0.1 * s,
            u[2] * 0.01 * s,
            u[3] * s,
            u[4] * 0.1 * s,
            u[5] * 0.01 * s,
        ]
    });
    prop::array::uniform8(one)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn lanes_equal_lone_episodes(gains in gains(), preset in 0..PLANTS.len(), test_route: bool) {
        let route = if test_route { Route::test() } else { Route::train() };
        let name = PLANTS[preset];
        check::<f32>(name, &gains, &route);
    }

    #[test]
    fn lanes_equal_lone_episodes_on_fixed_point(gains in gains()) {
        check::<I16F16>("fopdt", &gains, &Route::train());
        check::<I16F16>("loud", &gains, &Route::train());
        check::<I16F16>("fraction", &gains, &Route::train());
    }
}

/// Every FOPDT variant, on one population, the structure of arrays included (the random
/// cases above draw the presets at random).
#[test]
fn every_fopdt_variant_runs_as_lanes() {
    let mut g = [[0.5_f32, 0.05, 0.005, 0.8, 0.1, 0.001]; LANES];
    g[2] = [3.0, 1.0, 0.05, 1e-8, 0.0, 0.0];
    g[5] = [1e-8, 0.0, 0.0, 5.0, 2.0, 0.1];
    for name in ["fopdt", "loud", "fraction", "longest", "longest-whole"] {
        check::<f32>(name, &g, &Route::train());
        check::<f32>(name, &g, &Route::test());
    }
}

/// Plants that are not one plant `L` times do not become lanes: other parameters, or
/// sensor noise (each lane would draw its own).
#[test]
fn fopdt_lanes_refuse_plants_that_differ_or_are_noisy() {
    let AnyPlant::Fopdt(p) = plant("fopdt") else {
        unreachable!()
    };
    let AnyPlant::Fopdt(q) = plant("fraction") else {
        unreachable!()
    };
    assert!(FopdtLanes::from_rest(&[p, p, p]).is_some());
    assert!(FopdtLanes::from_rest(&[p, q, p]).is_none());
    let noisy = p.with_noise(SensorNoise::new(0.01, 0.0, 7)).unwrap();
    assert!(FopdtLanes::from_rest(&[noisy, noisy]).is_none());
    assert!(FopdtLanes::<0>::from_rest(&[]).is_none());
}

/// The populations above do hold diverged lanes beside healthy ones (otherwise the
/// stopping of a diverged lane would go untested).
#[test]
fn a_population_mixes_diverged_and_healthy_lanes() {
    let mut g = [[1e-8_f32, 0.0, 0.0, 1e-8, 0.0, 0.0]; LANES];
    g[3] = [0.5, 0.05, 0.0, 1e-8, 0.0, 0.0];
    g[6] = [1e-8, 0.0, 0.0, 0.5, 0.05, 0.005];
    let plant = plant("loud");
    let ae = run_episodes_ae(
        &mut controllers::<f32>(&plant, &g),
        &mut [plant; LANES],
        &Route::train(),
    );
    let diverged: Vec<bool> = ae.iter().map(|a| a.diverged).collect();
    assert_eq!(
        diverged,
        [false, false, false, true, false, false, true, false]
    );
    check::<f32>("loud", &g, &Route::train());
}
