//! Seeded randomness: sensor noise and parameter variants are reproducible from the seed.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use pid_nostd::Twist;
use plant_model::noise::Gaussian;
use plant_model::{
    Fopdt, FopdtParams, Husky, HuskyParams, MorseLike, MorseLikeParams, Plant, SensorNoise,
    VariantBounds,
};

fn trace<P: Plant>(plant: &mut P) -> Vec<Twist<f32>> {
    plant.reset();
    (0..200).map(|_| plant.step(Twist::new(0.5, 0.2))).collect()
}

#[test]
fn noise_is_reproducible_from_its_seed() {
    let with = |seed| {
        Husky::new(HuskyParams {
            noise: SensorNoise::new(0.01, 0.02, seed),
            ..HuskyParams::default()
        })
        .unwrap()
    };
    let mut a = with(1);
    let first = trace(&mut a);
    assert_eq!(first, trace(&mut a), "reset restarts the stream");
    assert_eq!(first, trace(&mut with(1)));
    assert_ne!(first, trace(&mut with(2)));
    let mut quiet = Husky::new(HuskyParams::default()).unwrap();
    assert_ne!(first, trace(&mut quiet));

    let morse = MorseLikeParams {
        noise: SensorNoise::new(0.01, 0.0, 5),
        ..MorseLikeParams::default()
    };
    assert_eq!(
        trace(&mut MorseLike::new(morse).unwrap()),
        trace(&mut MorseLike::new(morse).unwrap())
    );
    let fopdt = Fopdt::new(FopdtParams::default(), FopdtParams::default()).unwrap();
    let noisy = fopdt.with_noise(SensorNoise::new(0.0, 0.01, 9)).unwrap();
    let (clean, noisy) = (trace(&mut fopdt.clone()), trace(&mut noisy.clone()));
    assert!(clean.iter().zip(&noisy).all(|(c, n)| c.linear == n.linear));
    assert!(clean
        .iter()
        .zip(&noisy)
        .any(|(c, n)| c.angular != n.angular));
    assert!(fopdt.with_noise(SensorNoise::new(-1.0, 0.0, 0)).is_err());
}

#[test]
fn gaussian_has_the_right_moments() {
    let mut g = Gaussian::new(2024);
    let n = 20_000;
    let draws: Vec<f64> = (0..n).map(|_| f64::from(g.sample())).collect();
    let mean = draws.iter().sum::<f64>() / n as f64;
    let var = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
    assert!(mean.abs() < 0.03, "{mean}");
    assert!((var.sqrt() - 1.0).abs() < 0.03, "{var}");
}

#[test]
fn variants_are_deterministic_and_within_bounds() {
    let base = HuskyParams::default();
    let bounds = VariantBounds::default();
    assert_eq!(base.variant(7, &bounds), base.variant(7, &bounds));
    assert_ne!(base.variant(7, &bounds), base.variant(8, &bounds));
    let mut delays = [false; 3];
    for seed in 0..200 {
        let v = base.variant(seed, &bounds);
        v.validate().unwrap();
        let ratio = |a: f32, b: f32| a / b;
        assert!((0.8..=1.2).contains(&ratio(v.mass_kg, base.mass_kg)));
        let (m, j) = (
            ratio(v.mass_kg, base.mass_kg),
            ratio(v.yaw_inertia_kg_m2, base.yaw_inertia_kg_m2),
        );
        assert!((m - j).abs() < 1e-6, "mass and inertia scale together");
        assert!((0.7..=1.3).contains(&ratio(
            v.lateral_friction_coeff,
            base.lateral_friction_coeff
        )));
        assert!((0.9..=1.1).contains(&ratio(
            v.torque_constant_nm_per_a,
            base.torque_constant_nm_per_a
        )));
        delays[usize::from(v.extra_delay_samples)] = true;
        assert_eq!(v.wheel_radius_m, base.wheel_radius_m);
    }
    assert_eq!(delays, [true; 3], "0, 1 and 2 extra samples all occur");
    let none = VariantBounds {
        mass_frac: 0.0,
        friction_frac: 0.0,
        motor_constant_frac: 0.0,
        max_extra_delay_samples: 0,
    };
    assert_eq!(base.variant(3, &none), base);
}

#[test]
fn extra_delay_delays_the_measurement() {
    let mut late = Husky::new(HuskyParams {
        extra_delay_samples: 2,
        ..HuskyParams::default()
    })
    .unwrap();
    let mut normal = Husky::new(HuskyParams::default()).unwrap();
    let a = trace(&mut normal);
    let b = trace(&mut late);
    assert_eq!(&a[..198], &b[2..]);
}
