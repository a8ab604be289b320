//! The `tuner-host` command line: parsing, dispatch to [`crate::tune`],
//! [`crate::evaluate`] and [`crate::compare`], and turning every error into one line
//! on stderr and an exit code (2 for usage errors, 1 for anything else, 130 on Ctrl-C).

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// The seed used when `--seed` is not given. Fixed, so the default run is reproducible.
pub const DEFAULT_SEED: u64 = 20_190_527;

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
    pub tune: crate::tune::TuneArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Re-run an emitted gains file on a route and print its AE and step metrics.
    Evaluate(crate::evaluate::EvaluateArgs),
    /// Run every algorithm over several seeds at the same evaluation budget and write
    /// `compare.csv` and `compare.md`.
    Compare(crate::compare::CompareArgs),
    /// On a live ROS 2 robot or simulator (feature `ros2`): serve a plant as a robot,
    /// evaluate gains, tune.
    #[cfg(feature = "ros2")]
    Ros2(crate::ros2::commands::Ros2Args),
}

/// An error for the user: one line, and the exit code to leave with.
#[derive(Debug)]
pub struct Failure {
    /// What went wrong, naming the bad value.
    pub message: String,
    /// Process exit code.
    pub code: u8,
}

impl Failure {
    /// A runtime failure (exit 1).
    pub fn new(message: impl std::fmt::Display) -> Self {
        Self {
            message: message.to_string(),
            code: 1,
        }
    }

    /// A usage failure (exit 2).
    pub fn usage(message: impl std::fmt::Display) -> Self {
        Self {
            message: message.to_string(),
            code: 2,
        }
    }
}

/// Writes `text` to stdout. A closed pipe (`tuner-host ... | head -1`) is not an error:
/// the reader has what it wanted. Any other write error is a failure, not a panic.
///
/// # Errors
/// Writing to stdout failed for another reason than a closed pipe.
pub fn print_stdout(text: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Failure::new(format!("cannot write to stdout: {e}")))
        }
        _ => Ok(()),
    }
}

/// Entry point: parses `std::env::args`, runs, and returns the exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // clap explains over several lines; the first names the bad value.
            let text = e.render().to_string();
            let line = text
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("usage error");
            eprintln!("tuner-host: {}", line.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    let command_line = provenance_command(std::env::args().skip(1));
    let result = match cli.command {
        Some(Command::Evaluate(args)) => crate::evaluate::command(&args),
        Some(Command::Compare(args)) => crate::compare::command(&args),
        #[cfg(feature = "ros2")]
        Some(Command::Ros2(args)) => crate::ros2::commands::command(&args),
        None => crate::tune::command(&cli.tune, &command_line),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(failure) => {
            eprintln!("tuner-host: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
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
