//! Adaptive Dormand–Prince 5(4) with dense output sampled on an exact grid.
//!
//! The method, step-size control and dense output follow Hairer, Nørsett &
//! Wanner, *Solving Ordinary Differential Equations I* (2nd ed., §II.4–II.6)
//! and their code DOPRI5: 7 stages with FSAL, the 5th-order solution
//! propagated, the embedded 4th-order one for the error estimate
//!
//! ```text
//! err = sqrt( 1/n · Σ_i ( h·Σ_j e_j k_j,i / sk_i )² ),  sk_i = atol + rtol·max(|y_i|, |y_new,i|)
//! ```
//!
//! a step accepted when err ≤ 1, the next step size from the PI controller
//! with Lund stabilisation (safety 0.9, factors 0.2…10, β = 0.04), and the
//! 4th-order continuous extension of Dormand & Prince to sample each grid time
//! t_k inside an accepted step. A grid time that coincides with a step end gets
//! that step's solution itself; the last step is shortened to end exactly at
//! the grid's last time.

use super::{
    check_adaptive, check_step, clip_to_end, emit_row, emit_rows, error_norm, eval, initial_step,
    max_step, AfterRejection, Grid, IntegrationError, OdeSystem, Stats, StopCause,
};

pub use super::Tolerances;

// Butcher tableau of Dormand & Prince (1980), as in DOPRI5.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients: 5th-order minus embedded 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output of order 4 (Shampine 1986, as in DOPRI5's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step-size control of DOPRI5.
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2; // the step shrinks by at most 5×
const FAC_MAX: f64 = 10.0; // and grows by at most 10×
const BETA: f64 = 0.04;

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
    check_adaptive("dopri5", sys.dim(), y0, tol);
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

/// One run between steps: where it is, the next step size and the buffers.
struct Run {
    grid: Grid,
    tol: Tolerances,
    h_max: f64,
    /// The time and state reached.
    t: f64,
    y: Vec<f64>,
    /// The size of the next step.
    h: f64,
    /// The first grid row not yet handed to the observer.
    next_row: usize,
    /// err of the last accepted step, for the PI controller.
    fac_old: f64,
    after_rejection: AfterRejection,
    /// Stages k_1…k_7 of the step (k_1 = g(t, y), FSAL).
    k: Vec<Vec<f64>>,
    y_stage: Vec<f64>,
    /// The 5th-order solution at the step's end.
    y_new: Vec<f64>,
    /// The local error estimate y_new − ŷ_new.
    err: Vec<f64>,
    dense: Dense,
    /// A row sampled by the dense output.
    out: Vec<f64>,
}

impl Run {
    /// The run at (t0, y0): k_1 and the initial step size.
    fn start<S: OdeSystem>(
        sys: &mut S,
        y0: &[f64],
        grid: Grid,
        tol: Tolerances,
        stats: &mut Stats,
    ) -> Result<Run, IntegrationError<S::Error>> {
        let n = y0.len();
        let h_max = max_step(tol, grid);
        let mut k = vec![vec![0.0; n]; 7];
        eval(sys, grid.t0, y0, &mut k[0], stats)?;
        let h = initial_step(sys, grid.t0, y0, &k[0], h_max, tol, 5, stats)?;
        Ok(Run {
            grid,
            tol,
            h_max,
            t: grid.t0,
            y: y0.to_vec(),
            h,
            next_row: 1,
            fac_old: 1e-4,
            after_rejection: AfterRejection::default(),
            k,
            y_stage: vec![0.0; n],
            y_new: vec![0.0; n],
            err: vec![0.0; n],
            dense: Dense::new(n),
            out: vec![0.0; n],
        })
    }

    /// One step attempt from (t, y): stages, error estimate, then the rows
    /// and the move to the step's end if it is accepted; the next h.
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
        self.stages(sys, t_new, stats)?;
        let err = self.error_estimate(t_new)?;
        // PI step-size controller with Lund stabilisation.
        let fac11 = err.powf(0.2 - BETA * 0.75);
        let fac = (fac11 / self.fac_old.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let h_new = if err <= 1.0 {
            self.fac_old = err.max(1e-4);
            stats.accepted += 1;
            self.accept(t_new, observe)?;
            self.after_rejection.accepted(h, h / fac)
        } else {
            self.after_rejection.rejected();
            stats.rejected += 1;
            h / (fac11 / SAFE).min(1.0 / FAC_MIN)
        };
        self.h = h_new.min(self.h_max);
        Ok(())
    }

