"""The Python side of `cargo xtask bench-python` (not a test): flexible_twbr's state
derivative and exact linearization through the package, per state, at B = 1 (one call
per state) and B = 10 000 (one call), against sympy.lambdify (numpy, cse=True) of the
independent Kane derivation (derive/twbr_compare: `peers.kane_reduced`, Kane's equations
reduced to the independent speeds), and the rollout of 1000 runs × 1000 steps on one
thread and on all, against solve_ivp and a vectorized numpy RK4 on lambdify's x_dot. Prints one
JSON object; xtask renders the section of docs/benchmarks.md.

    PYTHONPATH=target/python/release:derive python crates/twbr-py/bench/bench_python.py

`--threads-child` is the run in a child process whose rayon pool has RAYON_NUM_THREADS
threads (the pool's size is fixed when it starts).
"""

import argparse
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

import twbr

Array = npt.NDArray[np.float64]
MODEL = "flexible_twbr"
B = 10_000
ROUNDS = 7  # best of


def best(f: Callable[[], object], rounds: int = ROUNDS) -> float:
    """The best wall time of `rounds` calls of f, in seconds."""
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def states(m: twbr.Model, n: int) -> tuple[Array, Array]:
    rng = np.random.default_rng(29)
    x = np.concatenate(
        [rng.uniform(-0.5, 0.5, (n, m.nq)), rng.uniform(-1.0, 1.0, (n, m.nk))], axis=1
    )
    return x, rng.uniform(-1.0, 1.0, (n, m.nu))


def ns(seconds: float, per: int) -> float:
    return seconds / per * 1e9


def twbr_batched(m: twbr.Model, x: Array, u: Array) -> dict[str, float]:
    return {
        "state_derivative": ns(best(lambda: m.state_derivative(x, u)), len(x)),
        "linearize": ns(best(lambda: m.linearize(x, u)), len(x)),
    }


def twbr_per_call(m: twbr.Model, x: Array, u: Array, n: int) -> dict[str, float]:
    rows = [(x[i], u[i]) for i in range(n)]

    def sd() -> None:
        for xi, ui in rows:
            m.state_derivative(xi, ui)

    def lin() -> None:
        for xi, ui in rows:
            m.linearize(xi, ui)

    return {"state_derivative": ns(best(sd), n), "linearize": ns(best(lin), n)}


RUNS, STEPS, DT = 1000, 1000, 0.001  # the rollout: 1000 runs of 1 s at 1 kHz
SCIPY_RUNS = 3  # solve_ivp's runs that are timed (each is about a second)
NUMPY_STEPS = 100  # the steps of the vectorized numpy RK4 that are timed


def rollout_problem(m: twbr.Model) -> tuple[twbr.Lqr, Array]:
    """The sampled LQR at 1 kHz and RUNS initial states about its operating point, the
    trunk's pitch perturbed by up to ±0.1 rad."""
    d = twbr.lqr(m, dt=DT)
    x0 = np.repeat(d.x_star[None, :], RUNS, axis=0)
    x0[:, m.state_names.index("theta_b1")] += np.random.default_rng(27).uniform(-0.1, 0.1, RUNS)
    return d, x0


def twbr_rollout(m: twbr.Model, d: twbr.Lqr, x0: Array, steps: int = STEPS) -> Array:
    return m.rollout(x0, None, DT, steps=steps, gain=d.gain, x_star=d.x_star, u_star=d.u_star)


def rollout_time(m: twbr.Model) -> float:
    """One rollout of RUNS rows of STEPS RK4 steps under the sampled LQR, in seconds."""
    d, x0 = rollout_problem(m)
    return best(lambda: twbr_rollout(m, d, x0), rounds=3)


