//! The robot as an ODE system on the state X = [q, q̇r].
//!
//! The paper's state (23) is [q_r, q̇_r]; here the full q (12) is integrated
//! instead, so that the path (x, y) and the wheel angles come out too:
//!
//! ```text
//! q̇  = Sᵀ(q) · q̇r                                   (21)
//! m(q) · q̈r = f(q, q̇r) + SE(q) · u(t, q, q̇r)         (24)–(25)
//! ```
//!
//! Locking: a chosen set L of quasi-velocities is held at zero (for Fig. 3,
//! the chassis and wheels: r0_dot, alpha_dot, theta_b1_dot). Their
//! accelerations are zero and the free ones F solve the reduced system
//!
//! ```text
//! m_FF(q) · q̈r_F = (f(q, q̇r) + SE(q) · u)_F
//! ```
//!
//! i.e. the rows of the locked coordinates, which would carry the unknown
//! holding forces, are dropped; with q̇r_L = 0 the terms m_FL·q̈r_L vanish.

use crate::integrate::{fd_jacobian, OdeSystem};
use nalgebra::{DMatrix, DVector};
use std::fmt;
use twbr_model::{DynModel, ModelError, PreparedModel};

/// Motor torques u as a function of time and state: plug a controller in here.
///
/// It is called at every stage of the integrator (not only at output rows),
/// so it must be a function of (t, q, q̇r) alone — a continuous-time control
/// law. The torques must be finite.
pub trait Input: Sync {
    /// Writes u(t, q, q̇r) into `u` (one entry per model input).
    fn torque(&self, t: f64, q: &[f64], qr_dot: &[f64], u: &mut [f64]);

    /// u at a stage time t of the fixed step `step` = (t0, h) of rk4. The default is
    /// [`torque`](Self::torque) at t; a piecewise-constant input
    /// ([`crate::schedule::InputSchedule`]) takes at the step's ends the value on the
    /// step's side of a knot.
    fn torque_in_step(&self, t: f64, step: (f64, f64), q: &[f64], qr_dot: &[f64], u: &mut [f64]) {
        let _ = step;
        self.torque(t, q, qr_dot, u);
    }
}

/// Constant torques, u(t, X) = u0.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantTorque(pub Vec<f64>);

impl Input for ConstantTorque {
    fn torque(&self, _t: f64, _q: &[f64], _qr_dot: &[f64], u: &mut [f64]) {
        u.copy_from_slice(&self.0);
    }
}

impl<F> Input for F
where
    F: Fn(f64, &[f64], &[f64], &mut [f64]) + Sync,
{
    fn torque(&self, t: f64, q: &[f64], qr_dot: &[f64], u: &mut [f64]) {
        self(t, q, qr_dot, u)
    }
}

/// Why the right-hand side could not be evaluated at a state.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// The model refused the arguments or m(q) is not positive definite.
    Model(ModelError),
    /// The reduced mass matrix m_FF(q) of the free coordinates is not
    /// positive definite.
    SingularReducedMass,
    /// The input function returned a non-finite torque.
    NonFiniteTorque(Vec<f64>),
    /// The energy could not be evaluated (energy column).
    Energy(ModelError),
    /// The energy T + U is not finite.
    NonFiniteEnergy,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Model(ModelError::SingularMassMatrix) => {
                f.write_str("the mass matrix m(q) is singular or not positive definite")
            }
            Fault::Model(e) => write!(f, "the model refused the state: {e}"),
            Fault::SingularReducedMass => f.write_str(
                "the mass matrix of the free coordinates m_FF(q) is singular or not positive definite",
            ),
            Fault::NonFiniteTorque(u) => write!(f, "the input torque u = {u:?} is not finite"),
            Fault::Energy(e) => write!(f, "the energy could not be evaluated: {e}"),
            Fault::NonFiniteEnergy => f.write_str("the energy T + U is not finite"),
        }
    }
}

/// The robot's ODE system: model, parameters, input and locked coordinates.
pub struct RobotSystem<'a> {
    model: &'a dyn DynModel,
    params: &'a [f64],
    /// The model prepared at `params` (its coefficients computed once): ẋ of every stage
    /// when nothing is locked. `None` when `params` has the wrong length (the model's
    /// own call then names it).
    prepared: Option<Box<dyn PreparedModel + 'a>>,
    input: &'a dyn Input,
    free: Vec<usize>,
    nq: usize,
    nk: usize,
    u: Vec<f64>,
    /// The current fixed step (t0, h) of rk4 ([`OdeSystem::begin_step`]).
    step: Option<(f64, f64)>,
}