    /// Stages 2–7 of the step of size h to `t_new` (k_1 is g(t, y), FSAL
    /// from the previous step); y_new is the 5th-order solution.
    fn stages<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_new: f64,
        stats: &mut Stats,
    ) -> Result<(), IntegrationError<S::Error>> {
        let (t, h) = (self.t, self.h);
        let rows: [(&[(usize, f64)], f64); 5] = [
            (&[(0, A21)], t + C2 * h),
            (&[(0, A31), (1, A32)], t + C3 * h),
            (&[(0, A41), (1, A42), (2, A43)], t + C4 * h),
            (&[(0, A51), (1, A52), (2, A53), (3, A54)], t + C5 * h),
            (&[(0, A61), (1, A62), (2, A63), (3, A64), (4, A65)], t_new),
        ];
        for (i, (coeffs, ti)) in rows.into_iter().enumerate() {
            stage_state(&self.y, h, &self.k, coeffs, &mut self.y_stage);
            eval(sys, ti, &self.y_stage, &mut self.k[i + 1], stats)?;
        }
        let last: &[(usize, f64)] = &[(0, A71), (2, A73), (3, A74), (4, A75), (5, A76)];
        stage_state(&self.y, h, &self.k, last, &mut self.y_new);
        eval(sys, t_new, &self.y_new, &mut self.k[6], stats)
    }

    /// The error norm of the step (embedded 4th-order solution); a
    /// non-finite one is the fault at (t_new, y_new).
    fn error_estimate<E>(&mut self, t_new: f64) -> Result<f64, IntegrationError<E>> {
        let (h, k) = (self.h, &self.k);
        for (i, e) in self.err.iter_mut().enumerate() {
            *e = h
                * (E1 * k[0][i]
                    + E3 * k[2][i]
                    + E4 * k[3][i]
                    + E5 * k[4][i]
                    + E6 * k[5][i]
                    + E7 * k[6][i]);
        }
        let err = error_norm(&self.err, &self.y, &self.y_new, self.tol);
        if !err.is_finite() {
            return Err(IntegrationError {
                t: t_new,
                state: self.y_new.clone(),
                cause: StopCause::NonFiniteState,
            });
        }
        Ok(err)
    }

    /// An accepted step to `t_new`: the grid rows inside it from the dense
    /// output, then (t, y) ← (t_new, y_new) and k_1 ← k_7 (FSAL).
    fn accept<E, O>(&mut self, t_new: f64, observe: &mut O) -> Result<(), IntegrationError<E>>
    where
        O: FnMut(usize, f64, &[f64]) -> Result<(), E>,
    {
        let (t, h) = (self.t, self.h);
        self.dense.fit(&self.y, &self.y_new, &self.k, h);
        let dense = &self.dense;
        emit_rows(
            self.grid,
            &mut self.next_row,
            t_new,
            &self.y_new,
            &mut self.out,
            observe,
            |tk, out| dense.at((tk - t) / h, out),
        )?;
        self.k.swap(0, 6); // FSAL
        std::mem::swap(&mut self.y, &mut self.y_new);
        self.t = t_new;
        Ok(())
    }
}

/// out = y + h·Σ a_j·k_j over the stage's (j, a_j).
fn stage_state(y: &[f64], h: f64, k: &[Vec<f64>], coeffs: &[(usize, f64)], out: &mut [f64]) {
    for i in 0..y.len() {
        let mut s = 0.0;
        for &(j, a) in coeffs {
            s += a * k[j][i];
        }
        out[i] = y[i] + h * s;
    }
}

/// The continuous extension of order 4 on an accepted step [t, t + h]
/// (Shampine 1986, as in DOPRI5's CONTD5).
struct Dense {
    /// r_1…r_5 of CONTD5.
    coeffs: Vec<Vec<f64>>,
}

impl Dense {
    fn new(n: usize) -> Dense {
        Dense {
            coeffs: vec![vec![0.0; n]; 5],
        }
    }