def peer_rollouts(m: twbr.Model, lam: "Lambdified") -> dict[str, float]:
    """The same rollout in Python: (1) a loop over the runs and sample intervals of
    scipy's solve_ivp (RK45, rtol 1e-9) on lambdify's per-state x_dot, the torque held
    over each interval, timed on SCIPY_RUNS runs; (2) RK4 in numpy, vectorized over all
    RUNS runs with lambdify's vectorized x_dot, timed over NUMPY_STEPS steps. Both are
    checked against twbr's rollout first; times are per full rollout (RUNS × STEPS)."""
    from scipy.integrate import solve_ivp  # type: ignore[import-untyped]

    d, x0 = rollout_problem(m)
    k, xs, us = d.gain, d.x_star, d.u_star
    ours = twbr_rollout(m, d, x0[:SCIPY_RUNS])

    def scipy_run(x: Array) -> Array:
        rows = [x]
        for i in range(STEPS):
            u = us - k @ (x - xs)
            sol = solve_ivp(
                lambda _t, y, u=u: lam.state_derivative_one(y, u),  # this interval's u
                (i * DT, (i + 1) * DT),
                x,
                rtol=1e-9,
                atol=1e-11,
            )
            x = sol.y[:, -1]
            rows.append(x)
        return np.array(rows)

    t = time.perf_counter()
    theirs = np.array([scipy_run(x0[i]) for i in range(SCIPY_RUNS)])
    scipy_s = (time.perf_counter() - t) / SCIPY_RUNS * RUNS
    scipy_error = float(np.max(np.abs(ours - theirs) / (1.0 + np.abs(ours))))
    if scipy_error > 1e-6:
        raise RuntimeError(f"solve_ivp's rollout differs from twbr's by {scipy_error:.1e}")

    def numpy_rk4(steps: int) -> Array:
        x = x0.copy()
        rows = [x]
        for _ in range(steps):
            u = us - (x - xs) @ k.T
            k1 = lam.state_derivative(x, u)
            k2 = lam.state_derivative(x + 0.5 * DT * k1, u)
            k3 = lam.state_derivative(x + 0.5 * DT * k2, u)
            k4 = lam.state_derivative(x + DT * k3, u)
            x = x + DT / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            rows.append(x)
        return np.stack(rows, axis=1)

    t = time.perf_counter()
    rk4 = numpy_rk4(NUMPY_STEPS)
    numpy_s = (time.perf_counter() - t) * STEPS / NUMPY_STEPS
    ours = twbr_rollout(m, d, x0, NUMPY_STEPS)
    numpy_error = float(np.max(np.abs(ours - rk4) / (1.0 + np.abs(ours))))
    if numpy_error > 1e-9:
        raise RuntimeError(f"numpy's RK4 rollout differs from twbr's by {numpy_error:.1e}")
    return {
        "scipy_s": scipy_s,
        "scipy_error": scipy_error,
        "numpy_s": numpy_s,
        "numpy_error": numpy_error,
    }


class Lambdified:
    """Kane's reduced equations of flexible_twbr through sympy.lambdify (numpy, cse=True):
    x_dot = [S^T q_dot_r, m^-1 (f + SE u)], evaluated on arrays (vectorized) or scalars."""

    def __init__(self, m: twbr.Model) -> None:
        import sympy as sp  # type: ignore[import-untyped]
        from twbr_compare.peers import kane_reduced

        t = time.perf_counter()
        kr = kane_reduced([p.name for p in m.parameters])
        self.derive_s = time.perf_counter() - t
        # The coordinates by name; the independent speeds are in the order of twbr's
        # quasi-velocities (checked numerically below, with x_dot).
        names = [str(s) for s in kr.coordinates]
        if names != m.state_names[: m.nq] or len(kr.speeds) != m.nk:
            raise RuntimeError(f"Kane's coordinates {names} are not twbr's")
        args = (kr.coordinates, kr.speeds, kr.inputs, kr.parameters)
        # One flat list of entries (a Matrix would print as numpy.array of mixed arrays and
        # constants): S^T q_dot_r, then m row by row, then f + SE u.
        flat = list(kr.s_t) + list(kr.m) + list(kr.rhs)
        self.f = sp.lambdify(args, flat, "numpy", cse=True)
        self.nq, self.nk = m.nq, m.nk
        self.p = [p.default for p in m.parameters]

    def state_derivative(self, x: Array, u: Array) -> Array:
        """x (B, nx), u (B, nu) → x_dot (B, nx): one call of the lambdified function on
        arrays, then numpy's batched solve."""
        b = len(x)
        nq, nk = self.nq, self.nk
        entries = self.f(list(x[:, :nq].T), list(x[:, nq:].T), list(u.T), self.p)
        flat = np.empty((b, len(entries)))
        for i, e in enumerate(entries):
            flat[:, i] = e  # an array of the batch, or a constant
        qd = flat[:, :nq]
        mm = flat[:, nq : nq + nk * nk].reshape(b, nk, nk)
        rhs = flat[:, nq + nk * nk :]
        qdd = np.linalg.solve(mm, rhs[:, :, None])[:, :, 0]
        return np.concatenate([qd, qdd], axis=1)

    def state_derivative_one(self, x: Array, u: Array) -> Array:
        """One state with scalars: the per-state use of lambdify."""
        nq, nk = self.nq, self.nk
        flat = np.array(self.f(x[:nq], x[nq:], u, self.p), dtype=float)
        mm = flat[nq : nq + nk * nk].reshape(nk, nk)
        qdd = np.linalg.solve(mm, flat[nq + nk * nk :])
        return np.concatenate([flat[:nq], qdd])

    def linearize(self, x: Array, u: Array) -> tuple[Array, Array]:
        """Central differences of the vectorized x_dot: all 2 (nx + nu) perturbed states of
        the batch in one call (no exact Jacobian to lambdify)."""
        b, nx = x.shape
        nu = u.shape[1]
        h = 1e-6
        ex, eu = np.eye(nx) * h, np.eye(nu) * h
        xs = np.concatenate(
            [x[:, None, :] + ex, x[:, None, :] - ex] + [np.repeat(x[:, None, :], nu, axis=1)] * 2,
            axis=1,
        ).reshape(-1, nx)
        us = np.concatenate(
            [np.repeat(u[:, None, :], 2 * nx, axis=1), u[:, None, :] + eu, u[:, None, :] - eu],
            axis=1,
        ).reshape(-1, nu)
        f = self.state_derivative(xs, us).reshape(b, 2 * (nx + nu), nx)
        a = (f[:, :nx] - f[:, nx : 2 * nx]) / (2 * h)
        bm = (f[:, 2 * nx : 2 * nx + nu] - f[:, 2 * nx + nu :]) / (2 * h)
        return np.swapaxes(a, 1, 2), np.swapaxes(bm, 1, 2)


