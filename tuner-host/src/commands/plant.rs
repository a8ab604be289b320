//! `tuner-host plant show <preset>`: the preset's default parameters as the TOML file
//! `--plant-config` accepts, to copy and edit for your own robot.

use crate::evaluation::plant_file;
use crate::evaluation::plants::PlantName;
use crate::failure::{print_stdout, Failure};
use clap::{Args, Subcommand};

/// Options of `plant`.
#[derive(Debug, Args)]
pub struct PlantArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: PlantAction,
}

/// `plant` subcommands.
#[derive(Debug, Subcommand)]
pub enum PlantAction {
    /// Print the preset's default parameters as a commented TOML file for `--plant-config`
    /// (`tuner-host plant show husky > my-robot.toml`).
    Show {
        /// Plant model preset.
        #[arg(value_enum)]
        preset: PlantName,
    },
}

/// Runs `plant`.
///
/// # Errors
/// Writing to stdout failed, or the preset's parameters could not be written (a bug).
pub fn command(args: &PlantArgs) -> Result<u8, Failure> {
    match args.action {
        PlantAction::Show { preset } => {
            let text = plant_file::default_toml(preset)
                .map_err(|e| Failure::new(format!("plant show {}: {e}", preset.name())))?;
            print_stdout(&text)?;
        }
    }
    Ok(0)
}
