//! Physics sanity of the `husky` preset.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use pid_nostd::{DualPid, DualPidConfig, Gains, Twist};
use plant_model::controller_setup::husky_loop;
use plant_model::{run_episode, Husky, HuskyParams, Plant, Route, Segment, SensorNoise};

fn husky() -> Husky {
    Husky::new(HuskyParams::default()).unwrap()
}

/// The measurement after holding `command` for `seconds`.
fn hold(plant: &mut Husky, command: Twist<f32>, seconds: f32) -> Twist<f32> {
    let mut y = Twist::new(0.0, 0.0);
    for _ in 0..(seconds / plant_model::SAMPLE_TIME_S) as usize {
        y = plant.step(command);
    }
    y
}

#[test]
fn top_speed_forward_and_reverse_is_about_one_metre_per_second() {
    let mut p = husky();
    let forward = hold(&mut p, Twist::new(1.0, 0.0), 3.0);
    p.reset();
    let reverse = hold(&mut p, Twist::new(-1.0, 0.0), 3.0);
    assert!((forward.linear - 1.0).abs() < 0.02, "forward {forward:?}");
    assert!((reverse.linear + 1.0).abs() < 0.02, "reverse {reverse:?}");
}

#[test]
fn full_differential_effort_spins_at_about_two_radians_per_second() {
    let mut p = husky();
    let y = hold(&mut p, Twist::new(0.0, 1.0), 3.0);
    assert!((y.angular - 2.0).abs() < 0.05, "{y:?}");
}

#[test]
fn spinning_in_place_does_not_translate() {
    let mut p = husky();
    for _ in 0..300 {
        let y = p.step(Twist::new(0.0, 0.8));
        assert!(y.linear.abs() < 1e-6, "{y:?}");
        assert!(p.true_velocity().linear.abs() < 1e-6);
    }
    assert!(p.true_velocity().angular > 0.5);
}

#[test]
fn driving_straight_does_not_turn() {
    let mut p = husky();
    for _ in 0..300 {
        let y = p.step(Twist::new(0.6, 0.0));
        assert!(y.angular.abs() < 1e-6, "{y:?}");
    }
    assert!(p.true_velocity().linear > 0.5);
}

#[test]
fn turning_needs_far_more_effort_than_driving() {
    // The same side-speed magnitude: 0.3 m/s straight, or ±0.3 m/s per side in a spin.
    let mut p = husky();
    let straight = hold(&mut p, Twist::new(0.35, 0.0), 3.0);
    p.reset();
    let spin = hold(&mut p, Twist::new(0.0, 0.35), 3.0);
    assert!(straight.linear > 0.2, "{straight:?}");
    // 0.35 effort does not even break the skid-steer turning resistance away.
    assert_eq!(spin.angular, 0.0, "{spin:?}");
}

/// Holds `setpoint` for 10 s under the firmware-grade PI loop (kp 1, ki 8 on both
/// channels) and returns the mean measurement, the mean side efforts and the largest side
/// effort magnitude over the last 2 s.
fn settle_pi(setpoint: Twist<f32>) -> (Twist<f32>, (f32, f32), f32) {
    let mut plant = husky();
    let mut pid = loop_with(Gains::new(1.0, 8.0, 0.0));
    let mut y = Twist::new(0.0, 0.0);
    let (mut lin, mut ang, mut left, mut right, mut peak) = (0.0, 0.0, 0.0, 0.0, 0.0_f32);
    let n = 100;
    for k in 0..500 {
        let u = pid.update(setpoint, y);
        y = plant.step(u);
        if k >= 500 - n {
            let (l, r) = Husky::side_efforts(u);
            lin += y.linear;
            ang += y.angular;
            left += l;
            right += r;
            peak = peak.max(l.abs()).max(r.abs());
        }
    }
    let n = n as f32;
    (Twist::new(lin / n, ang / n), (left / n, right / n), peak)
}

