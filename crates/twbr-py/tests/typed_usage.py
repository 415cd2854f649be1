"""A user's script: test_typed_usage.py checks it with `mypy --strict` against the
package's stubs, and runs it."""

import numpy as np
import numpy.typing as npt

import twbr


def pitch_response(name: str, pitch: str, tilt: float) -> npt.NDArray[np.float64]:
    m = twbr.Model(name)
    d: twbr.Lqr = twbr.lqr(m, dt=0.01, weights_state={pitch: 10.0})
    x0 = np.repeat(d.x_star[None, :], 3, axis=0)
    x0[:, m.state_names.index(pitch)] += tilt * np.arange(3)
    states = m.rollout(x0, None, 0.01, steps=50, gain=d.gain, x_star=d.x_star, u_star=d.u_star)
    a, b = m.linearize(d.x_star, d.u_star)
    assert a.shape == (m.nx, m.nx) and b.shape == (m.nx, m.nu)
    e: dict[str, npt.NDArray[np.float64]] = m.energy(x0[:, : m.nq], x0[:, m.nq :])
    assert e["total"].shape == (3,)
    s: twbr.Simulation = m.simulate(d.x_star, u=d.u_star, t_end=0.05, dt=0.01)
    assert s.states.shape == (6, m.nx)
    t: twbr.Trim = twbr.trim(m, fix={"r0_dot": 0.2})
    assert t.residual < 1e-9
    try:
        m.mass_matrix(np.zeros(m.nq + 1))
    except ValueError as err:
        assert "needs" in str(err)
    return states[:, -1, :]


if __name__ == "__main__":
    print(pitch_response("flexible_twbr", "theta_b1", 0.02))
