//! The plant TOML reader (`--plant-config FILE.toml`) on any text, for each preset: a
//! clear error or a plant, never a panic; a plant it accepts runs a few periods of the
//! harshest commands without a panic, and an episode on it has finite scores (a
//! diverging plant is scored by `DIVERGED_ERROR`, never NaN).
#![no_main]

use libfuzzer_sys::fuzz_target;
use pid_nostd::{DualPid, Gains, Twist};
use plant_model::controller_setup::default_controller;
use plant_model::{run_episode, Plant, Route, Segment};
use std::path::PathBuf;
use std::sync::OnceLock;
use tuner_host::evaluation::plants::{load, PlantName};

/// The reader takes a path, so each input goes through one file of this process.
fn scratch() -> &'static PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        std::env::temp_dir().join(format!("evopid-fuzz-plant-{}.toml", std::process::id()))
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&which, text)) = data.split_first() else {
        return;
    };
    let name = match which % 3 {
        0 => PlantName::Husky,
        1 => PlantName::MorseLike,
        _ => PlantName::Fopdt,
    };
    if std::fs::write(scratch(), text).is_err() {
        return;
    }
    let Ok(mut plant) = load(name, Some(scratch().as_path())) else {
        return;
    };
    for command in [
        (1.0, 1.0),
        (-1.0, 1.0),
        (1.0e6, -1.0e6),
        (f32::MAX, f32::MIN),
    ] {
        plant.step(Twist::new(command.0, command.1));
    }
    // A short episode: the longest plants (65 535 substeps) stay fast enough to fuzz.
    let Ok(route) = Route::new(&[Segment::step(0.1, 0.5, -0.5)]) else {
        return;
    };
    let gains = Gains::new(1.0, 1.0, 0.01);
    let Ok(mut pid) = DualPid::new(default_controller(&plant, gains, gains)) else {
        return;
    };
    let report = run_episode(&mut pid, &mut plant, &route);
    // "Finite, so metrics stay comparable (never NaN)" (plant_model::DIVERGED_ERROR).
    for m in [&report.linear, &report.angular] {
        for score in [m.ae, m.iae, m.ise, m.mse, m.itae, m.max_abs_error] {
            assert!(score.is_finite() && score >= 0.0, "score {score} in {m:?}");
        }
    }
});
