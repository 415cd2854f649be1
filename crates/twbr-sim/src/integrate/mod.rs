//! Numerical integration of an ODE system ẏ = g(t, y), independent of the robot.
//!
//! Two integrators, both writing output on an exact grid t_k = t0 + k·dt
//! (t_k is computed from k, never accumulated, so row k is at the same time
//! on every run and for both methods):
//!
//! - [`rk4`]: classical fixed-step Runge–Kutta of order 4, step = dt (the
//!   paper's "L-K" method, Section 4);
//! - [`dopri5`]: adaptive Dormand–Prince 5(4) with Hairer's step-size control
//!   and his 4th-order dense output, used to sample the grid.
//!
//! Both stop at the first fault: the right-hand side refusing a state (for a
//! robot: m(q) singular, a non-finite torque), or a state or derivative that is
//! not finite. The fault carries the time and the state where it happened.
//!
//! Written here rather than taken from a crate (see the README section): the
//! crate that fits best, `ode_solvers` 0.6, has a right-hand side that cannot
//! report an error, places dense output at accumulated times (`x += dx`) rather
//! than exactly at t0 + k·dt, and depends on another major version of
//! nalgebra than this workspace.

pub mod dopri5;
pub mod rk4;

use std::fmt;

/// A system of ODEs ẏ = g(t, y) of fixed dimension.
pub trait OdeSystem {
    /// Why the right-hand side could not be evaluated.
    type Error;
    /// The dimension of y.
    fn dim(&self) -> usize;
    /// Writes g(t, y) into `dydt` (same length as `y`).
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error>;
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
    fn grid_stops_at_last_multiple_not_beyond_end() {
        assert_eq!(Grid::until(0.0, 0.3, 1.0).n, 3);
        assert_eq!(Grid::until(0.0, 0.1, 0.3).n, 3); // 0.3 / 0.1 = 2.9999999999999996
        assert_eq!(Grid::until(0.0, 1.0, 0.0).n, 0);
    }
}
