//! Control design on the generated two-wheeled-robot models, for any model of
//! `twbr-model` (any number of coordinates, quasi-velocities and inputs):
//!
//! - [`trim`]: operating points with q̈r = 0 (equilibria and steady motions), by damped
//!   Gauss–Newton on the model's Jacobians;
//! - [`design`]: the linearization x = [q, q̇r] (21), (24) with the cyclic coordinates
//!   dropped after a numerical check;
//! - [`care`]: the continuous-time algebraic Riccati equation (matrix sign function);
//! - [`lqr`]: the LQR gain on the design model;
//! - [`discretize`]: exact zero-order-hold discretisation (matrix exponential, Padé
//!   scaling and squaring);
//! - [`dare`]: the discrete-time algebraic Riccati equation (structure-preserving
//!   doubling, Newton–Hewer refinement);
//! - [`dlqr`]: the discrete-time LQR gain for a controller sampled every dt;
//! - [`identify`]: parameter identification from a recorded trajectory (output error on
//!   short windows with free initial states, exact sensitivities, identifiability);
//! - [`kalman`]: the steady-state discrete Kalman filter from chosen measurements;
//! - [`law`]: the LQR and PD balance laws as simulator inputs (with saturation);
//! - [`closed_loop`]: closed-loop runs on the nonlinear model, pushes, the recovery
//!   test and the bisection for the largest recoverable tilt;
//! - [`sampled`]: the sampled closed loop (control rate, zero-order hold, delay, sensor
//!   noise and quantization, the Kalman estimate);
//! - [`sensitivity`]: the derivatives of the closed-loop eigenvalues with respect to the
//!   parameters (exact parameter Jacobians, the gain fixed) and each parameter's stable
//!   range;
//! - [`balance`]: the balance experiment (a law from a tilt, with saturation and a push)
//!   and the recovery table with its monotonicity check.
//!
//! Linearizations always come from [`twbr_model::DynModel::linearize`].

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod balance;
pub mod care;
pub mod closed_loop;
pub mod dare;
pub mod design;
pub mod discretize;
pub mod dlqr;
mod error;
pub mod identify;
pub mod kalman;
pub mod law;
pub mod lqr;
pub mod sampled;
pub mod sensitivity;
pub mod trim;

pub use error::{ControlError, Result};
