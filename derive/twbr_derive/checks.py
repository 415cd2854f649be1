"""Self-checks that stop a regen when a derivation is wrong — and never when it is right.

At random states, parameters and inputs (some with every coordinate a multiple of π/2, where
chains of rotations have their singularities):

* m(q) symmetric, and positive definite *relative to its conditioning*: a sample where m is
  singular within round-off (a coordinate singularity, e.g. two axes of an Euler chain
  aligned) is counted and reported, not failed; m singular at most samples fails;
* T(q, Sᵀq̇r) = ½ q̇rᵀ m q̇r (26);
* the power balance of (24) in a form that needs no solve with m:
  ∂(T+U)/∂q · q̇ + q̇ᵀ ∂D/∂q̇ + q̇rᵀ f = 0 with q̇ = Sᵀ q̇r;
* the input power (30): q̇rᵀ SE u = (Sᵀq̇r)ᵀ E u.

Why the last three are the energy balance. Lagrange's equations (19) satisfy, for any q̈ —
not only the one the dynamics choose — q̇ᵀ(M q̈ + V) = d/dt(T + U) + q̇ᵀ ∂D/∂q̇ (T quadratic
in q̇). With q̇ = Sᵀq̇r and q̈ = Sᵀa + Ṡᵀq̇r for an arbitrary a this reads

    d/dt(T + U)|_{q̈r = a} + P_D = q̇rᵀ (m a − f)        for every a,

whose a-free part is the power balance above and whose a-linear part is ∂T/∂q̇r = m q̇r, i.e.
(T being quadratic in q̇r) T = ½ q̇rᵀ m q̇r. With a = m⁻¹(f + SE u) it becomes the familiar
d/dt(T + U) = q̇rᵀ SE u − P_D, but checking it that way needs a solve with m, whose round-off
near a singular m is then mistaken for an error. Every identity here is a sum of products;
its residual is judged relative to the sum of their absolute values.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .model import Model, ModelError
from .routh import Reduced

SAMPLES = 200
EDGE_EVERY = 10  # every 10th sample has coordinates at multiples of π/2
TOLERANCE = 1e-9  # relative to the sum of the absolute values of an identity's terms
POWER_TOLERANCE = TOLERANCE
SYMMETRY_TOLERANCE = 1e-10  # relative to max |m|
SINGULAR = 1e-12  # |λmin| / λmax below this is a singular m within round-off
MAX_SINGULAR_FRACTION = 0.25


@dataclass(frozen=True)
class CheckReport:
    """What the self-checks measured (printed by the regen)."""

    samples: int
    min_mass_eigenvalue: float  # smallest λmin over the samples where m is regular
    max_asymmetry: float
    max_power_residual: float  # the largest relative residual of the three identities
    singular_samples: int = 0  # samples at a coordinate singularity (m singular), skipped
    singular_example: str = ""  # one of them, q = […]

    def summary(self) -> str:
        """One line for the regen's output."""
        text = (
            f"m symmetric (max asymmetry {self.max_asymmetry:.1e}), positive definite (min "
            f"eigenvalue {self.min_mass_eigenvalue:.3g}), energy identities (max relative "
            f"residual {self.max_power_residual:.1e})"
        )
        if self.singular_samples:
            text += (
                f"; m singular at {self.singular_samples} of {self.samples} samples, a "
                f"coordinate singularity (e.g. {self.singular_example}), not counted for "
                "definiteness"
            )
        return text


def random_parameters(model: Model, rng: np.random.Generator) -> np.ndarray:
    """Defaults scaled by independent random factors in [0.3, 3] (signs kept)."""
    d = np.array([p.default for p in model.parameters], dtype=float)
    return d * rng.uniform(0.3, 3.0, d.shape)


def random_state(model: Model, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    n, k, _, _ = model.sizes()
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-2.0, 2.0, k)


