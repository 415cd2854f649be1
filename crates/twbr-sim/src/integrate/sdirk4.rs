//! Adaptive, L-stable SDIRK of order 4 for stiff systems, with output on an
//! exact grid.
//!
//! The method is SDIRK4 of Hairer & Wanner, *Solving Ordinary Differential
//! Equations II* (2nd ed., §IV.6, Table 6.5, eq. (6.16)): five stages, all with
//! the same diagonal γ = 1/4, stiffly accurate (y_{n+1} is the last stage, so
//! the method is L-stable), with an embedded solution of order 3 for the error
//! estimate. Stage i solves the implicit equation
//!
//! ```text
//! Z_i = h·Σ_{j<i} a_ij·k_j + h·γ·g(t + c_i·h, y_n + Z_i),   k_j = g(t + c_j·h, y_n + Z_j)
//! ```
//!
//! by simplified Newton iterations with the matrix I − h·γ·J, J ≈ ∂g/∂y from
//! [`OdeSystem::jacobian`] (for the robot: `DynModel::linearize`), factorised
//! once per step size (LU) and shared by the five stages. The iteration stops
//! when the estimated remaining error η·‖ΔZ‖ (η = θ/(1 − θ), θ the contraction
//! rate) is below κ = 0.03 of the tolerance (HW II §IV.8, (8.10)–(8.11)), and
//! fails when θ ≥ 1 or when it cannot meet κ within 7 iterations.
//!
//! - **Jacobian reuse.** J is kept from step to step while Newton contracts
//!   quickly (θ ≤ 0.1); it is recomputed at the current point when an iteration
//!   was slow, or failed with an old J. A failure with a fresh J halves h; a
//!   failure at the smallest step f64 can resolve is the fault
//!   [`StopCause::NewtonFailed`].
//! - **Error estimate.** err = (I − h·γ·J)⁻¹ · h·Σ_j (b_j − b̂_j)·k_j, filtered
//!   through the Newton matrix as in RADAU5 (HW II (8.19)) so that stiff
//!   components do not inflate it; measured as dopri5 does,
//!   sqrt(1/n·Σ(err_i/sk_i)²), sk_i = atol + rtol·max(|y_i|, |y_new,i|).
//! - **Step control.** h_new = h·clamp(fac·err^(−1/4), 0.2, 5) (order 3 of
//!   the estimate), fac = 0.9·(2·7 + 1)/(2·7 + Newton iterations) as in SDIRK4;
//!   h is kept when the factor is in [1, 1.2], to spare a factorisation.
//! - **Output.** Grid times inside an accepted step [t, t + h] are sampled from
//!   the cubic Hermite interpolant of (y_n, g_n, y_{n+1}, g_{n+1}) (HW I
//!   (6.7)), with g_{n+1} = k_5 (stiffly accurate). A grid time that coincides
//!   with a step end gets that step's solution itself; the last step is
//!   shortened to end exactly at the grid's last time. The interpolant is of
//!   order 3, one below the method: rows between step ends are accurate to
//!   about the tolerance, not below it.
//!
//! Faults are those of the explicit methods: a right-hand side that refuses a
//! stage state stops the run there (as in dopri5, whose stages are trial states
//! too); a non-finite Newton iterate counts as a failed iteration (smaller h).

mod stages;

pub use super::Tolerances;
use super::{
    check_adaptive, check_step, clip_to_end, emit_row, emit_rows, eval, initial_step, max_step,
    min_step, AfterRejection, Grid, IntegrationError, OdeSystem, Stats, StopCause,
};
use stages::{Attempt, Contraction, NewtonMatrix, NewtonStep, Stages};

