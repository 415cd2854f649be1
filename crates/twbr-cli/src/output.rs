//! Writing results to stdout: a closed pipe (`twbr models | head`) ends quietly.

use crate::error::{CliError, CliResult};
use std::io::Write;

/// Writes `text` to stdout; a broken pipe is not an error, any other failure is.
pub fn print(text: &str) -> CliResult {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::failure(format!("cannot write to stdout: {e}"))),
    }
}
