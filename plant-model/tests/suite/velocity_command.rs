//! `MorseLike::step_velocity_command`: MORSE's actuator told a velocity, the accumulation
//! done by the sender (as `tuner-host ros2` does over DDS). Fed the running f32 sum of the
//! increments, it must be the accumulating plant exactly, sample for sample.
#![allow(clippy::unwrap_used)]

use pid_nostd::Twist;
use plant_model::{MorseLike, MorseLikeParams, Plant};
use proptest::prelude::*;

proptest! {
    #[test]
    fn the_running_sum_as_a_velocity_command_is_the_accumulating_plant(
        increments in proptest::collection::vec((-0.2f32..0.2, -0.3f32..0.3), 1..300)
    ) {
        let mut accumulating = MorseLike::new(MorseLikeParams::default()).unwrap();
        let mut commanded = accumulating;
        let mut sum = Twist::new(0.0f32, 0.0);
        for (l, a) in increments {
            sum.linear += l;
            sum.angular += a;
            let y = accumulating.step(Twist::new(l, a));
            prop_assert_eq!(commanded.step_velocity_command(sum), y);
        }
        prop_assert_eq!(commanded.command(), accumulating.command());
    }
}

#[test]
fn a_held_velocity_command_is_reached_at_the_acceleration_limit() {
    let mut robot = MorseLike::new(MorseLikeParams::default()).unwrap();
    let mut last = Twist::new(0.0, 0.0);
    for _ in 0..50 {
        let y = robot.step_velocity_command(Twist::new(0.6, 0.0));
        // 3 m/s² at 50 Hz: at most 0.06 m/s more per period.
        assert!(y.linear - last.linear <= 0.06 + 1e-6);
        last = y;
    }
    assert!((last.linear - 0.6).abs() < 1e-4, "{}", last.linear);
}
