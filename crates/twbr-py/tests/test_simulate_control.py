"""simulate against `twbr simulate` and scipy's solve_ivp, rollout against simulate, and
trim, lqr, kalman against the command line and scipy."""

import csv
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate  # type: ignore[import-untyped]
import scipy.linalg  # type: ignore[import-untyped]

import twbr
from tests.conftest import Cli


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open() as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


@pytest.mark.parametrize("method", ["rk4", "dopri5", "sdirk4"])
def test_simulate_equals_twbr_simulate(
    method: str, cli: Cli, twbr_bin: Path, tmp_path: Path
) -> None:
    import subprocess

    subprocess.run(
        [
            str(twbr_bin),
            "simulate",
            "--model",
            "double_pendulum",
            "--init",
            "theta_1=0.5",
            "--method",
            method,
            "--t-end",
            "0.5",
            "--dt",
            "0.01",
            "--out",
            str(tmp_path),
            "--quiet",
        ],
        check=True,
    )
    header, rows = read_csv(tmp_path / "double_pendulum.csv")
    m = twbr.Model("double_pendulum")
    s = m.simulate([0.5, 0.0, 0.0, 0.0], method=method, t_end=0.5, dt=0.01)
    assert header == ["t", *m.state_names, "energy"] and s.method == method
    np.testing.assert_array_equal(s.t, rows[:, 0])
    np.testing.assert_array_equal(s.states, rows[:, 1:-1])
    np.testing.assert_array_equal(s.energy, rows[:, -1])
    assert s.stats["evaluations"] > 0


def test_simulate_agrees_with_solve_ivp_on_the_python_rhs() -> None:
    m = twbr.Model("flexible_twbr")
    x0 = np.zeros(m.nx)
    x0[m.state_names.index("theta_b2")] = 0.3
    u = np.array([0.05, -0.02])
    s = m.simulate(x0, u=u, t_end=1.0, dt=0.1)
    ref = scipy.integrate.solve_ivp(
        lambda t, x: m.state_derivative(x, u),
        (0.0, 1.0),
        x0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        t_eval=s.t,
    )
    np.testing.assert_allclose(s.states, ref.y.T, rtol=0, atol=1e-8)


def test_rollout_equals_simulate_rk4_under_the_same_inputs(
    rng: np.random.Generator,
) -> None:
    m = twbr.Model("rigid_twbr")
    dt, steps, b = 0.01, 40, 5
    x0 = np.zeros((b, m.nx))
    x0[:, m.state_names.index("theta_b")] = rng.uniform(-0.1, 0.1, b)
    controls = rng.uniform(-0.3, 0.3, (b, steps, m.nu))
    states = m.rollout(x0, controls, dt)
    assert states.shape == (b, steps + 1, m.nx)
    for i in (0, 3):
        s = m.simulate(
            x0[i],
            inputs=(np.arange(steps) * dt, controls[i]),
            method="rk4",
            dt=dt,
            t_end=steps * dt,
        )
        np.testing.assert_array_equal(states[i], s.states)
    # Per-row parameters: each row as if alone.
    mass = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    per_row = m.rollout(x0, controls, dt, params={"m_b": mass})
    np.testing.assert_array_equal(
        per_row[2], m.rollout(x0[2], controls[2], dt, params={"m_b": 3.0})
    )


def test_rollout_under_lqr_feedback_balances() -> None:
    m = twbr.Model("flexible_twbr")
    d = twbr.lqr(m, dt=0.01)
    x0 = np.repeat(d.x_star[None, :], 4, axis=0)
    pitch = m.state_names.index("theta_b1")
    tilt = np.array([0.02, -0.05, 0.1, 0.0])
    x0[:, pitch] += tilt
    states = m.rollout(x0, None, 0.01, steps=300, gain=d.gain, x_star=d.x_star, u_star=d.u_star)
    # The slowest closed-loop mode (about -0.38 /s) leaves a few per cent after 3 s.
    assert np.all(np.abs(states[:, -1, pitch] - d.x_star[pitch]) <= 0.05 * np.abs(tilt))
    free = m.rollout(x0, np.zeros((300, 2)), 0.01)
    assert np.abs(free[2, -1, pitch]) > 0.5  # without it the robot falls


