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

A real robot's log (each option independent of the others; without them the record is
the one above, byte for byte):

* ``--channels NAME,…``: the logged channels instead of every state: states, and the
  wheel encoders ``enc_l`` = φ_l − θ_b1, ``enc_r`` = φ_r − θ_b1 (the wheel's angle
  relative to the chassis that carries the encoder), with σ on angles and encoders and
  10·σ on rates, drawn independently of the controller's noise;
* ``--gyro-bias B``: a constant offset of B rad/s on the logged ``theta_b1_dot`` (the
  chassis gyro's pitch axis), which the controller does not see;
* ``--every NAME=K,…``: channel NAME is logged only at every K-th sample (a multi-rate
  log: its other cells are empty);
* ``--controller-rate R``: the discrete controller runs at R Hz (a multiple of ``--rate``,
  its LQR designed for that period), each of its samples with its own sensor noise, while
  the log keeps one sample in R/rate: the logged torque is the one applied from the
  sample instant, and the torque changes R/rate − 1 times before the next row (a logger
  slower than the controller); with ``--log-control`` the log has a row at every
  controller sample instead, the channels' cells empty but at the sampling rate's rows
  (the torques logged as applied, the sensors at their own rate);
* ``--turn A``: a differential chirp of ±A N·m (left +, right −, 0.1 → 1 Hz) on top of
  the common one, so the robot turns and the yaw inertia shows in the record.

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
TURN_HZ = (0.1, 1.0)
ENCODERS = {"enc_l": "phi_l", "enc_r": "phi_r"}  # the encoder on the chassis: φ − θ_b1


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
    channels: list[str] | None = None,
    gyro_bias: float = 0.0,
    every: dict[str, int] | None = None,
    turn: float = 0.0,
    controller_rate: float | None = None,
    log_control: bool = False,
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
    sub = 1
    if controller_rate is not None:
        sub = round(controller_rate / rate)
        if continuous or sub < 1 or abs(sub * rate - controller_rate) > 1e-9 * controller_rate:
            raise SystemExit(
                "independent_record: --controller-rate needs the discrete controller and a "
                "whole multiple of --rate"
            )
    k, idx, x_star, tau_star = lqr_gain(Plant(kn, p_design), names, dt / sub, continuous)
    plant = Plant(kn, p_true)
    rng = np.random.default_rng(seed)
    nq = len(kn.coordinates)
    scale = np.array([sigma] * nq + [10 * sigma] * (len(names) - nq))
    x = x_star.copy()
    x[names.index("theta_b1")] += 0.02
    n = round(seconds * rate)
    f0, f1 = CHIRP_HZ
    logged = list(names) if channels is None else channels
    every = every or {}
    for c in [*logged, *every]:
        if c not in names and c not in ENCODERS:
            raise SystemExit(
                f"independent_record: unknown channel '{c}'; expected any of "
                f"{', '.join([*names, *ENCODERS])}"
            )
    if any(c not in logged for c in every):
        raise SystemExit("independent_record: --every names a channel that is not logged")
    if gyro_bias and "theta_b1_dot" not in logged:
        raise SystemExit("independent_record: --gyro-bias needs theta_b1_dot logged")
    rows = [",".join(["t", *logged, *inputs])]

    def law(t: float, s: Array) -> Array:
        """The torque of the controller acting on state ``s`` at time ``t``."""
        phase = 2 * math.pi * (f0 * t + (f1 - f0) * t * t / (2 * seconds))
        tau = tau_star - float(k @ (s - x_star)[idx]) + chirp * math.sin(phase)
        g0, g1 = TURN_HZ
        diff = turn * math.sin(2 * math.pi * (g0 * t + (g1 - g0) * t * t / (2 * seconds)))
        return np.array([tau + diff, tau - diff])

    def channel(c: str, x: Array, y: Array) -> float:
        """The logged value of channel ``c``: a state as the controller saw it, or an
        encoder (with its own noise draw)."""
        if c in ENCODERS:
            rel = x[names.index(ENCODERS[c])] - x[names.index("theta_b1")]
            return float(rel + rng.standard_normal() * sigma)
        return float(y[names.index(c)] + (gyro_bias if c == "theta_b1_dot" else 0.0))

    for i in range(n):
        t = i * dt
        y = x + rng.standard_normal(len(names)) * scale
        u = law(t, x if continuous else y)
        if channels is None and not gyro_bias and not every and not log_control:
            rows.append(",".join(repr(float(v)) for v in [t, *y, *u]))
        else:
            cells = [repr(channel(c, x, y)) if i % every.get(c, 1) == 0 else "" for c in logged]
            rows.append(",".join([repr(float(t)), *cells, *(repr(float(v)) for v in u)]))

        for j in range(sub):
            tj = t + j * dt / sub
            if j > 0:  # the controller's own sample between two rows of the log
                u = law(tj, x + rng.standard_normal(len(names)) * scale)
                if log_control:
                    empty = [""] * len(logged)
                    rows.append(",".join([repr(float(tj)), *empty, *(repr(float(v)) for v in u)]))

            def rhs(tt: float, s: Array, held: Array = u) -> Array:
                """ẋ under the continuous law, or the sample's torque held."""
                return plant.rate(s, law(tt, s) if continuous else held)

            sol = solve_ivp(
                rhs,
                (tj, tj + dt / sub),
                x,
                method="DOP853",
                rtol=1e-10,
                atol=1e-12,
            )
            if not sol.success:
                raise SystemExit(
                    f"independent_record: integration failed at t = {tj}: {sol.message}"
                )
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
    ap.add_argument(
        "--channels",
        help="the logged channels, comma-separated: states, enc_l, enc_r (default: every state)",
    )
    ap.add_argument(
        "--gyro-bias", type=float, default=0.0, help="offset of the logged theta_b1_dot, rad/s"
    )
    ap.add_argument(
        "--every", default="", help="NAME=K,…: channel NAME logged at every K-th sample only"
    )
    ap.add_argument("--turn", type=float, default=0.0, help="differential chirp amplitude, N·m")
    ap.add_argument(
        "--controller-rate",
        type=float,
        default=None,
        help="the discrete controller's rate, Hz (a multiple of --rate; default: --rate)",
    )
    ap.add_argument(
        "--log-control",
        action="store_true",
        help="with --controller-rate: a row (torques only) at every controller sample",
    )
    a = ap.parse_args(argv)
    if not (a.rate > 0 and a.seconds > 0 and a.sigma >= 0 and math.isfinite(a.chirp)):
        ap.error("--rate and --seconds must be positive, --sigma non-negative")
    if not (math.isfinite(a.gyro_bias) and math.isfinite(a.turn)):
        ap.error("--gyro-bias and --turn must be finite")
    every: dict[str, int] = {}
    for item in filter(None, a.every.split(",")):
        name, _, k = item.partition("=")
        if not k.isdigit() or int(k) < 1:
            ap.error(f"--every {item}: expected NAME=K with K a positive integer")
        every[name] = int(k)
    channels = a.channels.split(",") if a.channels else None
    result = record(
        a.rate,
        a.sigma,
        a.seconds,
        a.seed,
        a.chirp,
        a.out,
        a.controller,
        channels,
        a.gyro_bias,
        every,
        a.turn,
        a.controller_rate,
        a.log_control,
    )
    json.dump(result, sys.stdout)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
