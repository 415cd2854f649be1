//! The stage equations of one SDIRK4 step attempt, solved by simplified
//! Newton iterations, and the Newton matrix I − h·γ·J they share.

use super::{A, B, B_HAT, C, GAMMA, NEWTON_MAX, STAGES, THETA_REUSE};
use crate::integrate::{
    all_finite, error_norm, eval, rms_norm, IntegrationError, OdeSystem, Stats, StopCause,
    Tolerances,
};
use nalgebra::{DMatrix, DVector, Dyn, LU};

/// Why a step attempt could not finish its stages.
pub(super) enum Attempt<E> {
    /// Newton did not converge (or the Newton matrix was singular): retry.
    Diverged,
    /// A fault that ends the run.
    Fault(IntegrationError<E>),
}

/// The Newton matrix I − h·γ·J: the Jacobian J, whether it is to be
/// renewed or was evaluated at the current point, and its LU for step size
/// `h_lu` (`None` when singular).
pub(super) struct NewtonMatrix {
    jac: DMatrix<f64>,
    need_jac: bool,
    /// J was evaluated at the current (t, y).
    jac_fresh: bool,
    lu: Option<LU<f64, Dyn, Dyn>>,
    h_lu: f64,
}

impl NewtonMatrix {
    pub(super) fn new(n: usize) -> NewtonMatrix {
        NewtonMatrix {
            jac: DMatrix::zeros(n, n),
            need_jac: true,
            jac_fresh: false,
            lu: None,
            h_lu: f64::NAN,
        }
    }

    /// Before a step of size h from (t, y): J renewed if asked for (`g0`
    /// re-evaluated for it), and I − h·γ·J factorised if J or h changed.
    pub(super) fn prepare<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        g0: &mut [f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<(), IntegrationError<S::Error>> {
        if self.need_jac {
            self.renew_jacobian(sys, t, y, g0, stats)?;
        }
        if self.lu.is_none() || h != self.h_lu {
            let n = y.len();
            let newton = DMatrix::identity(n, n) - (h * GAMMA) * &self.jac;
            let f = newton.lu();
            stats.factorizations += 1;
            self.lu = f.is_invertible().then_some(f);
            self.h_lu = h;
        }
        Ok(())
    }

    /// J at (t, y), after `g0` = g(t, y).
    fn renew_jacobian<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        g0: &mut [f64],
        stats: &mut Stats,
    ) -> Result<(), IntegrationError<S::Error>> {
        let fault = |cause| IntegrationError {
            t,
            state: y.to_vec(),
            cause,
        };
        // The exact g(t, y), not the Newton-derived k_5: a finite-difference
        // Jacobian differences against it.
        eval(sys, t, y, g0, stats)?;
        sys.jacobian(t, y, g0, &mut self.jac)
            .map_err(|e| fault(StopCause::Rhs(e)))?;
        stats.jacobians += 1;
        if !self.jac.iter().all(|v| v.is_finite()) {
            return Err(fault(StopCause::NonFiniteDerivative));
        }
        self.need_jac = false;
        self.jac_fresh = true;
        self.lu = None;
        Ok(())
    }

    /// The LU of I − h·γ·J, `None` when singular.
    pub(super) fn lu(&self) -> Option<&LU<f64, Dyn, Dyn>> {
        self.lu.as_ref()
    }

    /// After Newton failed: asks for J at the current point unless it is
    /// from there already; false when it was (then only a smaller h helps).
    pub(super) fn renew_after_failure(&mut self) -> bool {
        if self.jac_fresh {
            return false;
        }
        self.need_jac = true;
        true
    }

    /// After an accepted step: J is no longer fresh, and is kept for the next
    /// step only if every stage contracted fast (θ ≤ [`THETA_REUSE`]).
    pub(super) fn moved_on(&mut self, theta_max: f64) {
        self.jac_fresh = false;
        self.need_jac = theta_max > THETA_REUSE;
    }
}

