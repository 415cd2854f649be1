"""A closed-loop record of Hominid 1 from a simulator that shares nothing with twbr's.

The data of docs/identification.md's acceptance test: `twbr identify` must recover k, c and
the two pitch inertias from a record that twbr did not produce. Everything here is
independent of twbr's derivation, generated code and controller:

* **the plant**: Kane's equations of ``kane_reference`` (sympy.physics.mechanics, nothing
  of ``twbr_derive``), with the "true" parameters: the model's defaults (read from the IR,
  the numbers of Table 1 and the geometric inertias) with k, c, j_b1yy, j_b2yy scaled
  (``--truth``);
* **the integrator**: scipy's DOP853 at rtol 1e-10, atol 1e-12, restarted at each sample
  (the torque is held between samples, as a digital controller's command);
* **the controller**: a discrete LQR designed here, at the defaults, on the pitch
  subsystem (θ_b1, θ_b2, ṙ0, θ̇_b1, θ̇_b2) of the Kane model linearised by central
  differences about rest (the trunk trimmed against the wheels' roll friction, found by
  ``scipy.optimize.root``), discretised by the matrix exponential (zero-order hold)
  and solved by ``scipy.linalg.solve_discrete_are``; the same torque on both wheels, so
  the robot drives straight, plus a chirp of ``--chirp`` N·m from 0.2 to 4 Hz;
* **the sensors**: Gaussian noise of σ rad on every coordinate and 10·σ rad/s on every
  quasi-velocity, and the controller acts on the noisy values.

With ``--controller continuous`` the controller is instead the continuous-time LQR of the
same linearisation (``scipy.linalg.solve_continuous_are``, Q = I, R = 1) acting on the
true state at every instant (an analogue loop), plus the chirp: the torque varies between
samples, and the CSV logs it at the sample instants. The noise is then on the record only.

The CSV has the header of ``twbr simulate`` (t, the coordinates, the quasi-velocities, the
inputs). The truth goes to stdout as JSON: ``{"truth": {name: value}, "samples": n}``.

    PYTHONPATH=derive derive/.venv/bin/python -m twbr_compare.independent_record \
        --out rec.csv --rate 100 --sigma 1e-4 --seconds 10 --seed 1
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import scipy.linalg  # type: ignore[import-untyped]
import scipy.optimize  # type: ignore[import-untyped]
from scipy.integrate import solve_ivp  # type: ignore[import-untyped]

from .kane_reference import FLEXIBLE, Array, KaneNumeric, kane_model

ROOT = Path(__file__).resolve().parents[2]
IR = ROOT / "crates" / "twbr-model" / "ir" / "flexible_twbr.json"
TRUTH = {"k": 1.3, "c": 0.7, "j_b1yy": 1.25, "j_b2yy": 0.8}
DESIGN_STATES = ("theta_b1", "theta_b2", "r0_dot", "theta_b1_dot", "theta_b2_dot")
CHIRP_HZ = (0.2, 4.0)


class Plant:
    """ẋ = [Sᵀ(q) q̇r, m⁻¹(f + SE τ)] of the Kane model at parameters ``p``."""

    def __init__(self, kn: KaneNumeric, p: Array) -> None:
        self.kn, self.p = kn, p
        self.nq = len(kn.coordinates)

    def rate(self, x: Array, tau: Array) -> Array:
        q, qr = x[: self.nq], x[self.nq :]
        red = self.kn.reduced(q, qr, self.p, tau)
        return np.concatenate([red.s_t @ qr, np.linalg.solve(red.mass, red.forcing)])


def trim(plant: Plant, names: list[str]) -> tuple[Array, float]:
    """Rest with the trunk tilted so that gravity balances the wheels' roll friction:
    the pitches θ_b1, θ_b2 and the torque τ* on both wheels with q̈r = 0 at q̇r = 0."""
    nx = len(names)
    pitch = [names.index("theta_b1"), names.index("theta_b2")]
    accel = [names.index(s) for s in ("r0_dot", "theta_b1_dot", "theta_b2_dot")]

    def at(z: Array) -> tuple[Array, Array]:
        x = np.zeros(nx)
        x[pitch] = z[:2]
        return x, np.array([z[2], z[2]])

    sol = scipy.optimize.root(lambda z: plant.rate(*at(z))[accel], np.zeros(3), tol=1e-14)
    x, tau = at(sol.x)
    if not sol.success or np.abs(plant.rate(x, tau)).max() > 1e-10:
        raise SystemExit(f"independent_record: no trim at rest ({sol.message})")
    return x, float(sol.x[2])


def lqr_gain(
    plant: Plant, names: list[str], dt: float, continuous: bool = False
) -> tuple[Array, list[int], Array, float]:
    """The discrete (or, with ``continuous``, continuous-time) LQR gain (Q = I, R = 1) of
    the pitch subsystem with one torque on both wheels, from central differences of the
    plant about the trimmed rest; and the trim."""
    x0, tau_star = trim(plant, names)
    nx = len(names)
    tau0 = np.array([tau_star, tau_star])
    h = 1e-6
    a = np.column_stack(
        [
            (plant.rate(x0 + h * e, tau0) - plant.rate(x0 - h * e, tau0)) / (2 * h)
            for e in np.eye(nx)
        ]
    )
    both = np.ones(2)
    b = (plant.rate(x0, tau0 + h * both) - plant.rate(x0, tau0 - h * both)) / (2 * h)
    idx = [names.index(s) for s in DESIGN_STATES]
    ad, bd = a[np.ix_(idx, idx)], b[idx].reshape(-1, 1)
    n = len(idx)
    if continuous:
        pc = scipy.linalg.solve_continuous_are(ad, bd, np.eye(n), np.eye(1))
        kc = (bd.T @ pc).reshape(-1)
        if np.linalg.eigvals(ad - bd @ kc.reshape(1, -1)).real.max() >= 0.0:
            raise SystemExit("independent_record: the designed loop is not stable")
        return kc, idx, x0, tau_star
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n:] = ad * dt, bd * dt
    zoh = scipy.linalg.expm(block)
    phi, gamma = zoh[:n, :n], zoh[:n, n:]
    q, r = np.eye(n), np.eye(1)
    pm = scipy.linalg.solve_discrete_are(phi, gamma, q, r)
    k = np.linalg.solve(r + gamma.T @ pm @ gamma, gamma.T @ pm @ phi)
    if np.abs(np.linalg.eigvals(phi - gamma @ k)).max() >= 1.0:
        raise SystemExit("independent_record: the designed loop is not stable")
    return k.reshape(-1), idx, x0, tau_star


def record(
    rate: float,
    sigma: float,
    seconds: float,
    seed: int,
    chirp: float,
    out: Path,
    controller: str = "discrete",
) -> dict:
    ir = json.loads(IR.read_text())
    names = [c["name"] for c in ir["coordinates"]] + [c["name"] for c in ir["quasi_velocities"]]
    inputs = [c["name"] for c in ir["inputs"]]
    defaults = {p["name"]: float(p["default"]) for p in ir["parameters"]}
    truth = {n: defaults[n] * f for n, f in TRUTH.items()}
    kn = KaneNumeric.of(kane_model(FLEXIBLE))
    if kn.coordinates + kn.speeds != names:
        raise SystemExit(
            f"independent_record: Kane's states {kn.coordinates + kn.speeds} != {names}"
        )
    p_design = np.array([defaults[n] for n in kn.parameters])
    p_true = np.array([truth.get(n, defaults[n]) for n in kn.parameters])
    dt = 1.0 / rate
    continuous = controller == "continuous"
    k, idx, x_star, tau_star = lqr_gain(Plant(kn, p_design), names, dt, continuous)
    plant = Plant(kn, p_true)
    rng = np.random.default_rng(seed)
    nq = len(kn.coordinates)
    scale = np.array([sigma] * nq + [10 * sigma] * (len(names) - nq))
    x = x_star.copy()
    x[names.index("theta_b1")] += 0.02
    n = round(seconds * rate)
    f0, f1 = CHIRP_HZ
    rows = [",".join(["t", *names, *inputs])]

    def law(t: float, s: Array) -> Array:
        """The torque of the controller acting on state ``s`` at time ``t``."""
        phase = 2 * math.pi * (f0 * t + (f1 - f0) * t * t / (2 * seconds))
        tau = tau_star - float(k @ (s - x_star)[idx]) + chirp * math.sin(phase)
        return np.array([tau, tau])

    for i in range(n):
        t = i * dt
        y = x + rng.standard_normal(len(names)) * scale
        u = law(t, x if continuous else y)
        rows.append(",".join(repr(float(v)) for v in [t, *y, *u]))

        def rhs(tt: float, s: Array, held: Array = u) -> Array:
            """ẋ under the continuous law, or the sample's torque held."""
            return plant.rate(s, law(tt, s) if continuous else held)

        sol = solve_ivp(
            rhs,
            (t, t + dt),
            x,
            method="DOP853",
            rtol=1e-10,
            atol=1e-12,
        )
        if not sol.success:
            raise SystemExit(f"independent_record: integration failed at t = {t}: {sol.message}")
        x = sol.y[:, -1]
        if np.abs(x[idx[:2]]).max() > 1.0:
            raise SystemExit(f"independent_record: the robot fell at t = {t}")
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text("\n".join(rows) + "\n")
    tmp.replace(out)
    return {"truth": truth, "samples": n}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True, help="the CSV to write")
    ap.add_argument("--rate", type=float, default=100.0, help="sample rate, Hz")
    ap.add_argument("--sigma", type=float, default=1e-4, help="noise σ on the angles, rad")
    ap.add_argument("--seconds", type=float, default=10.0, help="length of the record, s")
    ap.add_argument("--seed", type=int, default=1, help="seed of the noise")
    ap.add_argument("--chirp", type=float, default=0.4, help="chirp amplitude, N·m")
    ap.add_argument(
        "--controller",
        choices=("discrete", "continuous"),
        default="discrete",
        help="discrete LQR on the noisy samples, torque held (default), or continuous-time "
        "LQR on the true state, torque varying between samples",
    )
    a = ap.parse_args(argv)
    if not (a.rate > 0 and a.seconds > 0 and a.sigma >= 0 and math.isfinite(a.chirp)):
        ap.error("--rate and --seconds must be positive, --sigma non-negative")
    json.dump(record(a.rate, a.sigma, a.seconds, a.seed, a.chirp, a.out, a.controller), sys.stdout)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
