//! The control loop of the firmware example, `no_std` and free of any cortex-m crate, so
//! that the same code runs in the emulated Cortex-M4F (`src/main.rs`) and on the host
//! (`examples/host.rs`), the reference `cargo xtask firmware` compares it with.
//!
//! The loop is that of `crates/twbr-model/examples/embedded_loop.rs`: `flexible_twbr` with
//! a stiffer waist spring (k = 40 N·m/rad), a fixed gain K (the PD law of
//! `examples/balance.rs`), and per 1 kHz tick u = −K x, then one RK4 step of the generated
//! model (`Coefficients`, `state_derivative_with`) under that u, from a lean of 0.05 rad.
//! Every [`REPORT_EVERY`] steps [`run`] writes the state and the torques, one number a
//! line, as the exact bit pattern in hex and in decimal with enough digits to round-trip.
//!
//! Dependencies: `twbr-model` (the generated model, without default features: libm's
//! elementary functions on both targets) and `nalgebra` (the statically sized vectors).

#![no_std]
#![forbid(unsafe_code)]

use core::fmt::Write;
use nalgebra::{SMatrix, SVector};
use twbr_model::{apply_gain, state_vector, ModelError};

/// The generated model the loop runs, in single precision: its scalar is [`Real`].
#[cfg(not(feature = "f64"))]
use twbr_model::flexible_twbr::single as model;
/// The scalar of the loop: f32, the Cortex-M4F's FPU precision.
#[cfg(not(feature = "f64"))]
pub type Real = f32;
/// The generated model the loop runs, in double precision (feature `f64`).
#[cfg(feature = "f64")]
use twbr_model::flexible_twbr as model;
/// The scalar of the loop: f64 with the feature `f64` (soft-float on a Cortex-M4F).
#[cfg(feature = "f64")]
pub type Real = f64;

use model::{Coefficients, Params, NK, NQ, NU, NX};

/// The loop's rate (Hz).
pub const RATE_HZ: u16 = 1000;
/// Sample time (s).
pub const DT: Real = 1.0 / RATE_HZ as Real;
/// Number of control steps [`run`] takes.
pub const STEPS: usize = 500;
/// [`run`] writes the state and the torques before every step that is a multiple of this,
/// and after the last one.
pub const REPORT_EVERY: usize = 100;

/// What the loop needs: the model's coefficients, the gain and the state.
pub struct Controller {
    coefficients: Coefficients,
    gain: SMatrix<Real, NU, NX>,
    /// The state x = [q, q̇r].
    pub x: SVector<Real, NX>,
}

impl Default for Controller {
    fn default() -> Self {
        Self::new()
    }
}

impl Controller {
    /// The example's robot, gain and initial lean.
    pub fn new() -> Self {
        let p = Params {
            k: 40.0, // a stiffer waist spring than Table 1, as in examples/balance.rs
            ..Params::default()
        };
        // The PD law of examples/balance.rs as a gain: τ = 120 θb1 + 12 θ̇b1 + 4 ṙ0 per
        // robot, split over both wheels; u = −K x, so K holds the negated gains.
        let mut gain = SMatrix::<Real, NU, NX>::zeros();
        for wheel in 0..NU {
            gain[(wheel, 3)] = -60.0; // θb1
            gain[(wheel, NQ + 2)] = -6.0; // θ̇b1
            gain[(wheel, NQ)] = -2.0; // ṙ0
        }
        let mut q = SVector::<Real, NQ>::zeros();
        q[3] = 0.05;
        q[4] = 0.05;
        let x = state_vector(&q, &SVector::<Real, NK>::zeros()).expect("NX = NQ + NK");
        Controller {
            coefficients: Coefficients::new(&p),
            gain,
            x,
        }
    }

    /// The torques u = −K x of this tick.
    pub fn torques(&self) -> SVector<Real, NU> {
        apply_gain(&SVector::zeros(), &self.gain, &self.x, &SVector::zeros())
    }

