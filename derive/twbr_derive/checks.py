"""Self-checks that stop a regen when a derivation is wrong.

* m(q) symmetric positive definite at random states and parameters;
* the power balance d/dt(T + U) = q̇rᵀ SE u − q̇ᵀ ∂D/∂q̇ at random states and inputs, an
  identity every correct derivation of (24) satisfies (the constraint forces do no work).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .model import Model, ModelError
from .routh import Reduced

SAMPLES = 200
POWER_TOLERANCE = 1e-9


@dataclass(frozen=True)
class CheckReport:
    """What the self-checks measured (printed by the regen, recorded in the IR)."""

    samples: int
    min_mass_eigenvalue: float
    max_asymmetry: float
    max_power_residual: float  # relative to the largest power term of the sample


def random_parameters(model: Model, rng: np.random.Generator) -> np.ndarray:
    """Defaults scaled by independent random factors in [0.3, 3] (signs kept)."""
    d = np.array([p.default for p in model.parameters], dtype=float)
    return d * rng.uniform(0.3, 3.0, d.shape)


def random_state(model: Model, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    n, k, _, _ = model.sizes()
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-2.0, 2.0, k)


def _power_residual(
    fn: ca.Function, qv: np.ndarray, qrv: np.ndarray, uv: np.ndarray, pv: np.ndarray
) -> float:
    """|d/dt(T+U) − (q̇rᵀ SE u − P_D)| relative to the largest of those terms."""
    m, f, se, _, _, _ = (np.array(x) for x in fn(qv, qrv, uv, pv, np.zeros(qrv.shape[0])))
    acc = np.linalg.solve(m, f.ravel() + se @ uv)
    de, sup, diss = (float(x) for x in fn(qv, qrv, uv, pv, acc)[3:6])
    return abs(de - (sup - diss)) / max(abs(de), abs(sup), abs(diss), 1e-300)


def _suspect_entries(
    model: Model,
    fn: ca.Function,
    qv: np.ndarray,
    qrv: np.ndarray,
    uv: np.ndarray,
    pv: np.ndarray,
) -> list[str]:
    """The quasi-velocities along which alone the balance fails (row i of f and m)."""
    out = []
    for i, qr in enumerate(model.quasi_velocities):
        only = np.zeros_like(qrv)
        only[i] = qrv[i] if qrv[i] != 0 else 1.0
        if _power_residual(fn, qv, only, uv, pv) > POWER_TOLERANCE:
            out.append(f"{qr.name} (f{i + 1})")
    return out


def self_check(model: Model, red: Reduced, rng: np.random.Generator) -> CheckReport:
    """Runs both checks; raises ModelError naming what failed and where."""
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    energy = red.kinetic + red.potential
    q_dot = red.velocity_map @ qr
    # d/dt E along a motion: ∂E/∂q · q̇ + ∂E/∂q̇r · q̈r, with q̈r from (24).
    qr_ddot = ca.SX.sym("qr_ddot", qr.shape[0])
    de_dt = ca.jtimes(energy, q, q_dot) + ca.jtimes(energy, qr, qr_ddot)
    supplied = qr.T @ red.input_matrix @ u
    fn = ca.Function(
        "check",
        [q, qr, u, p, qr_ddot],
        [red.mass_matrix, red.forces, red.input_matrix, de_dt, supplied, red.dissipated_power],
    )
    min_eig, max_asym, max_res = np.inf, 0.0, 0.0
    for i in range(SAMPLES):
        pv = (
            np.array([x.default for x in model.parameters])
            if i == 0
            else random_parameters(model, rng)
        )
        qv, qrv = random_state(model, rng)
        uv = rng.uniform(-5, 5, u.shape[0])
        m = np.array(fn(qv, qrv, uv, pv, np.zeros(qr.shape[0]))[0])
        where = f"q = {qv.tolist()}, params = {pv.tolist()}"
        asym = float(np.abs(m - m.T).max() / max(1.0, np.abs(m).max()))
        if asym > 1e-12:
            raise ModelError(
                model.name, "mass matrix m", f"not symmetric (by {asym:.3g}) at {where}"
            )
        eig = float(np.linalg.eigvalsh(0.5 * (m + m.T)).min())
        if not np.all(np.isfinite(m)) or eig <= 1e-12 * max(1.0, float(np.abs(m).max())):
            raise ModelError(
                model.name, "mass matrix m", f"not positive definite (λmin = {eig:.3g}) at {where}"
            )
        rel = _power_residual(fn, qv, qrv, uv, pv)
        if rel > POWER_TOLERANCE:
            suspects = _suspect_entries(model, fn, qv, qrv, uv, pv)
            raise ModelError(
                model.name,
                "power balance",
                f"d/dt(T+U) ≠ q̇rᵀ·SE·u − dissipated power (relative error {rel:.3g}) at "
                f"{where}, qr_dot = {qrv.tolist()}, u = {uv.tolist()}; it fails along "
                f"{', '.join(suspects) or 'no single quasi-velocity'}: check those rows of "
                "f and m",
            )
        min_eig, max_asym, max_res = min(min_eig, eig), max(max_asym, asym), max(max_res, rel)
    return CheckReport(SAMPLES, min_eig, max_asym, max_res)