/// How fast Newton contracted over an attempt's stages.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Contraction {
    /// The largest contraction rate θ of any iteration.
    pub(super) theta_max: f64,
    /// The most iterations any stage needed.
    pub(super) iters_max: usize,
}

/// The stage buffers of one step attempt.
pub(super) struct Stages {
    /// k_1…k_5.
    k: Vec<Vec<f64>>,
    /// Z_i, the current stage's Newton iterate.
    z: Vec<f64>,
    /// h·Σ_{j<i} a_ij·k_j of the current stage.
    explicit: Vec<f64>,
    y_stage: Vec<f64>,
    g_stage: Vec<f64>,
    /// The Newton correction ΔZ.
    dz: DVector<f64>,
    /// The weights sk_i = atol + rtol·|y_i| of the Newton norm.
    sk: Vec<f64>,
    /// The error estimate, filtered through the Newton matrix.
    err: DVector<f64>,
    /// η of the last converged stage, the start of the next stage's.
    eta_carry: f64,
}

impl Stages {
    pub(super) fn new(n: usize) -> Stages {
        Stages {
            k: vec![vec![0.0; n]; STAGES],
            z: vec![0.0; n],
            explicit: vec![0.0; n],
            y_stage: vec![0.0; n],
            g_stage: vec![0.0; n],
            dz: DVector::zeros(n),
            sk: vec![0.0; n],
            err: DVector::zeros(n),
            eta_carry: 1.0,
        }
    }