def lambdify_figures(m: twbr.Model, lam: "Lambdified", x: Array, u: Array) -> dict[str, Any]:
    # Check first: the same x_dot and A as twbr's.
    ours = m.state_derivative(x[:200], u[:200])
    theirs = lam.state_derivative(x[:200], u[:200])
    sd_error = float(np.max(np.abs(ours - theirs) / (1.0 + np.abs(ours))))
    one = lam.state_derivative_one(x[0], u[0])
    if sd_error > 1e-9 or not np.allclose(one, ours[0], rtol=1e-9, atol=1e-9):
        raise RuntimeError(f"lambdify's x_dot differs from twbr's by {sd_error:.1e}")
    a_ours, _ = m.linearize(x[:50], u[:50])
    a_theirs, _ = lam.linearize(x[:50], u[:50])
    lin_error = float(np.max(np.abs(a_ours - a_theirs) / (1.0 + np.abs(a_ours))))
    if lin_error > 1e-4:
        raise RuntimeError(f"lambdify's A differs from twbr's by {lin_error:.1e}")
    n_one = 300

    def one_sd() -> None:
        for i in range(n_one):
            lam.state_derivative_one(x[i], u[i])

    def one_lin() -> None:
        for i in range(n_one // 10):
            lam.linearize(x[i : i + 1], u[i : i + 1])

    return {
        "derive_s": lam.derive_s,
        "state_derivative_error": sd_error,
        "linearize_error": lin_error,
        "batched": {
            "state_derivative": ns(best(lambda: lam.state_derivative(x, u), 3), len(x)),
            "linearize": ns(best(lambda: lam.linearize(x[:2000], u[:2000]), 3), 2000),
        },
        "per_call": {
            "state_derivative": ns(best(one_sd, 3), n_one),
            "linearize": ns(best(one_lin, 3), n_one // 10),
        },
    }


def child(threads: int) -> dict[str, Any]:
    """The figures that depend on the pool's size, from a child with `threads` threads."""
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = subprocess.run(
        [sys.executable, __file__, "--threads-child"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    result: dict[str, Any] = json.loads(out.stdout)
    return result


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads-child", action="store_true")
    args = ap.parse_args()
    m = twbr.Model(MODEL)
    x, u = states(m, B)
    if args.threads_child:
        print(
            json.dumps(
                {
                    "threads": twbr.threads(),
                    "batched": twbr_batched(m, x, u),
                    "rollout_s": rollout_time(m),
                }
            )
        )
        return 0
    cores = os.cpu_count() or 1
    lam = Lambdified(m)
    result = {
        "model": MODEL,
        "states": B,
        "cores": cores,
        "per_call": twbr_per_call(m, x, u, 2000),
        "one_thread": child(1),
        "all_threads": child(cores),
        "lambdify": lambdify_figures(m, lam, x, u),
        "rollout_peers": peer_rollouts(m, lam),
        "numpy": np.__version__,
        "python": sys.version.split()[0],
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