/// Number of stages.
const STAGES: usize = 5;
/// The diagonal a_ii of every stage.
pub const GAMMA: f64 = 0.25;
/// Nodes c_i = Σ_j a_ij.
pub const C: [f64; STAGES] = [0.25, 0.75, 11.0 / 20.0, 0.5, 1.0];
/// Strictly lower part of the Butcher matrix (the diagonal is [`GAMMA`]).
pub const A: [[f64; STAGES]; STAGES] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [0.5, 0.0, 0.0, 0.0, 0.0],
    [17.0 / 50.0, -1.0 / 25.0, 0.0, 0.0, 0.0],
    [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.0, 0.0],
    [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, 0.0],
];
/// Weights b of the 4th-order solution: the last row of the Butcher matrix
/// (stiffly accurate).
pub const B: [f64; STAGES] = [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, GAMMA];
/// Weights b̂ of the embedded 3rd-order solution.
pub const B_HAT: [f64; STAGES] = [59.0 / 48.0, -17.0 / 96.0, 225.0 / 32.0, -85.0 / 12.0, 0.0];

/// Most Newton iterations per stage.
const NEWTON_MAX: usize = 7;
/// Newton stops when the estimated remaining error is below κ·tolerance.
const KAPPA: f64 = 0.03;
/// Keep J for the next step while every stage contracted at least this fast.
const THETA_REUSE: f64 = 0.1;
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 5.0;

/// Integrates from `y0` at `grid.t0` to `grid.end()`, calling
/// `observe(k, t_k, y(t_k))` at every grid row k = 0..=n (row 0 is `y0`).
pub fn integrate<S, O>(
    sys: &mut S,
    y0: &[f64],
    grid: Grid,
    tol: Tolerances,
    mut observe: O,
) -> Result<Stats, IntegrationError<S::Error>>
where
    S: OdeSystem,
    O: FnMut(usize, f64, &[f64]) -> Result<(), S::Error>,
{
    check_adaptive("sdirk4", sys.dim(), y0, tol);
    let mut stats = Stats::default();
    emit_row(&mut observe, 0, grid.t0, y0)?;
    if grid.n == 0 {
        return Ok(stats);
    }
    let mut run = Run::start(sys, y0, grid, tol, &mut stats)?;
    while run.next_row <= grid.n {
        run.step(sys, &mut observe, &mut stats)?;
    }
    Ok(stats)
}

/// One run between steps: where it is, the next step size, the Newton
/// matrix and the buffers.
struct Run {
    grid: Grid,
    tol: Tolerances,
    h_max: f64,
    /// Newton is asked for κ of the tolerance, but never for less than what
    /// round-off in y allows.
    kappa: f64,
    /// The time and state reached, and g(t, y) there.
    t: f64,
    y: Vec<f64>,
    g0: Vec<f64>,
    /// The size of the next step.
    h: f64,
    /// The first grid row not yet handed to the observer.
    next_row: usize,
    after_rejection: AfterRejection,
    newton: NewtonMatrix,
    stages: Stages,
    /// The solution at the step's end.
    y_new: Vec<f64>,
    /// A row sampled by the interpolant.
    out: Vec<f64>,
}

impl Run {
    /// The run at (t0, y0): g(t0, y0) and the initial step size.
    fn start<S: OdeSystem>(
        sys: &mut S,
        y0: &[f64],
        grid: Grid,
        tol: Tolerances,
        stats: &mut Stats,
    ) -> Result<Run, IntegrationError<S::Error>> {
        let n = y0.len();
        let h_max = max_step(tol, grid);
        let mut g0 = vec![0.0; n];
        eval(sys, grid.t0, y0, &mut g0, stats)?;
        let h = initial_step(sys, grid.t0, y0, &g0, h_max, tol, 4, stats)?;
        Ok(Run {
            grid,
            tol,
            h_max,
            kappa: KAPPA.max(10.0 * f64::EPSILON / tol.rtol),
            t: grid.t0,
            y: y0.to_vec(),
            g0,
            h,
            next_row: 1,
            after_rejection: AfterRejection::default(),
            newton: NewtonMatrix::new(n),
            stages: Stages::new(n),
            y_new: vec![0.0; n],
            out: vec![0.0; n],
        })
    }

