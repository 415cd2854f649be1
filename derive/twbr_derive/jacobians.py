"""Exact Jacobians for the linearization, by CasADi AD on the final expressions.

With the residual of the dynamics (24)

    r(q, q̇r, q̈r, u) = f(q, q̇r) + SE(q)·u − m(q)·q̈r

the state equation ẋ = [Sᵀ(q)q̇r, q̈r] of x = [q, q̇r] has, at q̈r = m⁻¹(f + SE·u),

    ∂q̈r/∂q = m⁻¹ ∂r/∂q,   ∂q̈r/∂q̇r = m⁻¹ ∂r/∂q̇r,   ∂q̈r/∂u = m⁻¹ SE,

since r = 0 along the solution (implicit function theorem). The tapes below give
∂r/∂q, ∂r/∂q̇r and ∂(Sᵀq̇r)/∂q; the generated code combines them with one Cholesky
factorisation of m.

The tape `parameter_jacobian` gives ∂r/∂p, for parameter identification and the
sensitivity of a design: along a solution, ∂q̈r/∂p = m⁻¹ ∂r/∂p by the same argument,
and an equation-error or output-error fit needs exactly this matrix.

AD's entries of ∂r/∂q and ∂r/∂q̇r repeat, for every entry, the sums that the chain rule
runs through; :func:`shortened` differentiates r's expanded polynomials term by term and
rebuilds the entries as m and f are (shorten.py), which halves the residual Jacobian of a
32-rod chain, and keeps that form only where its tape is the shorter and it equals AD's
at random points.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from .angles import AngleBasis
from .checks import random_parameters, random_state
from .model import Model
from .routh import Reduced
from .shorten import shorten_matrix
from .tape import build_tape, operation_count
from .trigpoly import ExpansionTooLarge, NotPolynomial, Ring, from_casadi

Jacobians = tuple[ca.SX, dict[str, ca.SX]]
"""The symbol q̈r the residual is taken at, and dr_dq, dr_dqr, dqdot_dq, dr_dp."""


def jacobians(model: Model, final: Reduced) -> Jacobians:
    """∂r/∂q, ∂r/∂q̇r, ∂(Sᵀq̇r)/∂q and ∂r/∂p by CasADi AD, with the q̈r symbol of r."""
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    _, k, n_u, _ = model.sizes()
    qr_ddot = ca.SX.sym("qr_ddot", k)
    forcing = ca.SX(final.forces)
    if n_u > 0:
        forcing = forcing + ca.mtimes(final.input_matrix, u)
    residual = forcing - ca.mtimes(final.mass_matrix, qr_ddot)
    velocity = ca.mtimes(final.velocity_map, qr)
    return qr_ddot, {
        "dr_dq": ca.jacobian(residual, q),
        "dr_dqr": ca.jacobian(residual, qr),
        "dqdot_dq": ca.jacobian(velocity, q),
        "dr_dp": ca.jacobian(residual, p),
    }


# An expansion of ∂r/∂q or ∂r/∂q̇r is given up (AD's form kept) when an intermediate
# polynomial passes this many terms: the 32-rod chain's largest stay far below it, a
# spatial arm's products of rotations may not.
MAX_TERMS = 20_000


def _residual_tape(model: Model, qr_ddot: ca.SX, dr_dq: ca.SX, dr_dqr: ca.SX) -> dict[str, Any]:
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    return build_tape(
        "residual_jacobian",
        [("q", q), ("qr_dot", qr), ("qr_ddot", qr_ddot), ("u", u), ("p", p)],
        [("dr_dq", dr_dq), ("dr_dqr", dr_dqr)],
    )


def _agree(
    model: Model, qr_ddot: ca.SX, ad: list[ca.SX], short: list[ca.SX], rng: np.random.Generator
) -> bool:
    """Whether the shortened Jacobians equal AD's at random points: each entry to 1e-9 of
    the largest of its row and 1 (an entry is a sum whose terms have its row's size)."""
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    fn = ca.Function("jac_cmp", [q, qr, qr_ddot, u, p], [*ad, *short])
    for _ in range(20):
        qv, qrv = random_state(model, rng)
        args = (
            qv,
            qrv,
            rng.uniform(-5, 5, qr_ddot.shape[0]),
            rng.uniform(-5, 5, u.shape[0]),
            random_parameters(model, rng),
        )
        out = [np.array(x) for x in fn(*args)]
        for a, b in zip(out[: len(ad)], out[len(ad) :], strict=True):
            if a.size == 0:
                continue
            scale = 1.0 + np.abs(a).max(axis=1, keepdims=True)
            if not (np.abs(a - b) / scale).max() <= 1e-9:
                return False
    return True


def shortened(
    model: Model,
    final: Reduced,
    basis: AngleBasis,
    given: Jacobians,
    rng: np.random.Generator,
) -> Jacobians:
    """``given`` with ∂r/∂q and ∂r/∂q̇r rebuilt short: r = f + SE·u − m·q̈r of ``final``
    expanded in sin/cos of the angles of ``basis`` (q̈r a state variable like q̇r),
    differentiated term by term (:meth:`.trigpoly.Ring.gradient`) and rebuilt as m and f are
    (:func:`.shorten.shorten_matrix`); kept where the expansion stays under
    :data:`MAX_TERMS`, the result's tape is shorter than AD's and it equals AD's at random
    points, else ``given`` as it is."""
    qr_ddot, jac = given
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    n, k, n_u, _ = model.sizes()
    syms = [
        *(q[i] for i in range(n)),
        *(qr[i] for i in range(k)),
        *(u[i] for i in range(n_u)),
        *(qr_ddot[i] for i in range(k)),
        *(p[i] for i in range(p.shape[0])),
    ]
    ring = Ring(len(syms), n, n + k + n_u + k, basis)
    residual = ca.SX(final.forces) - ca.mtimes(final.mass_matrix, qr_ddot)
    if n_u > 0:
        residual = residual + ca.mtimes(final.input_matrix, u)
    fn = ca.Function("residual", [ca.vertcat(*syms)], [ca.densify(residual)])
    try:
        r = from_casadi(ring, fn, MAX_TERMS)[0]
        # ∂r_i/∂q_j (symbol j) and ∂r_i/∂q̇r_j (symbol n + j), column-major as
        # shorten_matrix takes them.
        grads = [ring.gradient(r_i, range(n + k)) for r_i in r]
        dr_dq = [grads[i][j] for j in range(n) for i in range(k)]
        dr_dqr = [grads[i][n + j] for j in range(k) for i in range(k)]
    except (ExpansionTooLarge, NotPolynomial):
        return given
    # State variables first only: the other order was the longer on every model here
    # (a 19-segment trunk's ∂r/∂q: 8 895 against 9 260) and costs as much again.
    short = [
        shorten_matrix(ring, syms, dr_dq, (k, n), orders=(True,)),
        shorten_matrix(ring, syms, dr_dqr, (k, k), orders=(True,)),
    ]
    ad = [jac["dr_dq"], jac["dr_dqr"]]
    ops = [operation_count(_residual_tape(model, qr_ddot, *x)) for x in (ad, short)]
    if ops[1] >= ops[0] or not _agree(model, qr_ddot, ad, short, rng):
        return given
    return qr_ddot, {**jac, "dr_dq": short[0], "dr_dqr": short[1]}


def jacobian_tapes(
    model: Model, final: Reduced, given: Jacobians | None = None
) -> list[dict[str, Any]]:
    """IR functions `residual_jacobian`, `velocity_jacobian` and `parameter_jacobian` of a
    derived model (of ``given`` Jacobians when there are, else by :func:`jacobians`)."""
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    qr_ddot, jac = given if given is not None else jacobians(model, final)
    return [
        _residual_tape(model, qr_ddot, jac["dr_dq"], jac["dr_dqr"]),
        build_tape(
            "velocity_jacobian",
            [("q", q), ("qr_dot", qr), ("p", p)],
            [("dqdot_dq", jac["dqdot_dq"])],
        ),
        build_tape(
            "parameter_jacobian",
            [("q", q), ("qr_dot", qr), ("qr_ddot", qr_ddot), ("u", u), ("p", p)],
            [("dr_dp", jac["dr_dp"])],
        ),
    ]


__all__ = ["MAX_TERMS", "Jacobians", "jacobian_tapes", "jacobians", "shortened"]
