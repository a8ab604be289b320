//! The `tuner-host` command line: parsing, dispatch to the [`crate::commands`], and
//! turning every error into one line on stderr and an exit code (2 for usage errors, 1 for
//! anything else, 130 on Ctrl-C).

use crate::commands::{compare, evaluate, identify, plant, tune};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

/// Tune the gains of the dual (linear + angular velocity) PID by Evolutionary Programming
/// against a plant model, and emit them as a Rust constants file.
#[derive(Debug, Parser)]
#[command(
    name = "tuner-host",
    version,
    about,
    args_conflicts_with_subcommands = true,
    after_help = "Example: tuner-host --experiment 3 --emit gains.rs"
)]
pub struct Cli {
    /// Subcommands; without one, `tuner-host` tunes.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Tuning options.
    #[command(flatten)]
    pub tune: tune::TuneArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Re-run an emitted gains file on a route and print its AE and step metrics.
    Evaluate(evaluate::EvaluateArgs),
    /// Run every algorithm over several seeds at the same evaluation budget and write
    /// `compare.csv` and `compare.md`.
    Compare(compare::CompareArgs),
    /// Plant presets: `plant show <preset>` prints its parameters as a `--plant-config`
    /// file.
    Plant(plant::PlantArgs),
    /// Fit a plant model (`fopdt`, `sopdt`, `husky`) to a log of your robot (CSV or ROS 2
    /// bag) and write it as a `--plant-config` file.
    Identify(identify::IdentifyArgs),
    /// On a live ROS 2 robot or simulator (feature `ros2`): serve a plant as a robot,
    /// evaluate gains on it, tune on it.
    #[cfg(feature = "ros2")]
    Ros2(crate::commands::ros2::Ros2Args),
}

/// Entry point: parses `std::env::args`, runs, and returns the exit code.
pub fn main() -> ExitCode {
    #[cfg(not(feature = "ros2"))]
    if std::env::args_os()
        .nth(1)
        .is_some_and(|word| word == "ros2")
    {
        // clap would say only "unrecognized subcommand": name what is missing instead.
        eprintln!("{NO_ROS2}");
        return ExitCode::from(2);
    }
    let cli = match parse(std::env::args_os()) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            // clap's own message whole: the missing arguments, the valid values, the "did
            // you mean", the usage line (only the tool's own errors are one line). Its exit
            // code: 0 for --help and --version, 2 for a usage error.
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
    };
    let command_line = provenance_command(std::env::args().skip(1));
    let result = match cli.command {
        Some(Command::Evaluate(args)) => evaluate::command(&args),
        Some(Command::Compare(args)) => compare::command(&args),
        Some(Command::Plant(args)) => plant::command(&args),
        Some(Command::Identify(args)) => identify::command(&args),
        #[cfg(feature = "ros2")]
        Some(Command::Ros2(args)) => crate::commands::ros2::command(&args, &command_line),
        None => tune::command(&cli.tune, &command_line),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(failure) => {
            eprintln!("tuner-host: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}

/// What `tuner-host ros2 ...` says in a build without the `ros2` feature.
#[cfg(not(feature = "ros2"))]
const NO_ROS2: &str = "tuner-host: `ros2` needs the cargo feature `ros2`, which this build \
     lacks; rebuild with: cargo build --release -p tuner-host --features ros2 \
     (or run: cargo run --release -p tuner-host --features ros2 -- ros2 ...)";

/// Parses a command line. A value that starts with `-` and reads as a number is a value,
/// in every subcommand: `--budget -5` is then refused by name (`invalid value '-5'`), not
/// taken for an unknown option.
///
/// # Errors
/// clap's, for `--help`, `--version` and usage errors.
pub fn parse<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let mut matches = negative_numbers(Cli::command()).try_get_matches_from(args)?;
    Cli::from_arg_matches_mut(&mut matches)
}

/// `command` and all its subcommands with `allow_negative_numbers` (a per-command setting).
fn negative_numbers(command: clap::Command) -> clap::Command {
    command
        .allow_negative_numbers(true)
        .mut_subcommands(negative_numbers)
}

/// The command line as provenance: the program's name rather than its path, and without
/// the options that cannot change a result (`--threads`, `--quiet`), so that the same run
/// gives the same bytes wherever and however it is started.
fn provenance_command(args: impl Iterator<Item = String>) -> String {
    let mut words = vec!["tuner-host".to_string()];
    let mut skip_value = false;
    for arg in args {
        if std::mem::take(&mut skip_value) {
            continue;
        }
        match arg.as_str() {
            "--threads" => skip_value = true,
            "--quiet" | "-q" => {}
            a if a.starts_with("--threads=") => {}
            _ => words.push(arg),
        }
    }
    words.join(" ")
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    #[test]
    fn a_negative_number_is_a_value_refused_by_name() {
        let err = super::parse(["tuner-host", "--budget", "-5"]).unwrap_err();
        assert_eq!(err.kind(), clap::error::ErrorKind::ValueValidation);
        assert!(err.to_string().contains("'-5'"), "{err}");
    }

    #[test]
    fn provenance_omits_what_cannot_change_the_result() {
        let args = [
            "--threads",
            "2",
            "--seed",
            "4",
            "-q",
            "--threads=1",
            "--emit",
            "g.rs",
        ];
        assert_eq!(
            super::provenance_command(args.iter().map(|s| s.to_string())),
            "tuner-host --seed 4 --emit g.rs"
        );
    }

    #[test]
    fn verify_cli() {
        Cli::command().debug_assert();
    }
}