    /// One step attempt from (t, y): the Newton matrix, the five stages,
    /// then the error estimate and step control, or a retry if Newton failed.
    fn step<S, O>(
        &mut self,
        sys: &mut S,
        observe: &mut O,
        stats: &mut Stats,
    ) -> Result<(), IntegrationError<S::Error>>
    where
        S: OdeSystem,
        O: FnMut(usize, f64, &[f64]) -> Result<(), S::Error>,
    {
        check_step(stats, self.tol, self.t, &self.y, self.h)?;
        let (h, t_new) = clip_to_end(self.t, self.h, self.grid.end());
        self.h = h;
        self.newton
            .prepare(sys, self.t, &self.y, &mut self.g0, self.h, stats)?;
        let Some(lu) = self.newton.lu() else {
            // The Newton matrix is singular: as if Newton had diverged.
            return self.diverged(stats);
        };
        let step = NewtonStep {
            lu,
            t: self.t,
            h: self.h,
            kappa: self.kappa,
        };
        match self
            .stages
            .solve(sys, &step, &self.y, &self.g0, self.tol, stats)
        {
            Ok(contraction) => self.finish(contraction, t_new, observe, stats),
            Err(Attempt::Fault(e)) => Err(e),
            Err(Attempt::Diverged) => self.diverged(stats),
        }
    }

    /// Newton did not converge: retry with a fresh J, or with h/2 when J was
    /// fresh already; at the smallest h the fault [`StopCause::NewtonFailed`].
    fn diverged<E>(&mut self, stats: &mut Stats) -> Result<(), IntegrationError<E>> {
        stats.rejected += 1;
        self.after_rejection.rejected();
        self.stages.forget_contraction();
        if self.newton.renew_after_failure() {
            return Ok(());
        }
        let h_half = 0.5 * self.h;
        if h_half <= min_step(self.t) {
            return Err(IntegrationError {
                t: self.t,
                state: self.y.clone(),
                cause: StopCause::NewtonFailed { h: self.h },
            });
        }
        self.h = h_half;
        Ok(())
    }

    /// The stages converged: y_{n+1} = y_n + Z_5 (stiffly accurate), the
    /// error estimate, and the step accepted or rejected with the next h.
    fn finish<E, O>(
        &mut self,
        contraction: Contraction,
        t_new: f64,
        observe: &mut O,
        stats: &mut Stats,
    ) -> Result<(), IntegrationError<E>>
    where
        O: FnMut(usize, f64, &[f64]) -> Result<(), E>,
    {
        let z = self.stages.increment();
        for ((yn, y), z) in self.y_new.iter_mut().zip(&self.y).zip(z) {
            *yn = y + z;
        }
        let err = self
            .stages
            .error_norm(self.newton.lu(), self.h, &self.y, &self.y_new, self.tol);
        if !err.is_finite() {
            return Err(IntegrationError {
                t: t_new,
                state: self.y_new.clone(),
                cause: StopCause::NonFiniteState,
            });
        }
        let quot = step_factor(err, contraction.iters_max);
        let h = self.h;
        if err <= 1.0 {
            stats.accepted += 1;
            self.accept(t_new, observe)?;
            self.newton.moved_on(contraction.theta_max);
            // h is kept when the factor is near 1, to spare a factorisation.
            let h_new = if (1.0..=1.2).contains(&quot) {
                h
            } else {
                h * quot
            };
            self.h = self.after_rejection.accepted(h, h_new).min(self.h_max);
        } else {
            stats.rejected += 1;
            self.after_rejection.rejected();
            self.h = (h * quot.min(1.0)).min(self.h_max);
        }
        Ok(())
    }

    /// An accepted step to `t_new`: the grid rows inside it from the cubic
    /// Hermite interpolant, then (t, y, g) ← (t_new, y_new, k_5).
    fn accept<E, O>(&mut self, t_new: f64, observe: &mut O) -> Result<(), IntegrationError<E>>
    where
        O: FnMut(usize, f64, &[f64]) -> Result<(), E>,
    {
        let (t, h) = (self.t, self.h);
        let g_new = self.stages.last_derivative();
        let (y, y_new, g0) = (&self.y, &self.y_new, &self.g0);
        emit_rows(
            self.grid,
            &mut self.next_row,
            t_new,
            y_new,
            &mut self.out,
            observe,
            |tk, out| hermite((tk - t) / h, h, (y, g0), (y_new, g_new), out),
        )?;
        self.g0.copy_from_slice(g_new);
        std::mem::swap(&mut self.y, &mut self.y_new);
        self.t = t_new;
        Ok(())
    }
}

