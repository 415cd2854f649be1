//! Numerical integration of an ODE system ẏ = g(t, y), independent of the robot.
//!
//! Three integrators, all writing output on an exact grid t_k = t0 + k·dt
//! (t_k is computed from k, never accumulated, so row k is at the same time
//! on every run and for every method):
//!
//! - [`rk4`]: classical fixed-step Runge–Kutta of order 4, step = dt (the
//!   paper's "L-K" method, Section 4);
//! - [`dopri5`]: adaptive Dormand–Prince 5(4) with Hairer's step-size control
//!   and his 4th-order dense output, used to sample the grid;
//! - [`sdirk4`]: adaptive, L-stable, singly diagonally implicit Runge–Kutta of
//!   order 4 (Hairer & Wanner's SDIRK4) with Newton iterations on the Jacobian
//!   [`OdeSystem::jacobian`], for stiff systems (stiff springs on light bodies),
//!   where the explicit methods' step is bounded by stability, not accuracy.
//!
//! All stop at the first fault: the right-hand side refusing a state (for a
//! robot: m(q) singular, a non-finite torque), or a state or derivative that is
//! not finite. The fault carries the time and the state where it happened.
//!
//! Written here rather than taken from a crate (see the README section): the
//! crate that fits best, `ode_solvers` 0.6, has a right-hand side that cannot
//! report an error, places dense output at accumulated times (`x += dx`) rather
//! than exactly at t0 + k·dt, and depends on another major version of
//! nalgebra than this workspace. `diffsol` 0.19 was evaluated for the stiff
//! method and did not fit either (README, "Stiff models"): its right-hand side
//! cannot report an error, its mass matrix may depend on t but not on the
//! state (m(q) must be solved inside the right-hand side anyway), and it
//! always builds `faer` with `rayon` and `gemm`.

pub mod dopri5;
pub mod rk4;
pub mod sdirk4;

use nalgebra::DMatrix;
use std::fmt;

/// A system of ODEs ẏ = g(t, y) of fixed dimension.
pub trait OdeSystem {
    /// Why the right-hand side could not be evaluated.
    type Error;
    /// The dimension of y.
    fn dim(&self) -> usize;
    /// Called by the fixed-step [`rk4`] before the stages of each step [t, t + h], so a
    /// system whose inputs are held over a step (a zero-order hold) can evaluate them on
    /// the step's side of a knot. The default does nothing; the adaptive methods do not
    /// call it.
    fn begin_step(&mut self, t: f64, h: f64) {
        let _ = (t, h);
    }
    /// Writes g(t, y) into `dydt` (same length as `y`).
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error>;
    /// Writes the Jacobian ∂g/∂y at (t, y) into `jac` (dim × dim), given
    /// `dydt` = g(t, y). Used by the implicit method only. The default is
    /// forward differences of [`rhs`](Self::rhs) ([`fd_jacobian`]); a system
    /// with an exact or cheaper Jacobian overrides it.
    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        dydt: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), Self::Error> {
        fd_jacobian(self, t, y, dydt, jac)
    }
}

/// Forward-difference Jacobian of `sys.rhs` at (t, y), one evaluation per
/// column, with the step δ_j = sqrt(ε · max(1e-5, |y_j|)) of Hairer's RADAU5.
pub fn fd_jacobian<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    dydt: &[f64],
    jac: &mut DMatrix<f64>,
) -> Result<(), S::Error> {
    let n = y.len();
    let mut yp = y.to_vec();
    let mut fp = vec![0.0; n];
    for j in 0..n {
        let delta = (f64::EPSILON * y[j].abs().max(1e-5)).sqrt();
        yp[j] = y[j] + delta;
        // The step actually taken, after rounding of y_j + δ.
        let delta = yp[j] - y[j];
        sys.rhs(t, &yp, &mut fp)?;
        for i in 0..n {
            jac[(i, j)] = (fp[i] - dydt[i]) / delta;
        }
        yp[j] = y[j];
    }
    Ok(())
}