impl<'a> RobotSystem<'a> {
    /// The system for `model` with parameters `params`, torques from `input` and
    /// the quasi-velocities with indices `locked` held at zero.
    pub fn new(
        model: &'a dyn DynModel,
        params: &'a [f64],
        input: &'a dyn Input,
        locked: &[usize],
    ) -> Self {
        let (nq, nk, nu, _) = model.info().sizes();
        RobotSystem {
            model,
            params,
            prepared: model.prepare(params).ok(),
            input,
            free: (0..nk).filter(|i| !locked.contains(i)).collect(),
            nq,
            nk,
            u: vec![0.0; nu],
            step: None,
        }
    }

    /// Number of coordinates NQ (the first NQ entries of the state).
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// The torques the input gives at (t, X); checked to be finite.
    pub fn torque(&mut self, t: f64, y: &[f64]) -> Result<&[f64], Fault> {
        let (q, qr_dot) = y.split_at(self.nq);
        match self.step {
            Some(step) => self.input.torque_in_step(t, step, q, qr_dot, &mut self.u),
            None => self.input.torque(t, q, qr_dot, &mut self.u),
        }
        if !self.u.iter().all(|v| v.is_finite()) {
            return Err(Fault::NonFiniteTorque(self.u.clone()));
        }
        Ok(&self.u)
    }
}

impl OdeSystem for RobotSystem<'_> {
    type Error = Fault;

    fn dim(&self) -> usize {
        self.nq + self.nk
    }

    fn begin_step(&mut self, t: f64, h: f64) {
        self.step = Some((t, h));
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Fault> {
        let (nq, nk) = (self.nq, self.nk);
        self.torque(t, y)?;
        let (q, qr_dot) = y.split_at(nq);
        if self.free.len() == nk {
            return match &self.prepared {
                Some(prepared) => prepared.state_derivative_into(q, qr_dot, &self.u, dydt),
                None => self
                    .model
                    .state_derivative_into(q, qr_dot, &self.u, self.params, dydt),
            }
            .map_err(Fault::Model);
        }
        let terms = self
            .model
            .terms(q, qr_dot, self.params)
            .map_err(Fault::Model)?;
        let rhs = &terms.f + &terms.se * DVector::from_column_slice(&self.u);
        let m_ff = terms.m.select_rows(&self.free).select_columns(&self.free);
        let rhs_f = rhs.select_rows(&self.free);
        let x = solve_spd(m_ff, rhs_f).ok_or(Fault::SingularReducedMass)?;
        let mut qr_ddot = DVector::zeros(nk);
        for (&i, v) in self.free.iter().zip(x.iter()) {
            qr_ddot[i] = *v;
        }
        let q_dot = &terms.st * DVector::from_column_slice(qr_dot);
        dydt[..nq].copy_from_slice(q_dot.as_slice());
        dydt[nq..].copy_from_slice(qr_ddot.as_slice());
        Ok(())
    }

    /// ∂ẋ/∂x for the implicit method. With no coordinate locked: the model's
    /// A + B·∂u/∂x ([`DynModel::linearize`]: exact for a generated model, central
    /// differences for printed equations), the torque's ∂u/∂x by forward differences
    /// of the input (zero for constant torques). With locked coordinates (the reduced
    /// solve m_FF): forward differences of the right-hand side.
    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        dydt: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), Fault> {
        let nq = self.nq;
        if self.free.len() == self.nk {
            let u0 = self.torque(t, y)?.to_vec();
            let (q, qr_dot) = y.split_at(nq);
            let lin = self
                .model
                .linearize(q, qr_dot, &u0, self.params)
                .map_err(Fault::Model)?;
            jac.copy_from(&lin.a);
            if !u0.is_empty() {
                let mut yp = y.to_vec();
                let mut du_dx = DMatrix::zeros(u0.len(), y.len());
                for j in 0..y.len() {
                    let delta = (f64::EPSILON * y[j].abs().max(1e-5)).sqrt();
                    yp[j] = y[j] + delta;
                    let delta = yp[j] - y[j];
                    let u = self.torque(t, &yp)?;
                    for (i, (ui, u0i)) in u.iter().zip(&u0).enumerate() {
                        du_dx[(i, j)] = (ui - u0i) / delta;
                    }
                    yp[j] = y[j];
                }
                jac.gemm(1.0, &lin.b, &du_dx, 1.0);
            }
            self.torque(t, y)?;
            return Ok(());
        }
        fd_jacobian(self, t, y, dydt, jac)
    }
}

/// Solves m·x = b for a symmetric positive-definite m (Cholesky), or None when
/// m is not positive definite or the solution is not finite.
fn solve_spd(m: DMatrix<f64>, b: DVector<f64>) -> Option<DVector<f64>> {
    let x = m.cholesky()?.solve(&b);
    x.iter().all(|v| v.is_finite()).then_some(x)
}
