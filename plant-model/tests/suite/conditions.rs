//! The operating-condition sampler: payload, terrain and battery within their documented
//! ranges, reproducible from the seed, and physically felt by the model.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use pid_nostd::Twist;
use plant_model::{ConditionBounds, Conditions, Husky, HuskyParams, Plant, Terrain};

#[test]
fn same_seed_same_conditions_and_every_draw_within_bounds() {
    let bounds = ConditionBounds::default();
    let base = HuskyParams::default();
    assert_eq!(
        Conditions::sample(7, &bounds),
        Conditions::sample(7, &bounds)
    );
    assert_ne!(
        Conditions::sample(7, &bounds),
        Conditions::sample(8, &bounds)
    );
    let mut seen = [false; 3];
    let (mut light, mut heavy) = (false, false);
    for seed in 0..600 {
        let c = Conditions::sample(seed, &bounds);
        assert!((0.0..=75.0).contains(&c.payload_kg), "{c:?}");
        light |= c.payload_kg < 10.0;
        heavy |= c.payload_kg > 65.0;
        assert!((22.0..=29.0).contains(&c.battery_voltage_v), "{c:?}");
        let (lo, hi) = c.terrain.rolling_resistance_range();
        assert!((lo..=hi).contains(&c.rolling_resistance_coeff), "{c:?}");
        let (lo, hi) = c.terrain.lateral_friction_range();
        assert!((lo..=hi).contains(&c.lateral_friction_coeff), "{c:?}");
        let i = Terrain::ALL.iter().position(|t| *t == c.terrain).unwrap();
        seen[i] = true;

        let p = c.apply(&base);
        p.validate().unwrap();
        assert_eq!(p.mass_kg, base.mass_kg + c.payload_kg);
        // Mass and yaw inertia change together: a 0.5 m × 0.4 m block.
        let added = p.yaw_inertia_kg_m2 - base.yaw_inertia_kg_m2;
        let expected = c.payload_kg * (0.25 + 0.16) / 12.0;
        assert!((added - expected).abs() < 1e-4, "{added} vs {expected}");
        assert_eq!(p.wheel_radius_m, base.wheel_radius_m);
        assert_eq!(p.battery_voltage_v, c.battery_voltage_v);
    }
    assert_eq!(seen, [true; 3], "all three terrains occur");
    assert!(light && heavy, "the payload range is covered");
}

/// Velocity after 2 s of a constant command from rest.
fn settled(params: HuskyParams, command: Twist<f32>) -> Twist<f32> {
    let mut husky = Husky::new(params).unwrap();
    husky.reset();
    let mut y = Twist::new(0.0, 0.0);
    for _ in 0..100 {
        y = husky.step(command);
    }
    y
}

#[test]
fn load_and_battery_are_felt_where_a_user_expects() {
    let base = HuskyParams::default();
    let at = |payload_kg: f32, terrain: Terrain, battery_voltage_v: f32| {
        let (rr, _) = terrain.rolling_resistance_range();
        let (mu, _) = terrain.lateral_friction_range();
        Conditions {
            payload_kg,
            payload_yaw_inertia_kg_m2: payload_kg * 0.41 / 12.0,
            terrain,
            rolling_resistance_coeff: rr,
            lateral_friction_coeff: mu,
            battery_voltage_v,
        }
        .apply(&base)
    };
    let spin = Twist::new(0.0, 0.8);
    let light = settled(at(0.0, Terrain::Concrete, 24.0), spin).angular;
    let loaded = settled(at(75.0, Terrain::Concrete, 24.0), spin).angular;
    assert!(
        loaded < 0.8 * light,
        "75 kg turns slower: {loaded} vs {light}"
    );
    let drive = Twist::new(0.8, 0.0);
    let full = settled(at(0.0, Terrain::Concrete, 29.0), drive).linear;
    let flat = settled(at(0.0, Terrain::Concrete, 22.0), drive).linear;
    assert!(
        full > 1.2 * flat,
        "a charged battery drives faster: {full} vs {flat}"
    );
    let grass = settled(at(0.0, Terrain::Grass, 24.0), drive).linear;
    let concrete = settled(at(0.0, Terrain::Concrete, 24.0), drive).linear;
    assert!(
        grass < concrete,
        "grass rolls harder: {grass} vs {concrete}"
    );
}