    /// One 1 kHz tick: the torques u = −K x, then the state one step ahead under them (RK4
    /// on the generated model). Returns u.
    pub fn step(&mut self) -> Result<SVector<Real, NU>, ModelError> {
        let u = self.torques();
        let c = &self.coefficients;
        let f = |x: &SVector<Real, NX>| -> Result<SVector<Real, NX>, ModelError> {
            let q = x.fixed_rows::<NQ>(0).into_owned();
            let qr = x.fixed_rows::<NK>(NQ).into_owned();
            let d = model::state_derivative_with(&q, &qr, &u, c)?;
            state_vector(&d.q_dot, &d.qr_ddot).ok_or(ModelError::SingularMassMatrix)
        };
        let x = &self.x;
        let k1 = f(x)?;
        let k2 = f(&(x + k1 * (DT / 2.0)))?;
        let k3 = f(&(x + k2 * (DT / 2.0)))?;
        let k4 = f(&(x + k3 * DT))?;
        self.x = x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (DT / 6.0);
        Ok(u)
    }
}

/// Called around every control step by [`run`]: the firmware reads a timer here, the host
/// does nothing.
pub trait StepTimer {
    /// Just before a step.
    fn start(&mut self) {}
    /// Just after it.
    fn stop(&mut self) {}
}

/// A [`StepTimer`] that measures nothing.
pub struct NoTimer;

impl StepTimer for NoTimer {}

/// Why [`run`] stopped early.
#[derive(Debug)]
pub enum Error {
    /// The model failed at this step (m(q) not positive definite).
    Model(usize, ModelError),
    /// The output could not be written.
    Write,
}

impl From<core::fmt::Error> for Error {
    fn from(_: core::fmt::Error) -> Self {
        Error::Write
    }
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Error::Model(step, e) => write!(f, "step {step}: {e}"),
            Error::Write => f.write_str("the output could not be written"),
        }
    }
}

/// One number: name, the bit pattern in hex, and the decimal that round-trips (9
/// significant digits for f32, 17 for f64).
fn number(out: &mut impl Write, step: usize, name: &str, v: Real) -> core::fmt::Result {
    let bytes = core::mem::size_of::<Real>();
    let digits = if bytes == 4 { 8 } else { 16 };
    writeln!(
        out,
        "step {step} {name} {:#0w$x} {v:.digits$e}",
        v.to_bits(),
        w = 2 + 2 * bytes
    )
}

/// The state and the torques that the next step applies, one line each.
fn report(out: &mut impl Write, step: usize, c: &Controller) -> core::fmt::Result {
    let info = &twbr_model::flexible_twbr::INFO;
    let names = info.coordinates.iter().chain(info.quasi_velocities);
    for (name, v) in names.zip(c.x.iter()) {
        number(out, step, name.name, *v)?;
    }
    for (input, v) in info.inputs.iter().zip(c.torques().iter()) {
        number(out, step, input.name, *v)?;
    }
    Ok(())
}

/// Runs [`STEPS`] control steps from the initial state and writes a header line, the state
/// and torques every [`REPORT_EVERY`] steps and a last line `done N steps`. `timer` is
/// called around each step (nothing else is inside the measured interval).
pub fn run(out: &mut impl Write, timer: &mut impl StepTimer) -> Result<(), Error> {
    let mut c = Controller::new();
    writeln!(
        out,
        "twbr-firmware flexible_twbr {}: {STEPS} steps at {RATE_HZ} Hz, RK4",
        core::any::type_name::<Real>()
    )?;
    for step in 0..STEPS {
        if step % REPORT_EVERY == 0 {
            report(out, step, &c)?;
        }
        timer.start();
        let r = c.step();
        timer.stop();
        r.map_err(|e| Error::Model(step, e))?;
    }
    report(out, STEPS, &c)?;
    writeln!(out, "done {STEPS} steps")?;
    Ok(())
}
