//! The lane traits' methods one by one, beside the runner that uses them: every
//! `LanePlants` and `LaneControllers` method of the structure-of-arrays types
//! (`FopdtLanes`, `DualPidLanes`) gives, lane for lane, the bits of the plain arrays
//! (`[Fopdt; L]`, `[DualPid<f32>; L]`), also through the methods the AE runner does not
//! call; a reset really brings back rest; and lanes refuse plants that differ in any one
//! coefficient.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use pid_nostd::{DualPid, DualPidLanes, Gains, Twist};
use plant_model::controller_setup::default_controller;
use plant_model::{
    run_episodes_ae, AnyPlant, Fopdt, FopdtLanes, FopdtParams, LaneControllers, LanePlants, Route,
};

const L: usize = 8;

fn fopdt(gain: f32, time_constant_s: f32, dead_time_s: f32) -> Fopdt {
    let p = FopdtParams {
        gain,
        time_constant_s,
        dead_time_s,
    };
    Fopdt::new(p, p).unwrap()
}

/// Commands that move: lane `i`, sample `k`.
fn commands(k: usize) -> [Twist<f32>; L] {
    core::array::from_fn(|i| {
        let x = (k * 7 + i * 3) as f32;
        Twist::new((x * 0.37).sin() * 2.0, (x * 0.11).cos())
    })
}

/// Which lanes run at sample `k`: as in an episode, a lane that stops (diverges) stays
/// stopped, its state unspecified until the next reset. Lanes 1, 2, 4, 5, 7 stop at
/// samples 15, 30, 60, 75, 105; lanes 0, 3, 6 run throughout.
fn active_at(k: usize) -> [bool; L] {
    core::array::from_fn(|i| i % 3 == 0 || k < 15 * i)
}

fn bits(y: &[Twist<f32>; L]) -> [(u32, u32); L] {
    y.map(|y| (y.linear.to_bits(), y.angular.to_bits()))
}

/// `step_lanes` (array of structures) and `step_lanes_soa` of `FopdtLanes` against the
/// plain array, with lanes stopping on the way; then a reset and again.
#[test]
fn fopdt_lanes_step_as_the_plain_array_and_reset_to_rest() {
    // A whole and a fractional dead time (2.5 samples).
    for plant in [fopdt(0.9, 0.3, 0.04), fopdt(1.6, 0.2, 0.05)] {
        let mut plain = [plant; L];
        let mut soa = FopdtLanes::from_rest(&plain).unwrap();
        let mut soa2 = soa;
        for round in 0..2 {
            let mut moved = 0.0_f32;
            let (mut want, mut got, mut got2) = (
                [Twist::new(0.0, 0.0); L],
                [Twist::new(0.0, 0.0); L],
                Twist::new([0.0; L], [0.0; L]),
            );
            for k in 0..120 {
                let active = active_at(k);
                let u = commands(k + round);
                plain.step_lanes(&u, &active, &mut want);
                soa.step_lanes(&u, &active, &mut got);
                let u2 = Twist::new(u.map(|c| c.linear), u.map(|c| c.angular));
                soa2.step_lanes_soa(&u2, &active, &mut got2);
                let got2: [Twist<f32>; L] =
                    core::array::from_fn(|i| Twist::new(got2.linear[i], got2.angular[i]));
                assert_eq!(bits(&got), bits(&want), "round {round} sample {k}");
                assert_eq!(bits(&got2), bits(&want), "round {round} sample {k} (soa)");
                moved = want.iter().fold(moved, |m, y| m.max(y.linear.abs()));
            }
            assert!(moved > 0.1, "the plants moved: {moved}");
            plain.reset_lanes();
            soa.reset_lanes();
            soa2.reset_lanes();
            // At rest: a zero command gives a zero measurement on every lane.
            let mut y = [Twist::new(1.0, 1.0); L];
            soa.step_lanes(&[Twist::new(0.0, 0.0); L], &[true; L], &mut y);
            assert_eq!(bits(&y), [(0, 0); L], "FopdtLanes at rest after reset");
            let mut y = [Twist::new(1.0, 1.0); L];
            plain.step_lanes(&[Twist::new(0.0, 0.0); L], &[true; L], &mut y);
            assert_eq!(bits(&y), [(0, 0); L], "[Fopdt; L] at rest after reset");
            // Back to rest for the next round, the zero step included.
            plain.reset_lanes();
            soa.reset_lanes();
        }
    }
}