    /// Solves the five stages of `step` from y (g0 = g(t, y)); k_1…k_5 and
    /// Z_5 on success.
    pub(super) fn solve<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        step: &NewtonStep<'_>,
        y: &[f64],
        g0: &[f64],
        tol: Tolerances,
        stats: &mut Stats,
    ) -> Result<Contraction, Attempt<S::Error>> {
        for (s, v) in self.sk.iter_mut().zip(y) {
            *s = tol.atol + tol.rtol * v.abs();
        }
        let h = step.h;
        let mut contraction = Contraction::default();
        for (i, c) in C.iter().enumerate() {
            self.predict(i, h, g0);
            let ti = step.t + c * h;
            self.eta_carry = self.newton(sys, step, ti, y, &mut contraction, stats)?;
            // k_i from the converged Z_i (no extra evaluation; exact for the
            // stiff components, HW II §IV.8).
            for m in 0..y.len() {
                self.k[i][m] = (self.z[m] - self.explicit[m]) / (h * GAMMA);
            }
        }
        Ok(contraction)
    }

    /// Z_5 of the converged stages: y_{n+1} − y_n (stiffly accurate).
    pub(super) fn increment(&self) -> &[f64] {
        &self.z
    }

    /// k_5 = g(t + h, y_{n+1}) of the converged stages.
    pub(super) fn last_derivative(&self) -> &[f64] {
        &self.k[STAGES - 1]
    }

    /// After a failed attempt: the next stage's Newton starts from η = 1.
    pub(super) fn forget_contraction(&mut self) {
        self.eta_carry = 1.0;
    }

    /// h·Σ_{j<i} a_ij·k_j of stage i, and the predictor Z_i⁰ = that + h·γ·k_{i−1}
    /// (k_0 = g0).
    fn predict(&mut self, i: usize, h: f64, g0: &[f64]) {
        for m in 0..self.z.len() {
            let mut s = 0.0;
            for (j, kj) in self.k.iter().enumerate().take(i) {
                s += A[i][j] * kj[m];
            }
            self.explicit[m] = h * s;
            let prev = if i == 0 { g0[m] } else { self.k[i - 1][m] };
            self.z[m] = self.explicit[m] + h * GAMMA * prev;
        }
    }

    /// The simplified Newton iterations of one stage, from the predictor in
    /// `z`: stops when η·‖ΔZ‖ ≤ κ (HW II (8.10)), fails when θ ≥ 0.99 or κ
    /// cannot be met within [`NEWTON_MAX`] iterations (HW II (8.11)).
    /// Returns the stage's last η.
    fn newton<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        step: &NewtonStep<'_>,
        ti: f64,
        y: &[f64],
        contraction: &mut Contraction,
        stats: &mut Stats,
    ) -> Result<f64, Attempt<S::Error>> {
        let mut eta = self.eta_carry.max(f64::EPSILON).powf(0.8);
        let mut norm_old = f64::NAN;
        for it in 0..NEWTON_MAX {
            let dnorm = self.correction(sys, step, ti, y, stats)?;
            if it > 0 {
                let theta = dnorm / norm_old;
                contraction.theta_max = contraction.theta_max.max(theta);
                if theta >= 0.99 {
                    return Err(Attempt::Diverged);
                }
                // Would the remaining iterations reach κ? (HW II (8.11))
                let left = (NEWTON_MAX - 1 - it) as i32;
                if theta.powi(left) / (1.0 - theta) * dnorm > step.kappa {
                    return Err(Attempt::Diverged);
                }
                eta = theta / (1.0 - theta);
            }
            for (z, dz) in self.z.iter_mut().zip(self.dz.iter()) {
                *z += dz;
            }
            contraction.iters_max = contraction.iters_max.max(it + 1);
            if eta * dnorm <= step.kappa || dnorm == 0.0 {
                return Ok(eta);
            }
            norm_old = dnorm;
        }
        Err(Attempt::Diverged)
    }

    /// One Newton correction ΔZ = (I − h·γ·J)⁻¹·(explicit + h·γ·g(t_i, y + Z) − Z)
    /// and its norm; a non-finite iterate, derivative or correction diverges.
    fn correction<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        step: &NewtonStep<'_>,
        ti: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<f64, Attempt<S::Error>> {
        let h = step.h;
        for ((ys, y), z) in self.y_stage.iter_mut().zip(y).zip(&self.z) {
            *ys = y + z;
        }
        if !all_finite(&self.y_stage) {
            return Err(Attempt::Diverged);
        }
        match eval(sys, ti, &self.y_stage, &mut self.g_stage, stats) {
            Ok(()) => {}
            Err(e) if matches!(e.cause, StopCause::Rhs(_)) => return Err(Attempt::Fault(e)),
            // A non-finite derivative at a Newton iterate: diverged.
            Err(_) => return Err(Attempt::Diverged),
        }
        for m in 0..y.len() {
            self.dz[m] = self.explicit[m] + h * GAMMA * self.g_stage[m] - self.z[m];
        }
        if !step.lu.solve_mut(&mut self.dz) {
            return Err(Attempt::Diverged);
        }
        let dnorm = rms_norm(self.dz.as_slice(), &self.sk);
        if !dnorm.is_finite() {
            return Err(Attempt::Diverged);
        }
        Ok(dnorm)
    }

    /// The error norm of the step from y to y_new: err = (I − h·γ·J)⁻¹ ·
    /// h·Σ_j (b_j − b̂_j)·k_j (filtered as in RADAU5, HW II (8.19)); NaN
    /// when the Newton matrix is singular.
    pub(super) fn error_norm(
        &mut self,
        lu: Option<&LU<f64, Dyn, Dyn>>,
        h: f64,
        y: &[f64],
        y_new: &[f64],
        tol: Tolerances,
    ) -> f64 {
        for (m, e) in self.err.iter_mut().enumerate() {
            *e = h
                * (0..STAGES)
                    .map(|j| (B[j] - B_HAT[j]) * self.k[j][m])
                    .sum::<f64>();
        }
        let filtered = lu.is_some_and(|lu| lu.solve_mut(&mut self.err));
        if filtered {
            error_norm(self.err.as_slice(), y, y_new, tol)
        } else {
            f64::NAN
        }
    }
}

/// What the Newton iterations of a step attempt need: the factorised
/// Newton matrix I − h·γ·J, the step's start t and size h, and κ.
pub(super) struct NewtonStep<'a> {
    pub(super) lu: &'a LU<f64, Dyn, Dyn>,
    pub(super) t: f64,
    pub(super) h: f64,
    pub(super) kappa: f64,
}