/// An [`OdeSystem`] made from a closure; handy for tests and small problems.
pub struct FnSystem<F> {
    dim: usize,
    f: F,
}

impl<F, E> FnSystem<F>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
{
    /// A system of dimension `dim` with right-hand side `f`.
    pub fn new(dim: usize, f: F) -> Self {
        FnSystem { dim, f }
    }
}

impl<F, E> OdeSystem for FnSystem<F>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
{
    type Error = E;
    fn dim(&self) -> usize {
        self.dim
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), E> {
        (self.f)(t, y, dydt)
    }
}

/// The output times t_k = t0 + k·dt, k = 0, 1, …, n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Start time t0.
    pub t0: f64,
    /// Output interval dt (the step size for RK4), > 0.
    pub dt: f64,
    /// Index of the last row: the grid has n + 1 times.
    pub n: usize,
}

impl Grid {
    /// The grid from t0 to the last multiple of dt not beyond t_end
    /// (t_end itself when it is a multiple, within 1e-9·dt of round-off).
    pub fn until(t0: f64, dt: f64, t_end: f64) -> Grid {
        let steps = (t_end - t0) / dt;
        let n = if steps <= 0.0 {
            0
        } else {
            (steps + 1e-9).floor() as usize
        };
        Grid { t0, dt, n }
    }

    /// The time of row k: t0 + k·dt, computed from k (no accumulated round-off).
    pub fn time(&self, k: usize) -> f64 {
        self.t0 + k as f64 * self.dt
    }

    /// The last time, t_n.
    pub fn end(&self) -> f64 {
        self.time(self.n)
    }
}

/// Tolerances and limits of the adaptive integrators ([`dopri5`], [`sdirk4`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance, > 0.
    pub rtol: f64,
    /// Absolute tolerance, > 0.
    pub atol: f64,
    /// Largest step size, in s (default: the whole span, as in DOPRI5; the
    /// grid is sampled by dense output, so steps may span several rows).
    pub h_max: Option<f64>,
    /// Largest number of steps (accepted + rejected) before giving up.
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-9,
            atol: 1e-9,
            h_max: None,
            max_steps: 10_000_000,
        }
    }
}

/// Why an integration stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum StopCause<E> {
    /// The right-hand side refused the state.
    Rhs(E),
    /// The observer (the caller's per-row hook) refused the state.
    Observer(E),
    /// The state y has a NaN or infinite entry.
    NonFiniteState,
    /// The derivative ẏ has a NaN or infinite entry.
    NonFiniteDerivative,
    /// The adaptive step size fell below what f64 can resolve at this time.
    StepSizeTooSmall {
        /// The step size that was too small, in s.
        h: f64,
    },
    /// The implicit method's Newton iteration did not converge even at the
    /// smallest step size it may take.
    NewtonFailed {
        /// The step size of the last attempt, in s.
        h: f64,
    },
    /// More steps than allowed were needed.
    TooManySteps {
        /// The limit that was reached.
        limit: usize,
    },
}

impl<E: fmt::Display> fmt::Display for StopCause<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopCause::Rhs(e) | StopCause::Observer(e) => write!(f, "{e}"),
            StopCause::NonFiniteState => f.write_str("the state is not finite (NaN or infinite)"),
            StopCause::NonFiniteDerivative => {
                f.write_str("the state derivative is not finite (NaN or infinite)")
            }
            StopCause::StepSizeTooSmall { h } => write!(
                f,
                "the adaptive step size fell to {h:e} s, too small to make progress (stiff or singular dynamics?)"
            ),
            StopCause::NewtonFailed { h } => write!(
                f,
                "the implicit method's Newton iteration did not converge even at step size {h:e} s (the Jacobian or the dynamics may be singular here)"
            ),
            StopCause::TooManySteps { limit } => {
                write!(f, "more than {limit} steps were needed (loosen --rtol/--atol?)")
            }
        }
    }
}

/// An integration that stopped early: when, in which state, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegrationError<E> {
    /// The time of the faulty state, in s.
    pub t: f64,
    /// The faulty state (or the last good state, for a step-size fault).
    pub state: Vec<f64>,
    /// The cause.
    pub cause: StopCause<E>,
}