/// One coefficient different is enough to refuse: the time constant alone (`a` and the
/// `b`s), the gain alone (the `b`s, not `a`), the whole dead time alone (no coefficient),
/// the fraction alone (the `b`s).
#[test]
fn fopdt_lanes_refuse_plants_differing_in_one_parameter() {
    let p = fopdt(1.0, 0.3, 0.04);
    for (what, q) in [
        ("time constant", fopdt(1.0, 0.31, 0.04)),
        ("gain", fopdt(1.1, 0.3, 0.04)),
        ("whole dead time", fopdt(1.0, 0.3, 0.06)),
        ("fractional dead time", fopdt(1.0, 0.3, 0.05)),
    ] {
        for at in 0..3 {
            let mut plants = [p; 3];
            plants[at] = q;
            assert!(
                FopdtLanes::from_rest(&plants).is_none(),
                "{what} differs at lane {at}"
            );
        }
    }
    assert!(FopdtLanes::from_rest(&[p; 3]).is_some());
}

fn population(plant: &AnyPlant) -> [DualPid<f32>; L] {
    core::array::from_fn(|i| {
        let s = 1.0 + i as f32 * 0.4;
        let config = default_controller(
            plant,
            Gains::new(0.5 * s, 0.3 * s, 0.002 * s),
            Gains::new(0.8 / s, 0.2 * s, 0.001),
        );
        DualPid::new(config).unwrap()
    })
}

/// `update` and `update_lanes` of `DualPidLanes` against the array's, with inactive lanes
/// (their commands 0) stopping on the way, then `reset` on both and again.
#[test]
fn dual_pid_lanes_update_as_the_plain_array_through_both_methods() {
    let plant = AnyPlant::preset("fopdt").unwrap();
    let mut plain = population(&plant);
    let mut lanes = DualPidLanes::from_lanes(&plain).unwrap();
    let mut lanes2 = lanes;
    for round in 0..2 {
        for k in 0..80 {
            let r = Twist::new(0.5, -0.3);
            let y = commands(k + 3 * round).map(|c| Twist::new(c.linear * 0.2, c.angular * 0.2));
            let active = active_at(k);
            let (mut want, mut got) = ([Twist::new(9.0, 9.0); L], [Twist::new(9.0, 9.0); L]);
            plain.update(r, &y, &active, &mut want);
            LaneControllers::update(&mut lanes, r, &y, &active, &mut got);
            let y2 = Twist::new(y.map(|y| y.linear), y.map(|y| y.angular));
            let got2 = lanes2.update_lanes(r, &y2, &active);
            let got2: [Twist<f32>; L] =
                core::array::from_fn(|i| Twist::new(got2.linear[i], got2.angular[i]));
            assert_eq!(bits(&got), bits(&want), "round {round} sample {k}");
            assert_eq!(bits(&got2), bits(&want), "round {round} sample {k} (soa)");
            for (i, on) in active.iter().enumerate() {
                if !on {
                    assert_eq!((want[i].linear, want[i].angular), (0.0, 0.0));
                }
            }
        }
        LaneControllers::reset(&mut plain);
        LaneControllers::reset(&mut lanes);
        LaneControllers::reset(&mut lanes2);
    }
}

/// The AE runner on the same plants and controllers twice: the second episode is the
/// first (both are reset to rest), for the arrays and the structures of arrays alike.
#[test]
fn the_ae_runner_gives_the_same_episode_twice_on_the_same_lanes() {
    let plant = AnyPlant::preset("fopdt").unwrap();
    let AnyPlant::Fopdt(f) = plant else {
        unreachable!()
    };
    let route = Route::train();
    let mut plain = population(&plant);
    let mut lanes = DualPidLanes::from_lanes(&plain).unwrap();
    let mut plants = [plant; L];
    let mut soa = FopdtLanes::from_rest(&[f; L]).unwrap();
    let ae_bits = |a: &[plant_model::AverageError; L]| {
        a.map(|a| (a.linear.to_bits(), a.angular.to_bits(), a.diverged))
    };
    let first = ae_bits(&run_episodes_ae(&mut plain, &mut plants, &route));
    assert_eq!(
        ae_bits(&run_episodes_ae(&mut plain, &mut plants, &route)),
        first
    );
    assert_eq!(
        ae_bits(&run_episodes_ae(&mut lanes, &mut soa, &route)),
        first
    );
    assert_eq!(
        ae_bits(&run_episodes_ae(&mut lanes, &mut soa, &route)),
        first
    );
    assert_eq!(
        ae_bits(&run_episodes_ae(&mut lanes, &mut plants, &route)),
        first
    );
}