def edge_state(model: Model, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Every coordinate a multiple of π/2 (where Euler chains align their axes)."""
    n, k, _, _ = model.sizes()
    return rng.integers(-2, 3, n) * (np.pi / 2), rng.uniform(-2.0, 2.0, k)


@dataclass(frozen=True)
class Identities:
    """The residuals and term sizes of the three identities at one sample."""

    kinetic: tuple[float, float]
    power: tuple[float, float]
    inputs: tuple[float, float]

    def worst(self) -> tuple[str, float]:
        rel = {k: abs(r) / max(s, 1e-300) for k, (r, s) in self.__dict__.items()}
        name = max(rel, key=lambda k: rel[k])
        return name, rel[name]


class _Evaluator:
    """CasADi functions of the checked quantities at (q, q̇r, u, p)."""

    def __init__(self, model: Model, red: Reduced) -> None:
        q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
        q_dot = red.velocity_map @ qr  # (21)
        energy = red.kinetic + red.potential
        grad = ca.gradient(energy, q) * q_dot  # ∂(T+U)/∂q_j · q̇_j, term by term
        quad = 0.5 * (qr @ qr.T) * red.mass_matrix  # ½ q̇r_i m_ij q̇r_j
        f_terms = qr * red.forces
        se_terms = (qr @ u.T) * red.input_matrix if u.shape[0] else ca.SX(0, 1)
        e_terms = (q_dot @ u.T) * model.e() if u.shape[0] else ca.SX(0, 1)
        self.fn = ca.Function(
            "checks",
            [q, qr, u, p],
            [
                red.mass_matrix,
                red.kinetic,
                ca.densify(quad),
                ca.densify(grad),
                red.dissipated_power,
                ca.densify(f_terms),
                ca.densify(se_terms),
                ca.densify(e_terms),
            ],
        )

    def mass(self, q: np.ndarray, qr: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
        return np.array(self.fn(q, qr, u, p)[0])

    def identities(self, q: np.ndarray, qr: np.ndarray, u: np.ndarray, p: np.ndarray) -> Identities:
        _, t, quad, grad, pd, ft, st, et = (np.array(x) for x in self.fn(q, qr, u, p))
        t0, pd0 = float(t.item()), float(pd.item())
        kinetic = (t0 - float(quad.sum()), abs(t0) + float(np.abs(quad).sum()))
        power = (
            float(grad.sum()) + pd0 + float(ft.sum()),
            float(np.abs(grad).sum()) + abs(pd0) + float(np.abs(ft).sum()),
        )
        inputs = (float(st.sum() - et.sum()), float(np.abs(st).sum() + np.abs(et).sum()))
        return Identities(kinetic, power, inputs)


def _suspects(
    model: Model,
    ev: _Evaluator,
    which: str,
    qv: np.ndarray,
    qrv: np.ndarray,
    uv: np.ndarray,
    pv: np.ndarray,
) -> list[str]:
    """The entries along which alone (or in pairs, for m) the failing identity fails."""
    k = len(model.quasi_velocities)

    def fails(qr: np.ndarray) -> bool:
        r, s = getattr(ev.identities(qv, qr, uv, pv), which)
        return bool(abs(r) > TOLERANCE * max(s, 1e-300))

    def only(*idx: int) -> np.ndarray:
        v = np.zeros(k)
        for i in idx:
            v[i] = qrv[i] if qrv[i] != 0 else 1.0
        return v

    out = []
    for i, qr in enumerate(model.quasi_velocities):
        if fails(only(i)):
            out.append(
                f"m{i + 1}{i + 1}"
                if which == "kinetic"
                else f"{qr.name} (f{i + 1})"
                if which == "power"
                else f"{qr.name} (se{i + 1})"
            )
    if which == "kinetic":
        for i in range(k):
            for j in range(i + 1, k):
                diagonal_ok = f"m{i + 1}{i + 1}" not in out and f"m{j + 1}{j + 1}" not in out
                if diagonal_ok and fails(only(i, j)):
                    out.append(f"m{i + 1}{j + 1}")
    return out


def self_check(model: Model, red: Reduced, rng: np.random.Generator) -> CheckReport:
    """Runs every check; raises ModelError naming what failed and where."""
    ev = _Evaluator(model, red)
    n_u = len(model.inputs)
    min_eig, max_asym, max_res = np.inf, 0.0, 0.0
    singular: list[str] = []
    for i in range(SAMPLES):
        pv = (
            np.array([x.default for x in model.parameters], dtype=float)
            if i == 0
            else random_parameters(model, rng)
        )
        qv, qrv = (
            edge_state(model, rng) if i % EDGE_EVERY == EDGE_EVERY - 1 else random_state(model, rng)
        )
        uv = rng.uniform(-5, 5, n_u)
        where = f"q = {qv.tolist()}, params = {pv.tolist()}"
        m = ev.mass(qv, qrv, uv, pv)
        if not np.all(np.isfinite(m)):
            raise ModelError(model.name, "mass matrix m", f"not finite at {where}")
        size = float(np.abs(m).max())
        asym = float(np.abs(m - m.T).max()) / max(size, 1e-300)
        if asym > SYMMETRY_TOLERANCE:
            raise ModelError(
                model.name, "mass matrix m", f"not symmetric (by {asym:.3g} relative) at {where}"
            )
        eig = np.linalg.eigvalsh(0.5 * (m + m.T))
        ratio = float(eig[0]) / max(float(eig[-1]), 1e-300)
        if eig[-1] <= 0 or ratio < -SINGULAR:
            raise ModelError(
                model.name,
                "mass matrix m",
                f"not positive definite (λmin = {eig[0]:.3g}, λmax = {eig[-1]:.3g}) at {where}",
            )
        if ratio <= SINGULAR:
            singular.append(f"q = {np.round(qv, 6).tolist()}")
        else:
            min_eig = min(min_eig, float(eig[0]))
        ids = ev.identities(qv, qrv, uv, pv)
        which, rel = ids.worst()
        if rel > TOLERANCE:
            suspects = _suspects(model, ev, which, qv, qrv, uv, pv)
            state = f"{where}, qr_dot = {qrv.tolist()}, u = {uv.tolist()}"
            along = ", ".join(suspects) or "no single quasi-velocity"
            if which == "kinetic":
                raise ModelError(
                    model.name,
                    "mass matrix m",
                    f"T ≠ ½ q̇rᵀ·m·q̇r (relative error {rel:.3g}) at {state}; it fails along "
                    f"{along}: check those entries of m",
                )
            if which == "inputs":
                raise ModelError(
                    model.name,
                    "input matrix SE",
                    f"q̇rᵀ·SE·u ≠ q̇ᵀ·E·u (relative error {rel:.3g}) at {state}; it fails "
                    f"along {along}",
                )
            raise ModelError(
                model.name,
                "power balance",
                f"∂(T+U)/∂q·q̇ + q̇ᵀ∂D/∂q̇ + q̇rᵀ·f ≠ 0 (relative error {rel:.3g}) at {state}; "
                f"it fails along {along}: check those rows of f",
            )
        max_asym, max_res = max(max_asym, asym), max(max_res, rel)
    if len(singular) > MAX_SINGULAR_FRACTION * SAMPLES:
        raise ModelError(
            model.name,
            "mass matrix m",
            f"singular, so not positive definite, at {len(singular)} of {SAMPLES} samples "
            f"(λmin/λmax within round-off of "
            f"0, e.g. at {singular[0]}): some quasi-velocity moves no mass or inertia",
        )
    return CheckReport(
        SAMPLES, float(min_eig), max_asym, max_res, len(singular), singular[0] if singular else ""
    )