/// Statistics of a finished integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Evaluations of the right-hand side.
    pub evaluations: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (adaptive methods only).
    pub rejected: usize,
    /// Jacobian evaluations (implicit method only; the evaluations of the
    /// right-hand side a finite-difference Jacobian makes are not counted in
    /// `evaluations`).
    pub jacobians: usize,
    /// LU factorisations of the Newton matrix I − hγJ (implicit method only).
    pub factorizations: usize,
}

/// Hands row `k` at time `t` to the observer, after checking that the state is finite.
pub(crate) fn emit_row<E, O>(
    observe: &mut O,
    k: usize,
    t: f64,
    y: &[f64],
) -> Result<(), IntegrationError<E>>
where
    O: FnMut(usize, f64, &[f64]) -> Result<(), E>,
{
    if !all_finite(y) {
        return Err(IntegrationError {
            t,
            state: y.to_vec(),
            cause: StopCause::NonFiniteState,
        });
    }
    observe(k, t, y).map_err(|e| IntegrationError {
        t,
        state: y.to_vec(),
        cause: StopCause::Observer(e),
    })
}

pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Evaluates the right-hand side and checks the result; a fault names (t, y).
pub(crate) fn eval<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    dydt: &mut [f64],
    stats: &mut Stats,
) -> Result<(), IntegrationError<S::Error>> {
    stats.evaluations += 1;
    let fault = |cause| IntegrationError {
        t,
        state: y.to_vec(),
        cause,
    };
    if !all_finite(y) {
        return Err(fault(StopCause::NonFiniteState));
    }
    sys.rhs(t, y, dydt).map_err(|e| fault(StopCause::Rhs(e)))?;
    if !all_finite(dydt) {
        return Err(fault(StopCause::NonFiniteDerivative));
    }
    Ok(())
}

/// Hairer's initial step-size guess (HINIT of DOPRI5) for a method of the given order.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    h_max: f64,
    tol: Tolerances,
    order: i32,
    stats: &mut Stats,
) -> Result<f64, IntegrationError<S::Error>> {
    let n = y.len();
    let sk: Vec<f64> = y.iter().map(|v| tol.atol + tol.rtol * v.abs()).collect();
    let (dnf, dny) = (rms_norm(f0, &sk), rms_norm(y, &sk));
    let mut h = if dnf <= 1e-5 || dny <= 1e-5 {
        1e-6
    } else {
        0.01 * dny / dnf
    };
    h = h.min(h_max);
    let y1: Vec<f64> = y.iter().zip(f0).map(|(a, b)| a + h * b).collect();
    let mut f1 = vec![0.0; n];
    eval(sys, t + h, &y1, &mut f1, stats)?;
    let diff: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| a - b).collect();
    let der2 = rms_norm(&diff, &sk) / h;
    let der12 = der2.abs().max(dnf);
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / f64::from(order + 1))
    };
    Ok((100.0 * h).min(h1).min(h_max))
}

/// Scaled RMS norm sqrt(1/n·Σ(v_i/sk_i)²).
pub(crate) fn rms_norm(v: &[f64], sk: &[f64]) -> f64 {
    let s: f64 = v.iter().zip(sk).map(|(a, s)| (a / s) * (a / s)).sum();
    (s / v.len() as f64).sqrt()
}

/// The error norm of the adaptive methods (HW I §II.4, (4.10)–(4.11)):
/// sqrt(1/n·Σ(err_i/sk_i)²), sk_i = atol + rtol·max(|y_i|, |y_new,i|).
pub(crate) fn error_norm(err: &[f64], y: &[f64], y_new: &[f64], tol: Tolerances) -> f64 {
    let mut s = 0.0;
    for ((e, a), b) in err.iter().zip(y).zip(y_new) {
        let sk = tol.atol + tol.rtol * a.abs().max(b.abs());
        s += (e / sk) * (e / sk);
    }
    (s / err.len() as f64).sqrt()
}

