//! The one error type of the tool and the one way it writes to stdout. Depends on nothing
//! else of the crate, so every layer (plants, objectives, commands) can return a
//! [`Failure`] without importing the command line.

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
