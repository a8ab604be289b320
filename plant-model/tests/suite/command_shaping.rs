//! The command shaping the offline velocity-form plants and the live loop share
//! (`plant_model::command`): within its limits, always; the plain running sum while no
//! limit binds; a stop on a non-finite output.
#![allow(clippy::unwrap_used)]

use pid_nostd::Twist;
use plant_model::{ChannelLimits, CommandLimits, CommandShaper};
use proptest::prelude::*;

const LIMITS: CommandLimits = CommandLimits {
    linear: ChannelLimits {
        output_min: -1.0,
        output_max: 1.0,
        rate_limit: 3.0,
    },
    angular: ChannelLimits {
        output_min: -0.5,
        output_max: 1.0,
        rate_limit: 6.0,
    },
};

proptest! {
    #[test]
    fn the_command_never_leaves_its_limits(
        outputs in proptest::collection::vec((-5.0f32..5.0, -5.0f32..5.0), 1..200),
        absolute in any::<bool>(),
    ) {
        let mut shaper = CommandShaper::new(LIMITS);
        let mut previous = Twist::new(0.0f32, 0.0);
        for (l, a) in outputs {
            let u = Twist::new(l, a);
            let c = if absolute { shaper.hold(u) } else { shaper.next(u) };
            prop_assert!(c.linear.abs() <= 1.0);
            prop_assert!((-0.5..=1.0).contains(&c.angular));
            prop_assert!((c.linear - previous.linear).abs() <= 3.0 * 0.02 + 1e-6);
            prop_assert!((c.angular - previous.angular).abs() <= 6.0 * 0.02 + 1e-6);
            previous = c;
        }
    }

    #[test]
    fn within_the_limits_the_command_is_the_plain_f32_sum(
        outputs in proptest::collection::vec((-0.05f32..0.05, -0.1f32..0.1), 1..20)
    ) {
        let mut shaper = CommandShaper::new(CommandLimits {
            angular: ChannelLimits::symmetric(1.0),
            ..LIMITS
        });
        let mut sum = Twist::new(0.0f32, 0.0);
        for (l, a) in outputs {
            sum.linear += l;
            sum.angular += a;
            prop_assert_eq!(shaper.next(Twist::new(l, a)), sum);
        }
        prop_assert_eq!(shaper.limited(), 0);
    }
}

#[test]
fn a_non_finite_output_stops_the_channel() {
    let mut shaper = CommandShaper::new(LIMITS);
    shaper.next(Twist::new(0.05, 0.05));
    let c = shaper.next(Twist::new(f32::NAN, 0.0));
    assert_eq!(c.linear, 0.0);
    assert_eq!(c.angular, 0.05);
    assert_eq!(shaper.limited(), 1);
    shaper.reset();
    assert_eq!(
        (shaper.command(), shaper.limited()),
        (Twist::new(0.0, 0.0), 0)
    );
}

#[test]
fn held_within_the_limits_the_command_is_the_output_itself() {
    let mut shaper = CommandShaper::new(LIMITS);
    assert_eq!(shaper.hold(Twist::new(0.05, -0.1)), Twist::new(0.05, -0.1));
    // A jump past the rate: 3 m/s² at 50 Hz is 0.06 per sample.
    let c = shaper.hold(Twist::new(0.9, -0.1));
    assert!((c.linear - 0.11).abs() < 1e-6, "{}", c.linear);
}

#[test]
fn a_velocity_form_fopdt_is_the_shaper_then_the_bare_model() {
    use plant_model::{AnyPlant, CommandForm, ControllerSetup, Plant};
    let setup = ControllerSetup::identified(CommandForm::Velocity, 0.6, 1.0);
    let mut shaped = AnyPlant::preset("fopdt")
        .unwrap()
        .with_controller(setup)
        .unwrap();
    let mut bare = AnyPlant::preset("fopdt").unwrap();
    let mut shaper = CommandShaper::new(setup.command_limits());
    for k in 0..300 {
        let u = Twist::new(0.05 * ((k % 40) as f32 - 15.0) / 15.0, 0.02);
        let c = shaper.next(u);
        assert_eq!(shaped.step(u), bare.step_input(c), "sample {k}");
    }
    assert!(shaper.limited() > 0, "the test reaches a limit");
    // Reset empties the running command too.
    shaped.reset();
    bare.reset();
    assert_eq!(
        shaped.step(Twist::new(0.01, 0.0)),
        bare.step(Twist::new(0.01, 0.0))
    );
}

#[test]
fn the_presets_setups_build_the_controllers_of_earlier_rounds() {
    use pid_nostd::{AntiWindup, DerivativeOn, Gains, PidConfig};
    use plant_model::controller_setup::default_controller;
    use plant_model::AnyPlant;
    let g = Gains::new(0.4, 0.2, 0.01);
    let mut husky = PidConfig::new(g, 0.02, -1.0, 1.0);
    husky.derivative_on = DerivativeOn::Measurement;
    husky.derivative_filter_s = 0.04;
    husky.anti_windup = AntiWindup::Conditional;
    let mut textbook = PidConfig::new(g, 0.02, -10.0, 10.0);
    textbook.derivative_on = DerivativeOn::Error;
    textbook.derivative_filter_s = 0.0;
    textbook.anti_windup = AntiWindup::None;
    for (name, want) in [
        ("husky", husky),
        ("morse-like", textbook),
        ("fopdt", textbook),
        ("sopdt", textbook),
    ] {
        let c = default_controller(&AnyPlant::preset(name).unwrap(), g, g);
        assert_eq!((c.linear, c.angular), (want, want), "{name}");
    }
}
