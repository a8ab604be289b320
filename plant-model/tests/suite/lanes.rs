//! Lockstep lanes against lone episodes: `run_episodes` and `run_episodes_ae` give, lane
//! by lane, the bits `run_episode` gives for that controller alone, on every preset, for
//! populations that mix good, poor and diverging gains (a diverged lane stops stepping
//! while the others go on).
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use pid_nostd::fixed::types::I16F16;
use pid_nostd::{DualPid, DualPidLanes, Gains, Scalar};
use plant_model::controller_setup::default_controller;
use plant_model::{
    run_episode, run_episodes, run_episodes_ae, AnyPlant, Fopdt, FopdtParams, Route,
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

/// A preset by name, or (`"loud"`) an FOPDT of gain 10⁷, whose measurement passes the
/// divergence limit once the ±10 output saturates: the presets' own outputs are bounded.
fn plant(name: &str) -> AnyPlant {
    if name == "loud" {
        let p = FopdtParams {
            gain: 1.0e7,
            ..FopdtParams::default()
        };
        return AnyPlant::Fopdt(Fopdt::new(p, p).unwrap());
    }
    AnyPlant::preset(name).unwrap()
}

fn check<T: Scalar>(preset: &str, gains: &[[f32; 6]; LANES], route: &Route) {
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
    // On f32, the same population as one DualPidLanes (what the tuner runs), twice: the
    // second episode must start from rest as the first did (the runner resets it).
    let on_lanes = (std::any::type_name::<T>() == "f32").then(|| {
        let pids = controllers::<f32>(&plant, gains);
        let mut lanes = DualPidLanes::from_lanes(&pids).unwrap();
        let first = run_episodes_ae(&mut lanes, &mut [plant; LANES], route);
        let second = run_episodes_ae(&mut lanes, &mut [plant; LANES], route);
        (first, second)
    });
    for i in 0..LANES {
        assert_eq!(together[i], alone[i], "{preset} lane {i}: {:?}", gains[i]);
        if let Some((first, second)) = &on_lanes {
            for (run, a) in [("first", first[i]), ("second", second[i])] {
                assert_eq!(
                    (a.linear.to_bits(), a.angular.to_bits(), a.diverged),
                    (
                        ae[i].linear.to_bits(),
                        ae[i].angular.to_bits(),
                        ae[i].diverged
                    ),
                    "{preset} lane {i}, DualPidLanes, {run} episode"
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
    fn lanes_equal_lone_episodes(gains in gains(), preset in 0..5_usize, test_route: bool) {
        let route = if test_route { Route::test() } else { Route::train() };
        let name = AnyPlant::PRESETS.get(preset).copied().unwrap_or("loud");
        check::<f32>(name, &gains, &route);
    }

    #[test]
    fn lanes_equal_lone_episodes_on_fixed_point(gains in gains()) {
        check::<I16F16>("fopdt", &gains, &Route::train());
        check::<I16F16>("loud", &gains, &Route::train());
    }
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
