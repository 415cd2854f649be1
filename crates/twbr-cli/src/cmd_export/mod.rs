//! `twbr export …`: a model in another tool's format. `twbr export fmu` builds an FMI 3.0
//! FMU (Model Exchange and Co-Simulation) from the model's generated C library.

use crate::error::CliResult;
use clap::{Args, Subcommand};

mod c_sources;
mod fmu;
mod model_description;

/// Arguments of `twbr export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    #[command(subcommand)]
    what: ExportWhat,
}

/// What to export.
#[derive(Subcommand, Debug)]
enum ExportWhat {
    /// An FMI 3.0 FMU (Model Exchange and Co-Simulation, x86_64 Linux), compiled here with
    /// the system C compiler from the model's C library.
    Fmu(fmu::FmuArgs),
}

/// Runs `twbr export`.
pub fn run(a: ExportArgs) -> CliResult {
    match a.what {
        ExportWhat::Fmu(f) => fmu::run(f),
    }
}