    /// The coefficients for the step of size h from y to y_new with stages k.
    fn fit(&mut self, y: &[f64], y_new: &[f64], k: &[Vec<f64>], h: f64) {
        let d = &mut self.coeffs;
        for i in 0..y.len() {
            let ydiff = y_new[i] - y[i];
            let bspl = h * k[0][i] - ydiff;
            d[0][i] = y[i];
            d[1][i] = ydiff;
            d[2][i] = bspl;
            d[3][i] = ydiff - h * k[6][i] - bspl;
            d[4][i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
    }

    /// The solution at t + θ·h, θ ∈ [0, 1].
    fn at(&self, theta: f64, out: &mut [f64]) {
        let d = &self.coeffs;
        let theta1 = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate() {
            *o = d[0][i]
                + theta * (d[1][i] + theta1 * (d[2][i] + theta * (d[3][i] + theta1 * d[4][i])));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::test_systems::{decay, forced, oscillator};
    use crate::integrate::FnSystem;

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

    fn tight(tol: f64) -> Tolerances {
        Tolerances {
            rtol: tol,
            atol: tol,
            ..Tolerances::default()
        }
    }

    #[test]
    fn oscillator_matches_cosine_on_every_grid_row() {
        let omega = 3.0;
        let grid = Grid::until(0.0, 0.01, 10.0);
        let (rows, _) = run(&mut oscillator(omega), &[1.0, 0.0], grid, tight(1e-12));
        assert_eq!(rows.len(), grid.n + 1);
        for (k, y) in rows.iter().enumerate() {
            let t = grid.time(k);
            assert!((y[0] - (omega * t).cos()).abs() < 1e-10, "x at t = {t}");
            assert!(
                (y[1] + omega * (omega * t).sin()).abs() < 3e-10,
                "v at t = {t}"
            );
        }
    }

    #[test]
    fn dense_output_between_steps_is_accurate() {
        // A large h_max lets steps span many grid rows, so most rows come from
        // the continuous extension, not from step ends.
        let grid = Grid::until(0.0, 0.001, 5.0);
        let tol = Tolerances {
            h_max: Some(1.0),
            ..tight(1e-10)
        };
        let (rows, stats) = run(&mut decay(0.7), &[2.0], grid, tol);
        assert!(stats.accepted < grid.n / 10, "{stats:?}");
        let err = rows
            .iter()
            .enumerate()
            .map(|(k, y)| (y[0] - 2.0 * (-0.7 * grid.time(k)).exp()).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-9, "max error {err:e}");
    }

    #[test]
    fn error_follows_the_tolerance() {
        let grid = Grid::until(0.0, 0.1, 20.0);
        let end_err = |tol: f64| {
            let (rows, stats) = run(&mut oscillator(1.0), &[1.0, 0.0], grid, tight(tol));
            ((rows.last().unwrap()[0] - grid.end().cos()).abs(), stats)
        };
        let (loose, s_loose) = end_err(1e-5);
        let (strict, s_strict) = end_err(1e-10);
        assert!(strict < loose / 1000.0, "{loose:e} vs {strict:e}");
        assert!(s_strict.accepted > s_loose.accepted);
    }

    #[test]
    fn non_autonomous_and_ends_exactly_on_the_grid() {
        let grid = Grid::until(0.0, 0.3, 3.0);
        let (rows, _) = run(&mut forced(), &[0.0], grid, tight(1e-11));
        assert_eq!(rows.len(), 11);
        assert!((rows[10][0] - 3.0f64.sin()).abs() < 1e-10);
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
        assert!(matches!(err.cause, StopCause::Rhs(_)));
        assert!(err.state[0] > 2.0);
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

    #[test]
    fn non_finite_initial_state_is_refused_before_any_row() {
        let mut rows = 0;
        let err = integrate(
            &mut decay(1.0),
            &[f64::INFINITY],
            Grid::until(0.0, 0.1, 1.0),
            tight(1e-8),
            |_, _, _| {
                rows += 1;
                Ok(())
            },
        )
        .unwrap_err();
        assert_eq!(rows, 0);
        assert_eq!(err.cause, StopCause::NonFiniteState);
    }
}