#[test]
fn pi_holds_the_train_routes_end_with_efforts_inside_the_limits() {
    for setpoint in [Twist::new(0.3, 0.3), Twist::new(-0.3, -0.3)] {
        let (y, (left, right), peak) = settle_pi(setpoint);
        assert!(
            (y.linear - setpoint.linear).abs() < 0.003,
            "{setpoint:?}: {y:?}"
        );
        assert!(
            (y.angular - setpoint.angular).abs() < 0.003,
            "{setpoint:?}: {y:?}"
        );
        // About 0.09 / 0.58: well inside the effort range.
        assert!(
            peak < 0.7,
            "{setpoint:?}: efforts {left} {right}, peak {peak}"
        );
    }
}

#[test]
fn pi_holds_a_hard_turn_at_speed_with_efforts_inside_the_limits() {
    // 0.3 m/s with 0.7 rad/s (turning radius 0.43 m): the outer side needs ~0.89.
    let setpoint = Twist::new(0.3, 0.7);
    let (y, (left, right), peak) = settle_pi(setpoint);
    assert!((y.linear - 0.3).abs() < 0.003, "{y:?}");
    assert!((y.angular - 0.7).abs() < 0.003, "{y:?}");
    assert!(peak < 0.95, "efforts {left} {right}, peak {peak}");
}

#[test]
fn test_routes_end_lies_just_outside_the_envelope() {
    // 0.7 m/s with 0.7 rad/s puts the outer side at 0.89 m/s, which needs effort 0.89
    // against the back-EMF alone (full effort = 1.0 m/s) plus the turning moment: 1.065
    // in all (see the module docs of `husky`). The PI loop saturates the outer side and
    // holds the yaw rate at ~0.60 m/s (a constant turning resistance would allow 0.31).
    let (y, (left, right), _) = settle_pi(Twist::new(0.7, 0.7));
    assert!((y.angular - 0.7).abs() < 0.005, "{y:?}");
    assert!(y.linear > 0.58 && y.linear < 0.7, "{y:?}");
    assert!(right > 0.999, "outer side {right}");
    assert!(left > 0.0 && left < 0.5, "inner side {left}");
}

#[test]
fn turning_at_speed_needs_less_extra_effort_than_spinning_in_place() {
    // Differential effort (u_r − u_l)/2 that holds 0.3 rad/s while driving at 0.3 m/s:
    // the small slip angles (11° and 20°) make the lateral forces small.
    let (y, (left, right), _) = settle_pi(Twist::new(0.3, 0.3));
    assert!((y.angular - 0.3).abs() < 0.003, "{y:?}");
    let at_speed = 0.5 * (right - left);
    assert!(at_speed > 0.2 && at_speed < 0.3, "{at_speed}");
    // In place the lateral forces are near sliding (42.7° at every wheel): a differential
    // effort of 0.45, far above `at_speed`, does not even break the turn away, and
    // 0.3 rad/s needs 0.55.
    let mut p = husky();
    hold(&mut p, Twist::new(0.0, 0.45), 3.0);
    assert_eq!(p.true_velocity(), Twist::new(0.0, 0.0));
    p.reset();
    hold(&mut p, Twist::new(0.0, 0.55), 3.0);
    let w = p.true_velocity().angular;
    assert!(w > 0.2 && w < 0.4, "{w}");
    // And the faster the robot drives, the cheaper the same turn.
    let (y, (left, right), _) = settle_pi(Twist::new(0.6, 0.3));
    assert!((y.angular - 0.3).abs() < 0.003, "{y:?}");
    assert!(
        0.5 * (right - left) < at_speed,
        "{left} {right} vs {at_speed}"
    );
}

#[test]
fn small_slip_is_steady_without_chatter() {
    // Driving with a small turn (the stiff, cornering-stiffness regime) and creeping at a
    // few cm/s: the true velocity settles to a constant, no oscillation between samples.
    for command in [
        Twist::new(0.5, 0.02),
        Twist::new(0.06, 0.01),
        Twist::new(0.055, 0.3),
        Twist::new(-0.3, -0.1),
    ] {
        let mut p = husky();
        hold(&mut p, command, 4.0);
        let settled = p.true_velocity();
        for _ in 0..50 {
            p.step(command);
            let now = p.true_velocity();
            assert!(
                (now.linear - settled.linear).abs() < 1e-5
                    && (now.angular - settled.angular).abs() < 1e-5,
                "{command:?}: {settled:?} -> {now:?}"
            );
        }
        assert!(
            settled.linear * command.linear > 0.0,
            "{command:?}: {settled:?}"
        );
        assert!(
            settled.angular * command.angular >= 0.0,
            "{command:?}: {settled:?}"
        );
    }
}

