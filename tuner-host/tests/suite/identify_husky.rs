//! The `husky` grey box recovers a Husky variant's motor constant, mass, friction and
//! extra delay from the closed-loop log of the paper's training route (the tuner's own
//! `step_train.csv` of that variant: 6 s, the firmware-grade controller in the loop).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use crate::support::logs;
use pid_nostd::Gains;
use plant_model::{AnyPlant, Husky, HuskyParams, Route, VariantBounds};
use tuner_host::identify::log::{Log, Topics};
use tuner_host::identify::{identify, ModelKind};

#[test]
fn a_husky_variant_is_recovered_from_its_training_route_log() {
    let dir = tempfile::tempdir().unwrap();
    for seed in [1_u64, 3] {
        let truth = HuskyParams::A200.variant(seed, &VariantBounds::default());
        let mut plant = AnyPlant::Husky(Husky::new(truth).unwrap());
        let (u, y) = logs::closed_loop(&mut plant, Gains::new(1.0, 5.0, 0.0), &Route::train());
        let path = dir.path().join("step_train.csv");
        logs::write_csv(&path, &u, &y);
        let log = Log::read(&path, &Topics::default()).unwrap();
        let id = identify(&log, ModelKind::Husky, 0.3).unwrap();
        let AnyPlant::Husky(found) = id.plant else {
            panic!("not a husky: {:?}", id.plant)
        };
        let f = found.params();
        let near = |found: f32, truth: f32, tol: f32| ((found - truth) / truth).abs() <= tol;
        let what = format!("seed {seed}: truth {truth:?}\nfound {f:?}");
        assert!(
            near(
                f.torque_constant_nm_per_a,
                truth.torque_constant_nm_per_a,
                0.02
            ),
            "{what}"
        );
        assert!(near(f.mass_kg, truth.mass_kg, 0.05), "{what}");
        assert!(
            near(
                f.rolling_resistance_coeff,
                truth.rolling_resistance_coeff,
                0.05
            ),
            "{what}"
        );
        assert!(
            near(f.lateral_friction_coeff, truth.lateral_friction_coeff, 0.05),
            "{what}"
        );
        assert_eq!(f.extra_delay_samples, truth.extra_delay_samples, "{what}");
        // Geometry is not fitted.
        assert_eq!(f.wheel_radius_m, truth.wheel_radius_m);
    }
}

#[test]
fn the_written_husky_keeps_the_base_parameters_sensor_noise() {
    let truth = HuskyParams::A200.variant(1, &VariantBounds::default());
    let mut plant = AnyPlant::Husky(Husky::new(truth).unwrap());
    let (u, y) = logs::closed_loop(&mut plant, Gains::new(1.0, 5.0, 0.0), &Route::train());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("step_train.csv");
    logs::write_csv(&path, &u, &y);
    let log = Log::read(&path, &Topics::default()).unwrap();
    let base = HuskyParams {
        noise: plant_model::SensorNoise::new(0.004, 0.01, 77),
        ..HuskyParams::default()
    };
    let fit = tuner_host::identify::husky_fit::fit_husky(&log, log.split(0.3), &base);
    assert_eq!(fit.params.noise, base.noise);
    // The preset's own (no noise) stays none.
    let id = identify(&log, ModelKind::Husky, 0.3).unwrap();
    let AnyPlant::Husky(found) = id.plant else {
        panic!("{:?}", id.plant)
    };
    assert_eq!(found.params().noise, HuskyParams::default().noise);
}
