//! The host's closed loop on the MCU: `DualPid::new(gains::CONFIG)` against the
//! `plant-model` preset `gains::PLANT` (with the file's `PLANT_PARAMS` when it has them: a
//! plant from `--plant-config`), from rest over the train and the test routes,
//! printing `route=<name> ae_linear=<v> ae_angular=<v>` for each over semihosting, then
//! exiting 0 (1 and a message on stderr if anything fails).
//!
//! `cargo run --release` (Cortex-M4F in QEMU's MPS2-AN386). CI diffs the two lines with
//! `tuner-host evaluate --gains <same file> --route train|test`: byte for byte equal.
#![no_std]
#![no_main]

use core::fmt::{self, Write};
use cortex_m_rt::entry;
use cortex_m_semihosting::hio;
use firmware::{gains, write_ae_line, GainsScalar};
use pid_nostd::{ConfigError, DualPid};
use plant_model::{run_episode, AnyPlant, PlantError, Route};

/// What can stop the run.
enum Failure {
    #[cfg_attr(gains_plant_params, allow(dead_code))]
    UnknownPlant,
    #[cfg_attr(not(gains_plant_params), allow(dead_code))]
    PlantParams(PlantError),
    #[cfg_attr(not(gains_routes), allow(dead_code))]
    Routes(PlantError),
    Config(ConfigError),
    Output,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::UnknownPlant => {
                f.write_str("PLANT ")?;
                f.write_str(gains::PLANT)?;
                f.write_str(" is not a plant-model preset")
            }
            Self::PlantParams(e) => {
                f.write_str("PLANT_PARAMS: ")?;
                fmt::Display::fmt(e, f)
            }
            Self::Routes(e) => {
                f.write_str("ROUTES: ")?;
                fmt::Display::fmt(e, f)
            }
            Self::Config(e) => {
                f.write_str("invalid CONFIG: ")?;
                fmt::Display::fmt(e, f)
            }
            Self::Output => f.write_str("cannot write to the host's stdout"),
        }
    }
}

/// The plant the gains were tuned on: the file's parameters.
#[cfg(gains_plant_params)]
fn plant() -> Result<AnyPlant, Failure> {
    AnyPlant::from_words(gains::PLANT, gains::PLANT_PARAMS).map_err(Failure::PlantParams)
}

/// The plant the gains were tuned on: the preset's defaults.
#[cfg(not(gains_plant_params))]
fn plant() -> Result<AnyPlant, Failure> {
    AnyPlant::preset(gains::PLANT).ok_or(Failure::UnknownPlant)
}

/// The routes the gains were tuned and tested on: the file's.
#[cfg(gains_routes)]
fn routes() -> Result<(Route, Route), Failure> {
    plant_model::routes_from_words(gains::ROUTES).map_err(Failure::Routes)
}

/// The routes the gains were tuned and tested on: the paper's.
#[cfg(not(gains_routes))]
fn routes() -> Result<(Route, Route), Failure> {
    Ok((Route::train(), Route::test()))
}

fn run() -> Result<(), Failure> {
    let mut stdout = hio::hstdout().map_err(|()| Failure::Output)?;
    let mut plant = plant()?;
    let (train, test) = routes()?;
    let mut pid: DualPid<GainsScalar> = DualPid::new(gains::CONFIG).map_err(Failure::Config)?;
    for (name, route) in [("train", train), ("test", test)] {
        let report = run_episode(&mut pid, &mut plant, &route);
        write_ae_line(&mut stdout, name, &report).map_err(|fmt::Error| Failure::Output)?;
    }
    Ok(())
}

#[entry]
fn main() -> ! {
    match run() {
        Ok(()) => firmware::exit(true),
        Err(failure) => {
            if let Ok(mut stderr) = hio::hstderr() {
                let _ = writeln!(stderr, "firmware: {failure}");
            }
            firmware::exit(false)
        }
    }
}