#[test]
fn coasting_decelerates_and_never_accelerates() {
    let mut p = husky();
    hold(&mut p, Twist::new(1.0, 0.6), 2.0);
    let mut previous = p.true_velocity();
    for _ in 0..200 {
        p.step(Twist::new(0.0, 0.0));
        let now = p.true_velocity();
        assert!(
            now.linear.abs() <= previous.linear.abs(),
            "{previous:?} -> {now:?}"
        );
        assert!(
            now.angular.abs() <= previous.angular.abs(),
            "{previous:?} -> {now:?}"
        );
        assert!(now.linear * previous.linear >= 0.0, "coasting reversed");
        previous = now;
    }
    // Stopped for good, no creeping or chatter around zero.
    assert_eq!(p.true_velocity(), Twist::new(0.0, 0.0));
}

#[test]
fn measurement_is_one_sample_late_and_quantized() {
    let mut p = husky();
    // Full effort from rest: the robot moves during the first period, but the first
    // measurement is the estimate of the period before (0).
    assert_eq!(p.step(Twist::new(1.0, 0.0)), Twist::new(0.0, 0.0));
    let y = p.step(Twist::new(1.0, 0.0));
    assert!(y.linear > 0.0);
    // Multiples of the velocity quantum 1 / (counts_per_m · T).
    let quantum = 1.0 / (HuskyParams::default().encoder_counts_per_m * 0.02);
    let counts = y.linear / quantum;
    assert!((counts - counts.round()).abs() < 1e-3, "{counts}");
}

fn straight_route() -> Route {
    Route::new(&[Segment::step(6.0, 0.5, 0.0)]).unwrap()
}

fn loop_with(gains: Gains<f32>) -> DualPid<f32> {
    DualPid::new(DualPidConfig {
        linear: husky_loop(gains),
        angular: husky_loop(gains),
    })
    .unwrap()
}

#[test]
fn p_only_leaves_a_steady_state_offset_that_pi_removes() {
    let route = straight_route();
    let mut plant = husky();
    let p_only = run_episode(
        &mut loop_with(Gains::new(1.5, 0.0, 0.0)),
        &mut plant,
        &route,
    );
    let pi = run_episode(
        &mut loop_with(Gains::new(1.5, 6.0, 0.0)),
        &mut plant,
        &route,
    );
    let offset = p_only.linear.steps[0].steady_state_error;
    let residual = pi.linear.steps[0].steady_state_error;
    assert!(offset > 0.1, "P-only offset {offset}");
    assert!(residual < 0.005, "PI residual {residual}");
}

#[test]
fn same_episode_twice_gives_identical_bits() {
    let route = Route::train();
    let params = HuskyParams {
        noise: SensorNoise::new(0.01, 0.02, 7),
        ..HuskyParams::default()
    };
    let mut plant = Husky::new(params).unwrap();
    let mut pid = loop_with(Gains::new(1.5, 6.0, 0.01));
    let a = run_episode(&mut pid, &mut plant, &route);
    let b = run_episode(&mut pid, &mut plant, &route);
    assert_eq!(a, b);
    assert_eq!(a.linear.ae.to_bits(), b.linear.ae.to_bits());
}

#[test]
fn rejects_bad_parameters_by_name() {
    let bad = HuskyParams {
        mass_kg: -1.0,
        ..HuskyParams::default()
    };
    let err = Husky::new(bad).unwrap_err();
    assert_eq!(err.name(), "mass_kg");
    assert!(err.to_string().contains("mass_kg"));
    let bad = HuskyParams {
        substeps: 0,
        ..HuskyParams::default()
    };
    assert_eq!(Husky::new(bad).unwrap_err().name(), "substeps");
    for angle in [0.0, -0.1, core::f32::consts::FRAC_PI_2, f32::NAN] {
        let bad = HuskyParams {
            lateral_slip_angle_ref_rad: angle,
            ..HuskyParams::default()
        };
        assert_eq!(
            Husky::new(bad).unwrap_err().name(),
            "lateral_slip_angle_ref_rad",
            "{angle}"
        );
    }
}
