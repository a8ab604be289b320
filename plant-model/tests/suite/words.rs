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

#[test]
fn a_controller_setup_other_than_the_presets_travels_with_the_words() {
    use plant_model::{ChannelLimits, CommandForm, ControllerSetup, CONTROLLER_WORD_NAMES};
    let setup = ControllerSetup::identified(CommandForm::Velocity, 0.8, 1.2);
    for name in ["fopdt", "sopdt"] {
        let plant = AnyPlant::preset(name)
            .unwrap()
            .with_controller(setup)
            .unwrap();
        let words = plant.to_words();
        let own = AnyPlant::word_names(name).len();
        assert_eq!(words.len(), own + CONTROLLER_WORD_NAMES.len());
        assert_eq!(
            AnyPlant::word_name(name, own + 7),
            "controller.linear.output_max"
        );
        let back = AnyPlant::from_words(name, &words).unwrap();
        assert_eq!(back.controller_setup(), setup, "{name}");
        assert_eq!(back, plant, "{name}");
    }
    // The preset's own setup adds no word (the files of earlier rounds stay as they were).
    let plain = AnyPlant::preset("fopdt").unwrap();
    assert_eq!(plain.to_words().len(), 6);
    // A bad block is refused by name.
    let mut bad = AnyPlant::preset("fopdt")
        .unwrap()
        .with_controller(ControllerSetup {
            linear: ChannelLimits::symmetric(2.0),
            ..ControllerSetup::TEXTBOOK
        })
        .unwrap()
        .to_words()
        .to_vec();
    bad[6] = 7;
    let err = AnyPlant::from_words("fopdt", &bad).unwrap_err();
    assert_eq!(err.name(), "controller.command");
    // Husky takes effort, morse-like accumulates velocity: the other form is refused.
    let husky = AnyPlant::preset("husky").unwrap();
    assert_eq!(husky.with_controller(setup).unwrap_err().name(), "command");
    let morse = AnyPlant::preset("morse-like").unwrap();
    assert_eq!(
        morse
            .with_controller(ControllerSetup::TEXTBOOK)
            .unwrap_err()
            .name(),
        "command"
    );
}

#[test]
fn fopdt_and_sopdt_noise_travels_with_the_words() {
    use plant_model::{CommandForm, ControllerSetup, NOISE_WORD_NAMES};
    use plant_model::{Fopdt, FopdtParams, Sopdt, SopdtParams, CONTROLLER_WORD_NAMES};
    let noise = SensorNoise::new(0.004, 0.0, (7 << 32) | 3);
    let fopdt = Fopdt::new(FopdtParams::default(), FopdtParams::default())
        .unwrap()
        .with_noise(noise)
        .unwrap();
    let sopdt = Sopdt::new(SopdtParams::default(), SopdtParams::default())
        .unwrap()
        .with_noise(noise)
        .unwrap();
    let setup = ControllerSetup::identified(CommandForm::Velocity, 0.8, 1.2);
    for plant in [AnyPlant::Fopdt(fopdt), AnyPlant::Sopdt(sopdt)] {
        for with_setup in [false, true] {
            let plant = if with_setup {
                plant.with_controller(setup).unwrap()
            } else {
                plant
            };
            let words = plant.to_words();
            let own = AnyPlant::word_names(plant.name()).len();
            let extra = if with_setup {
                CONTROLLER_WORD_NAMES.len()
            } else {
                0
            };
            assert_eq!(words.len(), own + NOISE_WORD_NAMES.len() + extra);
            assert_eq!(
                AnyPlant::word_name_in(plant.name(), words.len(), own + 2),
                "noise.seed (low 32 bits)"
            );
            if with_setup {
                assert_eq!(
                    AnyPlant::word_name_in(plant.name(), words.len(), own + 4),
                    "controller.command (0 effort, 1 velocity)"
                );
            }
            let back = AnyPlant::from_words(plant.name(), &words).unwrap();
            assert_eq!(back, plant, "{} setup {with_setup}", plant.name());
        }
    }
    // A bad standard deviation in the block is refused by name.
    let mut words = AnyPlant::Fopdt(fopdt).to_words().to_vec();
    words[6] = (-1.0_f32).to_bits();
    assert_eq!(
        AnyPlant::from_words("fopdt", &words).unwrap_err().name(),
        "noise.linear_std"
    );
}
