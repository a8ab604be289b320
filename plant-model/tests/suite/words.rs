//! `PLANT_PARAMS` words: every preset's parameters go to words and back exactly, and a
//! wrong count or a bad value is refused by name.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use plant_model::{
    AnyPlant, Husky, HuskyParams, MorseLike, MorseLikeParams, SensorNoise, VariantBounds,
};

#[test]
fn every_preset_round_trips_through_its_words() {
    let mut husky = HuskyParams::A200.variant(9, &VariantBounds::default());
    husky.noise = SensorNoise::new(0.01, 0.02, u64::MAX - 5);
    let morse = MorseLikeParams {
        noise: SensorNoise::new(0.001, 0.0, 1 << 40),
        ..MorseLikeParams::default()
    };
    let mut plants: Vec<AnyPlant> = AnyPlant::PRESETS
        .iter()
        .map(|name| AnyPlant::preset(name).unwrap())
        .collect();
    plants.push(AnyPlant::Husky(Husky::new(husky).unwrap()));
    plants.push(AnyPlant::MorseLike(MorseLike::new(morse).unwrap()));
    for plant in plants {
        let words = plant.to_words();
        assert_eq!(words.len(), AnyPlant::word_names(plant.name()).len());
        let back = AnyPlant::from_words(plant.name(), &words).unwrap();
        assert_eq!(back, plant, "{}", plant.name());
    }
}

#[test]
fn bad_words_are_refused_by_name() {
    let words = AnyPlant::preset("fopdt").unwrap().to_words();
    let err = AnyPlant::from_words("fopdt", &words[..5]).unwrap_err();
    assert_eq!(err.name(), "angular.dead_time_s");
    let mut more = words.to_vec();
    more.push(0);
    assert_eq!(
        AnyPlant::from_words("fopdt", &more).unwrap_err().name(),
        "PLANT_PARAMS"
    );
    let mut bad = words.to_vec();
    bad[1] = (-1.0_f32).to_bits();
    assert_eq!(
        AnyPlant::from_words("fopdt", &bad).unwrap_err().name(),
        "time_constant_s"
    );
    assert_eq!(
        AnyPlant::from_words("segway", &words).unwrap_err().name(),
        "PLANT"
    );
}
