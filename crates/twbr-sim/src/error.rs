//! Errors of the simulation: bad configuration, faults during a run, output.

use std::path::PathBuf;

/// Why a simulation could not be set up, run or written.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The configuration is wrong (unknown scenario or state name, a bad step
    /// size or tolerance, a locked coordinate given a velocity, …): the
    /// user's mistake, found before anything runs.
    #[error("{0}")]
    Config(String),
    /// The run stopped: the time, the state and the cause.
    #[error("simulation ({equations} equations) stopped at t = {t} s: {cause}; state: {state}")]
    Fault {
        /// Which equations were integrated (`derived` or `paper`).
        equations: &'static str,
        /// Time of the faulty state, in s.
        t: f64,
        /// The state as `name=value` pairs.
        state: String,
        /// What was wrong.
        cause: String,
    },
    /// A file could not be written.
    #[error("{}: {message}", path.display())]
    Output {
        /// The file or directory.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A plot could not be drawn.
    #[error("plot: {0}")]
    Plot(String),
}