def test_trim_lqr_equal_the_cli(cli: Cli) -> None:
    want = cli("trim", "--model", "flexible_twbr")
    t = twbr.trim("flexible_twbr")
    np.testing.assert_array_equal(t.q, want["q"])
    np.testing.assert_array_equal(t.u, want["u"])
    assert (t.free, t.iterations, t.residual) == (
        want["free"],
        want["iterations"],
        want["residual"],
    )
    fixed = twbr.trim("flexible_twbr", fix={"r0_dot": 0.5}, free={"theta_b1": 0.1})
    want = cli(
        "trim",
        "--model",
        "flexible_twbr",
        "--fix",
        "r0_dot=0.5",
        "--free",
        "theta_b1=0.1",
    )
    np.testing.assert_array_equal(fixed.q, want["q"])

    for extra in ([], ["--dt", "0.005"]):
        want = cli("lqr", "--trimmed", "--weights-state", "theta_b1=100", *extra)
        d = twbr.lqr(
            "flexible_twbr",
            weights_state={"theta_b1": 100.0},
            dt=0.005 if extra else None,
        )
        assert d.state == want["state"] and d.dropped == want["dropped"]
        np.testing.assert_array_equal(d.k, want["k"])
        eig = np.array([complex(*z) for z in want["closed_loop_eigenvalues"]])
        np.testing.assert_array_equal(d.closed_loop_eigenvalues, eig)
        assert d.riccati_residual == want["riccati_residual"]
        if extra:
            np.testing.assert_array_equal(d.a_d, want["a_d"])
            np.testing.assert_array_equal(d.closed_loop_magnitudes, want["closed_loop_magnitudes"])


def test_lqr_against_scipy() -> None:
    d = twbr.lqr("rigid_twbr", weights_input={"tau_l": 0.5})
    q, r = np.diag(d.q_weights), np.diag(d.r_weights)
    x = scipy.linalg.solve_continuous_are(d.a, d.b, q, r)
    np.testing.assert_allclose(d.k, np.linalg.solve(r, d.b.T @ x), rtol=1e-8, atol=1e-10)
    dd = twbr.lqr("rigid_twbr", dt=0.01)
    assert dd.a_d is not None and dd.b_d is not None
    xd = scipy.linalg.solve_discrete_are(
        dd.a_d, dd.b_d, np.diag(dd.q_weights), np.diag(dd.r_weights)
    )
    bd, ad = dd.b_d, dd.a_d
    kd = np.linalg.solve(np.diag(dd.r_weights) + bd.T @ xd @ bd, bd.T @ xd @ ad)
    np.testing.assert_allclose(dd.k, kd, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(dd.a_d, scipy.linalg.expm(dd.a * 0.01), rtol=1e-10, atol=1e-12)
    with pytest.raises(ValueError, match="no inputs"):
        twbr.lqr("double_pendulum", {"q": [0.0, 0.0], "qr_dot": [0.0, 0.0]})


def test_kalman_equals_twbr_kalman(cli: Cli) -> None:
    measure = ["theta_b1", "theta_b1_dot", "r0_dot", "alpha_dot"]
    noise = {"theta_b1": 0.002, "theta_b1_dot": 0.01, "r0_dot": 0.05, "alpha_dot": 0.05}
    want = cli(
        "kalman",
        "--trimmed",
        "--dt",
        "0.005",
        "--measure",
        ",".join(measure),
        *[f"--sensor-noise={k}={v}" for k, v in noise.items()],
    )
    k = twbr.kalman("flexible_twbr", 0.005, measure, sensor_noise=noise)
    assert k.measured == want["measured"]
    for field in ("a_d", "c", "m", "l", "p", "p_filtered", "estimator_magnitudes"):
        np.testing.assert_array_equal(getattr(k, field), np.array(want[field]), err_msg=field)
    with pytest.raises(ValueError, match="sensor"):
        twbr.kalman("flexible_twbr", 0.005, ["theta_b1"])


def test_simulate_errors() -> None:
    m = twbr.Model("double_pendulum")
    with pytest.raises(ValueError, match="unknown method 'rk5'"):
        m.simulate(method="rk5")
    with pytest.raises(ValueError, match="rtol and atol apply to method dopri5 and sdirk4 only"):
        m.simulate(method="rk4", rtol=1e-6)
    with pytest.raises(ValueError, match="scenario fall needs"):
        m.simulate(scenario="fall")
    with pytest.raises(ValueError, match="x0 needs 4 numbers"):
        m.simulate([0.0, 0.0])
    with pytest.raises(ValueError, match="give controls"):
        m.rollout(np.zeros(4), dt=0.01)
