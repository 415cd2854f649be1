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
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from .model import Model
from .routh import Reduced
from .tape import build_tape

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


def jacobian_tapes(
    model: Model, final: Reduced, given: Jacobians | None = None
) -> list[dict[str, Any]]:
    """IR functions `residual_jacobian`, `velocity_jacobian` and `parameter_jacobian` of a
    derived model (of ``given`` Jacobians when there are, else by :func:`jacobians`)."""
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    qr_ddot, jac = given if given is not None else jacobians(model, final)
    return [
        build_tape(
            "residual_jacobian",
            [("q", q), ("qr_dot", qr), ("qr_ddot", qr_ddot), ("u", u), ("p", p)],
            [("dr_dq", jac["dr_dq"]), ("dr_dqr", jac["dr_dqr"])],
        ),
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


__all__ = ["Jacobians", "jacobian_tapes", "jacobians"]