/// The step-size factor h_new/h = clamp(fac·err^(−1/4), 0.2, 5), fac =
/// 0.9·(2·7 + 1)/(2·7 + Newton iterations) (SDIRK4; order 3 of the estimate).
fn step_factor(err: f64, iters_max: usize) -> f64 {
    let fac = SAFE * (2 * NEWTON_MAX + 1) as f64 / (2 * NEWTON_MAX + iters_max) as f64;
    (fac * err.max(1e-10).powf(-0.25)).clamp(FAC_MIN, FAC_MAX)
}

/// The cubic Hermite interpolant (HW I (6.7)) of (y_0, g_0) and (y_1, g_1)
/// on a step of size h, at θ ∈ [0, 1].
fn hermite(th: f64, h: f64, start: (&[f64], &[f64]), end: (&[f64], &[f64]), out: &mut [f64]) {
    let ((y, g0), (y_new, g_new)) = (start, end);
    for m in 0..out.len() {
        out[m] = (1.0 - th) * y[m]
            + th * y_new[m]
            + th * (th - 1.0)
                * ((1.0 - 2.0 * th) * (y_new[m] - y[m])
                    + (th - 1.0) * h * g0[m]
                    + th * h * g_new[m]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::test_systems::{decay, forced, oscillator};
    use crate::integrate::FnSystem;

    fn tight(tol: f64) -> Tolerances {
        Tolerances {
            rtol: tol,
            atol: tol,
            ..Tolerances::default()
        }
    }

    fn run<S: OdeSystem<Error = String>>(
        sys: &mut S,
        y0: &[f64],
        grid: Grid,
        tol: Tolerances,
    ) -> (Vec<Vec<f64>>, Stats) {
        let mut rows = Vec::new();
        let stats = integrate(sys, y0, grid, tol, |k, t, y| {
            assert_eq!(k, rows.len());
            assert_eq!(t, grid.time(k));
            rows.push(y.to_vec());
            Ok(())
        })
        .unwrap();
        (rows, stats)
    }

    /// The order conditions up to order 4 for b, up to order 3 for b̂, and
    /// c_i = Σ_j a_ij, checked on the constants as written.
    #[test]
    fn tableau_satisfies_the_order_conditions() {
        let a = |i: usize, j: usize| if i == j { GAMMA } else { A[i][j] };
        for i in 0..STAGES {
            let row: f64 = (0..STAGES).map(|j| a(i, j)).sum();
            assert!((row - C[i]).abs() < 1e-15, "c_{i}");
            assert!((B[i] - a(STAGES - 1, i)).abs() < 1e-15, "stiffly accurate");
        }
        let ac: Vec<f64> = (0..STAGES)
            .map(|i| (0..STAGES).map(|j| a(i, j) * C[j]).sum())
            .collect();
        let acc: Vec<f64> = (0..STAGES)
            .map(|i| (0..STAGES).map(|j| a(i, j) * C[j] * C[j]).sum())
            .collect();
        let aac: Vec<f64> = (0..STAGES)
            .map(|i| (0..STAGES).map(|j| a(i, j) * ac[j]).sum())
            .collect();
        let dot =
            |b: &[f64], v: &dyn Fn(usize) -> f64| (0..STAGES).map(|i| b[i] * v(i)).sum::<f64>();
        let order3: [(&dyn Fn(usize) -> f64, f64); 4] = [
            (&|_| 1.0, 1.0),
            (&|i| C[i], 0.5),
            (&|i| C[i] * C[i], 1.0 / 3.0),
            (&|i| ac[i], 1.0 / 6.0),
        ];
        let order4: [(&dyn Fn(usize) -> f64, f64); 4] = [
            (&|i| C[i].powi(3), 0.25),
            (&|i| C[i] * ac[i], 0.125),
            (&|i| acc[i], 1.0 / 12.0),
            (&|i| aac[i], 1.0 / 24.0),
        ];
        for (v, want) in order3.iter().chain(order4.iter()) {
            assert!((dot(&B, v) - want).abs() < 1e-13);
        }
        for (v, want) in order3.iter() {
            assert!((dot(&B_HAT, v) - want).abs() < 1e-13);
        }
        // b̂ is of order 3 only: it must fail some 4th-order condition, or the
        // error estimate would vanish.
        assert!(order4
            .iter()
            .any(|(v, want)| (dot(&B_HAT, v) - want).abs() > 1e-3));
    }

    #[test]
    fn oscillator_matches_cosine_on_every_grid_row() {
        let omega = 3.0;
        let grid = Grid::until(0.0, 0.01, 10.0);
        let (rows, _) = run(&mut oscillator(omega), &[1.0, 0.0], grid, tight(1e-10));
        assert_eq!(rows.len(), grid.n + 1);
        for (k, y) in rows.iter().enumerate() {
            let t = grid.time(k);
            assert!((y[0] - (omega * t).cos()).abs() < 1e-7, "x at t = {t}");
        }
    }

    #[test]
    fn non_autonomous_and_ends_exactly_on_the_grid() {
        let grid = Grid::until(0.0, 0.3, 3.0);
        let (rows, _) = run(&mut forced(), &[0.0], grid, tight(1e-10));
        assert_eq!(rows.len(), 11);
        assert!((rows[10][0] - 3.0f64.sin()).abs() < 1e-8);
    }

    /// A stiff decay with λ = 1e6: the step is set by accuracy on the slow
    /// part, not by |λ|·h (an explicit method would need h < 3/λ, ~3e6 steps).
    #[test]
    fn very_stiff_decay_takes_few_steps() {
        let grid = Grid::until(0.0, 0.1, 10.0);
        let (rows, stats) = run(&mut decay(1e6), &[1.0], grid, tight(1e-8));
        assert!(rows.iter().skip(1).all(|y| y[0].abs() < 1e-8), "{rows:?}");
        assert!(stats.accepted < 200, "{stats:?}");
    }

    #[test]
    fn singular_rhs_is_reported() {
        let mut sys = FnSystem::new(1, |t, y: &[f64], d: &mut [f64]| {
            if y[0] > 2.0 {
                return Err(format!("y too large at t = {t}"));
            }
            d[0] = 1.0;
            Ok(())
        });
        let err = integrate(
            &mut sys,
            &[0.0],
            Grid::until(0.0, 0.5, 5.0),
            tight(1e-8),
            |_, _, _| Ok(()),
        )
        .unwrap_err();
        assert!(matches!(err.cause, StopCause::Rhs(_)), "{err:?}");
        assert!(err.state[0] > 2.0);
    }

    /// ẏ = 1 + y² blows up at t = π/2: past it Newton has no solution (the
    /// stage equation has none for h·γ large enough), and the step shrinks to
    /// nothing — reported as a fault with the state, not a hang or a panic.
    #[test]
    fn blow_up_is_a_clear_fault() {
        let mut sys = FnSystem::new(1, |_t, y: &[f64], d: &mut [f64]| {
            d[0] = 1.0 + y[0] * y[0];
            Ok::<(), String>(())
        });
        let err = integrate(
            &mut sys,
            &[0.0],
            Grid::until(0.0, 0.1, 3.0),
            tight(1e-8),
            |_, _, _| Ok(()),
        )
        .unwrap_err();
        assert!(
            matches!(
                err.cause,
                StopCause::NewtonFailed { .. }
                    | StopCause::StepSizeTooSmall { .. }
                    | StopCause::NonFiniteState
                    | StopCause::NonFiniteDerivative
            ),
            "{err:?}"
        );
        assert!(err.t < std::f64::consts::FRAC_PI_2 + 1e-3, "{err:?}");
        assert!(err.t > 1.5, "{err:?}");
    }

    #[test]
    fn step_limit_is_reported() {
        let tol = Tolerances {
            max_steps: 5,
            ..tight(1e-12)
        };
        let err = integrate(
            &mut oscillator(10.0),
            &[1.0, 0.0],
            Grid::until(0.0, 0.1, 10.0),
            tol,
            |_, _, _| Ok(()),
        )
        .unwrap_err();
        assert_eq!(err.cause, StopCause::TooManySteps { limit: 5 });
    }
}
