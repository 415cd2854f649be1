//! The CLI's error type: a user's mistake exits with code 2, anything else with 1.

use std::fmt;

/// An error that ends the command with one line on stderr.
#[derive(Debug)]
pub struct CliError {
    /// What went wrong, naming the input and where.
    pub message: String,
    /// Process exit code: 2 for bad input (flags, files, numbers), 1 for a failure.
    pub code: i32,
}

impl CliError {
    /// A user's mistake (bad flag, value, file): exit code 2.
    pub fn usage(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            code: 2,
        }
    }

    /// A failure that is not the user's input (exit code 1).
    pub fn failure(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            code: 1,
        }
    }
}

impl CliError {
    /// The same error with `context: ` before its message (e.g. `stdin line 3`).
    pub fn context(self, context: &str) -> Self {
        CliError {
            message: format!("{context}: {}", self.message),
            code: self.code,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Result of a subcommand.
pub type CliResult<T = ()> = Result<T, CliError>;

/// A control-design error: the user's (exit 2) or a numerical failure (exit 1).
pub fn control_error(e: twbr_control::ControlError) -> CliError {
    if e.is_user_error() {
        CliError::usage(e.to_string())
    } else {
        CliError::failure(e.to_string())
    }
}

/// A simulation error: a configuration or output error is the user's (exit 2), a fault
/// during the run or a plot that cannot be drawn a failure (exit 1).
pub fn sim_error(e: twbr_sim::SimError) -> CliError {
    use twbr_sim::SimError;
    match e {
        SimError::Config(_) | SimError::Output { .. } => CliError::usage(e.to_string()),
        SimError::Fault { .. } | SimError::Plot(_) => CliError::failure(e.to_string()),
    }
}