/// Checks the arguments of an adaptive method (`name` is dopri5 or sdirk4).
pub(crate) fn check_adaptive(name: &str, dim: usize, y0: &[f64], tol: Tolerances) {
    assert_eq!(y0.len(), dim, "{name}: y0 has the wrong dimension");
    assert!(
        tol.rtol > 0.0 && tol.atol > 0.0,
        "{name}: tolerances must be positive"
    );
}

/// The largest step of an adaptive run: `tol.h_max`, at most the whole span.
pub(crate) fn max_step(tol: Tolerances, grid: Grid) -> f64 {
    tol.h_max.unwrap_or(f64::INFINITY).min(grid.end() - grid.t0)
}

/// The smallest step size f64 resolves at time t.
pub(crate) fn min_step(t: f64) -> f64 {
    16.0 * f64::EPSILON * t.abs().max(1.0)
}

/// Before a step of size h from (t, y): the step budget is not used up and h
/// is above [`min_step`]; otherwise the fault, with the last good state.
pub(crate) fn check_step<E>(
    stats: &Stats,
    tol: Tolerances,
    t: f64,
    y: &[f64],
    h: f64,
) -> Result<(), IntegrationError<E>> {
    let cause = if stats.accepted + stats.rejected >= tol.max_steps {
        StopCause::TooManySteps {
            limit: tol.max_steps,
        }
    } else if h.abs() <= min_step(t) {
        StopCause::StepSizeTooSmall { h }
    } else {
        return Ok(());
    };
    Err(IntegrationError {
        t,
        state: y.to_vec(),
        cause,
    })
}

/// The step from t of size h, shortened to land exactly on `t_end` (within
/// round-off, by stretching the last step a little rather than leaving a
/// sliver): (h, t + h), or (t_end − t, t_end) for the last step.
pub(crate) fn clip_to_end(t: f64, h: f64, t_end: f64) -> (f64, f64) {
    if t + 1.01 * h >= t_end {
        (t_end - t, t_end)
    } else {
        (h, t + h)
    }
}

/// The next step size after an accepted step: `h_new`, but no larger than
/// h right after a rejection (HW I §II.4); remembers rejections for that.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct AfterRejection {
    last_rejected: bool,
}

impl AfterRejection {
    /// The step of size h was accepted; h_new is the controller's proposal.
    pub(crate) fn accepted(&mut self, h: f64, h_new: f64) -> f64 {
        let h_new = if self.last_rejected {
            h_new.min(h)
        } else {
            h_new
        };
        self.last_rejected = false;
        h_new
    }

    /// The step was rejected.
    pub(crate) fn rejected(&mut self) {
        self.last_rejected = true;
    }
}

