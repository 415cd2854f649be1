//! Classical fixed-step Runge–Kutta of order 4 (the paper's "L-K" method).
//!
//! One step of size h = dt from (t, y):
//!
//! ```text
//! k1 = g(t, y)
//! k2 = g(t + h/2, y + h/2·k1)
//! k3 = g(t + h/2, y + h/2·k2)
//! k4 = g(t + h,   y + h·k3)
//! y ← y + h/6·(k1 + 2·k2 + 2·k3 + k4)
//! ```
//!
//! The step size is the output interval, so row k is the k-th step.

use super::{emit_row, eval, Grid, IntegrationError, OdeSystem, Stats};

/// Integrates from `y0` at `grid.t0` over the grid, calling
/// `observe(k, t_k, y_k)` at every row k = 0..=n (row 0 is `y0`).
pub fn integrate<S, O>(
    sys: &mut S,
    y0: &[f64],
    grid: Grid,
    mut observe: O,
) -> Result<Stats, IntegrationError<S::Error>>
where
    S: OdeSystem,
    O: FnMut(usize, f64, &[f64]) -> Result<(), S::Error>,
{
    let n = sys.dim();
    assert_eq!(y0.len(), n, "rk4: y0 has the wrong dimension");
    let mut stats = Stats::default();
    let mut y = y0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut tmp = vec![0.0; n];
    emit_row(&mut observe, 0, grid.time(0), &y)?;
    let h = grid.dt;
    for k in 0..grid.n {
        let t = grid.time(k);
        sys.begin_step(t, h);
        eval(sys, t, &y, &mut k1, &mut stats)?;
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        eval(sys, t + 0.5 * h, &tmp, &mut k2, &mut stats)?;
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        eval(sys, t + 0.5 * h, &tmp, &mut k3, &mut stats)?;
        for i in 0..n {
            tmp[i] = y[i] + h * k3[i];
        }
        eval(sys, t + h, &tmp, &mut k4, &mut stats)?;
        for i in 0..n {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        stats.accepted += 1;
        emit_row(&mut observe, k + 1, grid.time(k + 1), &y)?;
    }
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::test_systems::{decay, forced, oscillator};
    use crate::integrate::{FnSystem, StopCause};

    fn run<S: OdeSystem<Error = String>>(sys: &mut S, y0: &[f64], grid: Grid) -> Vec<Vec<f64>> {
        let mut rows = Vec::new();
        integrate(sys, y0, grid, |k, t, y| {
            assert_eq!(t, grid.time(k));
            rows.push(y.to_vec());
            Ok(())
        })
        .unwrap();
        rows
    }

    #[test]
    fn oscillator_matches_cosine() {
        let omega = 2.0;
        let grid = Grid::until(0.0, 1e-3, 10.0);
        let rows = run(&mut oscillator(omega), &[1.0, 0.0], grid);
        assert_eq!(rows.len(), grid.n + 1);
        let err = rows
            .iter()
            .enumerate()
            .map(|(k, y)| (y[0] - (omega * grid.time(k)).cos()).abs())
            .fold(0.0, f64::max);
        // Global error of RK4 is O(h⁴): (ω h)⁴ · ω t ≈ 3e-11 here.
        assert!(err < 1e-10, "max error {err:e}");
    }

    #[test]
    fn error_shrinks_as_h_to_the_fourth() {
        let end = |dt: f64| {
            let grid = Grid::until(0.0, dt, 2.0);
            let rows = run(&mut decay(1.5), &[1.0], grid);
            (rows.last().unwrap()[0] - (-3.0f64).exp()).abs()
        };
        let ratio = end(0.02) / end(0.01);
        assert!(
            (ratio - 16.0).abs() < 0.5,
            "error ratio {ratio}, expected ≈ 16"
        );
    }

    #[test]
    fn non_autonomous_rhs_sees_stage_times() {
        let grid = Grid::until(0.0, 0.01, 3.0);
        let rows = run(&mut forced(), &[0.0], grid);
        let err = (rows.last().unwrap()[0] - grid.end().sin()).abs();
        assert!(err < 1e-10, "error {err:e}");
    }

    #[test]
    fn blow_up_stops_with_time_and_state() {
        // ẏ = y², y(0) = 1: y = 1/(1 − t) is infinite at t = 1.
        let mut sys = FnSystem::new(1, |_t, y: &[f64], d: &mut [f64]| -> Result<(), String> {
            d[0] = y[0] * y[0];
            Ok(())
        });
        let mut last = 0.0;
        let err = integrate(&mut sys, &[1.0], Grid::until(0.0, 0.01, 2.0), |_, t, _| {
            last = t;
            Ok(())
        })
        .unwrap_err();
        assert!(err.t > 0.9 && err.t < 1.2, "stopped at {}", err.t);
        assert!(err.t >= last);
        assert!(matches!(
            err.cause,
            StopCause::NonFiniteState | StopCause::NonFiniteDerivative
        ));
        assert_eq!(err.state.len(), 1);
    }

    #[test]
    fn rhs_error_is_reported_at_its_time() {
        let mut sys = FnSystem::new(1, |t, _y: &[f64], d: &mut [f64]| {
            if t >= 0.5 {
                return Err(format!("refused at {t}"));
            }
            d[0] = 1.0;
            Ok(())
        });
        let err = integrate(&mut sys, &[0.0], Grid::until(0.0, 0.1, 1.0), |_, _, _| {
            Ok(())
        })
        .unwrap_err();
        assert!(matches!(err.cause, StopCause::Rhs(_)));
        assert!((err.t - 0.5).abs() < 1e-12, "t = {}", err.t);
    }

    #[test]
    fn non_finite_initial_state_is_refused_before_any_step() {
        let mut calls = 0;
        let err = integrate(
            &mut decay(1.0),
            &[f64::NAN],
            Grid::until(0.0, 0.1, 1.0),
            |_, _, _| {
                calls += 1;
                Ok(())
            },
        )
        .unwrap_err();
        assert_eq!(calls, 0);
        assert_eq!(err.t, 0.0);
        assert_eq!(err.cause, StopCause::NonFiniteState);
    }
}
