//! Parameters load from TOML as the host writes them (feature `serde`).
#![cfg(feature = "serde")]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use plant_model::{FopdtParams, HuskyParams, MorseLikeParams, Segment};

#[test]
fn partial_files_fill_in_the_defaults() {
    let p: HuskyParams = toml::from_str("mass_kg = 70.0\n[noise]\nlinear_std = 0.01\n").unwrap();
    assert_eq!(p.mass_kg, 70.0);
    assert_eq!(p.noise.linear_std, 0.01);
    assert_eq!(p.track_m, HuskyParams::default().track_m);
    let m: MorseLikeParams = toml::from_str("max_linear_accel_m_s2 = inf\n").unwrap();
    assert_eq!(m.max_linear_accel_m_s2, f32::INFINITY);
    m.validate().unwrap();
    let f: FopdtParams = toml::from_str("gain = 2.0\n").unwrap();
    assert_eq!(f.time_constant_s, FopdtParams::default().time_constant_s);
    let s: Segment =
        toml::from_str("duration_s = 2.0\nlinear = 0.5\nangular = 0.0\nshape = \"ramp\"\n")
            .unwrap();
    assert_eq!(s, Segment::ramp(2.0, 0.5, 0.0));
}

#[test]
fn unknown_keys_are_rejected() {
    assert!(toml::from_str::<HuskyParams>("mass = 70.0\n").is_err());
    assert!(toml::from_str::<FopdtParams>("gain = 1.0\ndelay = 2\n").is_err());
}
