//! `twbr`: evaluate, audit and simulate the generated two-wheeled-robot models.

mod args;
mod cmd_animate;
mod cmd_audit;
mod cmd_contact;
mod cmd_eval;
mod cmd_export;
mod cmd_identify;
mod cmd_import_urdf;
mod cmd_kalman;
mod cmd_linearize;
mod cmd_lqr;
mod cmd_models;
mod cmd_simulate;
mod cmd_trim;
mod error;
mod gain_header;
mod output;
mod params;

use clap::{Parser, Subcommand};
use error::CliError;

/// twbr: symbolic-derivation toolchain for two-wheeled balancing robots.
#[derive(Parser, Debug)]
#[command(name = "twbr", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Evaluate m(q), f(q, q̇r) and SE(q) at one state (or a JSON Lines batch on stdin).
    Eval(cmd_eval::EvalArgs),
    /// List the generated models with their coordinates and parameters.
    Models(cmd_models::ModelsArgs),
    /// Compare a claims file (default: the paper's appendix (26)–(30)) with the derivation, entry by entry.
    Audit(cmd_audit::AuditArgs),
    /// Simulate a paper scenario (Figs. 3–5), or any model from rest (--model), to CSV and plots.
    Simulate(cmd_simulate::SimulateArgs),
    /// Animate a simulation in 3-D: a self-contained HTML page (and a GIF with --gif).
    Animate(cmd_animate::AnimateArgs),
    /// The ground's force on each rolling disc (normal, longitudinal, lateral) at one state.
    Contact(cmd_contact::ContactArgs),
    /// Linearize ẋ = [Sᵀ(q)q̇r, q̈r] at a state and input: A, B and the eigenvalues of A.
    Linearize(cmd_linearize::LinearizeArgs),
    /// Find an operating point with q̈r = 0 (equilibrium or steady motion).
    Trim(cmd_trim::TrimArgs),
    /// Design an LQR at an operating point: gain, closed-loop eigenvalues, residual.
    Lqr(cmd_lqr::LqrArgs),
    /// Design a steady-state discrete Kalman filter from chosen measurements: gains, eigenvalues.
    Kalman(cmd_kalman::KalmanArgs),
    /// Estimate named parameters from a recorded trajectory (CSV), with standard errors.
    Identify(cmd_identify::IdentifyArgs),
    /// Export a model in another tool's format: `twbr export fmu` (an FMI 3.0 FMU).
    Export(cmd_export::ExportArgs),
    /// Write a model file (derive/models/NAME.py) from a URDF robot description.
    ImportUrdf(cmd_import_urdf::ImportUrdfArgs),
}

fn main() {
    // A panic is a bug; the user still gets one line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("twbr: internal error{at}: {msg} (please report this)");
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                    let _ = output::print(&e.to_string());
                    std::process::exit(0);
                }
                _ => {
                    // One line naming the problem; clap's full text would be several.
                    let text = e.to_string();
                    let first = text.lines().next().unwrap_or("invalid arguments");
                    eprintln!("twbr: {}", first.trim_start_matches("error: "));
                    std::process::exit(2);
                }
            }
        }
    };
    let result = match cli.command {
        Command::Eval(a) => cmd_eval::run(a),
        Command::Models(a) => cmd_models::run(a),
        Command::Audit(a) => cmd_audit::run(a),
        Command::Simulate(a) => cmd_simulate::run(a),
        Command::Animate(a) => cmd_animate::run(a),
        Command::Contact(a) => cmd_contact::run(a),
        Command::Linearize(a) => cmd_linearize::run(a),
        Command::Trim(a) => cmd_trim::run(a),
        Command::Lqr(a) => cmd_lqr::run(a),
        Command::Kalman(a) => cmd_kalman::run(a),
        Command::Identify(a) => cmd_identify::run(a),
        Command::Export(a) => cmd_export::run(a),
        Command::ImportUrdf(a) => cmd_import_urdf::run(a),
    };
    if let Err(CliError { message, code }) = result {
        eprintln!("twbr: {message}");
        std::process::exit(code);
    }
}