/// Hands every grid row k ≥ `next_row` with t_k ≤ `t_new` to the observer at
/// the end of an accepted step to `t_new` (solution `y_new`): a row at
/// `t_new` itself gets `y_new`, the others `interpolate(t_k, out)`.
/// Advances `next_row` past the rows handed out.
pub(crate) fn emit_rows<E, O, I>(
    grid: Grid,
    next_row: &mut usize,
    t_new: f64,
    y_new: &[f64],
    out: &mut [f64],
    observe: &mut O,
    mut interpolate: I,
) -> Result<(), IntegrationError<E>>
where
    O: FnMut(usize, f64, &[f64]) -> Result<(), E>,
    I: FnMut(f64, &mut [f64]),
{
    while *next_row <= grid.n && grid.time(*next_row) <= t_new {
        let tk = grid.time(*next_row);
        if tk == t_new {
            emit_row(observe, *next_row, tk, y_new)?;
        } else {
            interpolate(tk, out);
            emit_row(observe, *next_row, tk, out)?;
        }
        *next_row += 1;
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod test_systems {
    //! ODEs with known solutions.
    use super::{FnSystem, OdeSystem};

    /// ẍ = −ω² x as [x, v]; solution x = cos ωt, v = −ω sin ωt from [1, 0].
    pub fn oscillator(omega: f64) -> impl OdeSystem<Error = String> {
        FnSystem::new(2, move |_t, y: &[f64], d: &mut [f64]| {
            d[0] = y[1];
            d[1] = -omega * omega * y[0];
            Ok(())
        })
    }

    /// ẏ = −λ y; solution y0·e^(−λt).
    pub fn decay(lambda: f64) -> impl OdeSystem<Error = String> {
        FnSystem::new(1, move |_t, y: &[f64], d: &mut [f64]| {
            d[0] = -lambda * y[0];
            Ok(())
        })
    }

    /// ẏ = cos t (non-autonomous); solution sin t from 0.
    pub fn forced() -> impl OdeSystem<Error = String> {
        FnSystem::new(1, |t, _y: &[f64], d: &mut [f64]| {
            d[0] = t.cos();
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_times_are_exact_multiples() {
        let g = Grid::until(0.0, 1e-3, 10.0);
        assert_eq!(g.n, 10_000);
        assert_eq!(g.time(0), 0.0);
        assert_eq!(g.time(1234), 1234.0 * 1e-3);
        assert_eq!(g.end(), 10_000.0 * 1e-3);
    }

    #[test]
    fn last_step_is_stretched_or_shortened_to_the_end() {
        assert_eq!(clip_to_end(0.0, 0.5, 2.0), (0.5, 0.5));
        // Within 1 % of the end: stretched rather than leaving a sliver.
        assert_eq!(clip_to_end(1.0, 0.995, 2.0), (1.0, 2.0));
        assert_eq!(clip_to_end(1.5, 3.0, 2.0), (0.5, 2.0));
    }

    #[test]
    fn step_guards_name_the_cause_and_keep_the_state() {
        let tol = Tolerances {
            max_steps: 3,
            ..Tolerances::default()
        };
        let ok = Stats::default();
        assert!(check_step::<()>(&ok, tol, 1.0, &[2.0], 1e-3).is_ok());
        let tiny = check_step::<()>(&ok, tol, 1.0, &[2.0], 1e-16).unwrap_err();
        assert_eq!(tiny.cause, StopCause::StepSizeTooSmall { h: 1e-16 });
        assert_eq!((tiny.t, tiny.state), (1.0, vec![2.0]));
        let spent = Stats {
            accepted: 2,
            rejected: 1,
            ..Stats::default()
        };
        let err = check_step::<()>(&spent, tol, 1.0, &[2.0], 1e-16).unwrap_err();
        assert_eq!(err.cause, StopCause::TooManySteps { limit: 3 });
    }

    #[test]
    fn no_step_grows_right_after_a_rejection() {
        let mut memory = AfterRejection::default();
        assert_eq!(memory.accepted(1.0, 2.0), 2.0);
        memory.rejected();
        assert_eq!(memory.accepted(1.0, 2.0), 1.0);
        assert_eq!(memory.accepted(1.0, 2.0), 2.0);
    }

    #[test]
    fn rows_inside_a_step_are_interpolated_and_its_end_is_exact() {
        let grid = Grid::until(0.0, 0.25, 1.0);
        let mut next_row = 1;
        let mut rows = Vec::new();
        let mut observe = |k: usize, t: f64, y: &[f64]| {
            rows.push((k, t, y[0]));
            Ok::<(), ()>(())
        };
        let mut out = [0.0];
        let interpolate = |t: f64, out: &mut [f64]| out[0] = -t;
        emit_rows(
            grid,
            &mut next_row,
            0.5,
            &[9.0],
            &mut out,
            &mut observe,
            interpolate,
        )
        .unwrap();
        assert_eq!(next_row, 3);
        assert_eq!(rows, [(1, 0.25, -0.25), (2, 0.5, 9.0)]);
    }

    #[test]
    fn grid_stops_at_last_multiple_not_beyond_end() {
        assert_eq!(Grid::until(0.0, 0.3, 1.0).n, 3);
        assert_eq!(Grid::until(0.0, 0.1, 0.3).n, 3); // 0.3 / 0.1 = 2.9999999999999996
        assert_eq!(Grid::until(0.0, 1.0, 0.0).n, 0);
    }
}
