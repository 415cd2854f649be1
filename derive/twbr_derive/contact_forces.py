"""Contact forces of the rolling discs: the IR's ``contact`` and function ``contact_problem``.

The wheels' heights and leans are fixed by the geometry, not coordinates, so the forces
that hold the discs on the ground never appear in the reduced equations (24). They are
the Lagrange multipliers of constraints eliminated from the start; to bring them back,
six *perturbation coordinates* ξ = (δx, δy, δz, ρx, ρy, ρz) lift the whole system off the
ground by a rigid motion about a reference point c(q), the contact point of the first
disc (close to the contacts, for conditioning):

    r_j → c + R_ξ (r_j − c) + δ,    R_j → R_ξ R_j,    R_ξ = Rz(ρz) Ry(ρy) Rx(ρx).

Lagrange's equations (13) in q_a = (q, ξ), evaluated along ξ ≡ 0, have the residual

    R_a(q, q̇, q̈, u) = d/dt ∂T/∂q̇_a − ∂T/∂q_a + ∂U/∂q_a + ∂D/∂q̇_a − E_a u = Σ_i J_iᵀ F_i

by virtual work, where J_i = ∂v_Pi/∂q̇_a is the Jacobian of the velocity of disc i's
material point at its contact point P_i, and F_i = N_i e_z + L_i f_i + T_i l_i is the
force of the ground on the disc there (normal N up, longitudinal L along the heading f,
lateral T along l = e_z × f, the directions of :func:`contact.contact_frame`). The
springs U^E and the dissipation D depend on q and q̇ only, and E_a = [E; 0]: the inputs
are taken as internal (a motor torque between two bodies does no work in a rigid motion
of the whole system). With q̇ = Sᵀ q̇r (21) and q̈ = Sᵀ q̈r + Ṡᵀ q̇r the tape gives

* ``jt``, (n+6) × 3nd: columns J_iᵀ e_z, J_iᵀ f_i, J_iᵀ l_i of every disc i, so that
  R_a = jt · (N_1, L_1, T_1, N_2, …);
* ``residual``, (n+6) × 1: R_a at (q, q̇r, q̈r, u, p).

The six ξ rows are the Newton–Euler equations of the whole system (force, and moment
about c); the q rows repeat the rolling rows' multipliers. The system is consistent for
a q̈r of the dynamics and overdetermined; its least-squares solution, and the rule for the
statically indeterminate part (two discs on one rigid axle share their lateral force),
are in ``twbr_model::contact``. :func:`check` solves it at random states here.

A typed A that disagrees with the discs (``Model.rolling_mismatch``) has no such forces:
the IR's ``contact`` then gives the reason and no tape.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import casadi as ca
import numpy as np

from .checks import random_parameters, random_state
from .contact import contact_frame
from .lagrange import angular_velocity
from .model import (
    AXES,
    Body,
    Model,
    ModelError,
    RollingDisc,
    chain_rotation,
    elementary_rotation,
)
from .routh import Reduced
from .tape import build_tape

PERTURBATIONS = 6
CHECK_SAMPLES = 20
CONSISTENCY_TOLERANCE = 1e-9
RANK_TOLERANCE = 1e-9


@dataclasses.dataclass(frozen=True)
class ContactProblem:
    """G = ``jt`` and R_a = ``residual`` of the module docstring, and the symbols of q̈r."""

    jt: ca.SX
    residual: ca.SX
    qr_ddot: ca.SX


def _lifted(body: Body, c: ca.SX, xi: ca.SX) -> Body:
    """The body moved by the rigid motion ξ about c."""
    rot = (
        elementary_rotation("z", xi[5])
        @ elementary_rotation("y", xi[4])
        @ elementary_rotation("x", xi[3])
    )
    position = c + rot @ (body.position - c) + xi[0:3]
    rotations = (("z", xi[5]), ("y", xi[4]), ("x", xi[3]), *body.rotations)
    return dataclasses.replace(body, position=position, rotations=rotations)


def _axle_unit(disc: RollingDisc) -> ca.SX:
    e = ca.SX.zeros(3, 1)
    e[AXES.index(disc.axle)] = 1
    return e


def disc_order(model: Model) -> list[RollingDisc]:
    """The rolling discs in body order (the order of ``body_poses``' contacts)."""
    return [d for b in model.bodies for d in model.rolling_discs if d.body == b.name]


def contact_problem(model: Model, final: Reduced) -> ContactProblem:
    """G and R_a of the module docstring, in (q, q̇r, q̈r, u, p)."""
    q, qd, qr, u = model.q(), model.q_dot(), model.qr_dot(), model.u()
    n, k, n_u, _ = model.sizes()
    xi = ca.SX.sym("xi", PERTURBATIONS)
    xi_dot = ca.SX.sym("xi_dot", PERTURBATIONS)
    qa, qda = ca.vertcat(q, xi), ca.vertcat(qd, xi_dot)
    discs = disc_order(model)
    frames = [contact_frame(model, d) for d in discs]
    c = frames[0][0]
    lifted = {b.name: _lifted(b, c, xi) for b in model.bodies}

    t = ca.SX(0)  # T (8)–(9) of the lifted system
    u_pot = ca.SX(0)  # U^G (10) of the lifted system; U^E (11) depends on q only
    for b in lifted.values():
        r_dot = ca.jtimes(b.position, qa, qda)
        omega = angular_velocity(b, qa, qda)
        t = (
            t
            + 0.5 * b.mass * ca.dot(r_dot, r_dot)
            + 0.5 * (omega.T @ ca.diag(ca.vertcat(*b.inertia)) @ omega)
        )
        if model.gravity_accel is not None:
            u_pot = u_pot + b.mass * model.gravity_accel * b.position[2]
    for _, expr in model.potentials:
        u_pot = u_pot + expr
    d = model.dissipation_function if model.dissipation_function is not None else ca.SX(0)

    qdd = ca.SX.sym("q_ddot", n)
    momentum = ca.gradient(t, qda)  # ∂T/∂q̇_a
    # d/dt ∂T/∂q̇_a along ξ ≡ 0 (ξ̇ = ξ̈ = 0): only the q and q̇ paths contribute.
    rate = ca.jacobian(momentum, q) @ qd + ca.jacobian(momentum, qd) @ qdd
    zeros = ca.SX.zeros(PERTURBATIONS, 1)
    generalized = ca.vertcat(ca.gradient(d, qd), zeros)
    if n_u > 0:
        generalized = generalized - ca.vertcat(model.e() @ u, zeros)
    residual = rate - ca.gradient(t, qa) + ca.gradient(u_pot, qa) + generalized  # (13)

    columns = []
    e_z = ca.DM([0, 0, 1])
    for disc, (point, heading, across) in zip(discs, frames):
        b = lifted[disc.body]
        omega = chain_rotation(b.rotations) @ angular_velocity(b, qa, qda)  # ω in {OXYZ}
        v_p = ca.jtimes(b.position, qa, qda) + ca.cross(omega, point - b.position)
        jac = ca.jacobian(v_p, qda)  # J_i, 3 × (n+6)
        spin = ca.jacobian(omega, qda).T @ (
            chain_rotation(b.rotations) @ _axle_unit(disc)
        )  # ∂(ω·a)/∂q̇_a
        columns += [jac.T @ e_z, jac.T @ heading, jac.T @ across, spin]
    jt = ca.horzcat(*columns)

    at_rest = [xi, xi_dot]
    zero = [ca.SX.zeros(PERTURBATIONS, 1)] * 2
    jt, residual = ca.substitute([jt, residual], at_rest, zero)
    jt = ca.substitute(jt, qd, ca.SX.zeros(n, 1))  # J is linear in q̇_a: no q̇ is left
    qr_ddot = ca.SX.sym("qr_ddot", k)
    s_t = final.velocity_map
    q_dot = s_t @ qr  # (21)
    q_ddot = s_t @ qr_ddot + ca.jtimes(q_dot, q, q_dot)  # q̈ = Sᵀ q̈r + Ṡᵀ q̇r
    residual = ca.substitute(ca.substitute(residual, qdd, q_ddot), qd, q_dot)
    return ContactProblem(ca.simplify(jt), residual, qr_ddot)


def _null_space(a: np.ndarray) -> np.ndarray:
    """An orthonormal basis (columns) of the null space of ``a`` (rank to 1e-9 of its norm)."""
    if a.shape[0] == 0:
        return np.eye(a.shape[1])
    _, s, vt = np.linalg.svd(a)
    rank = int(np.sum(s > RANK_TOLERANCE * max(float(s[0]), 1e-300))) if s.size else 0
    return vt[rank:].T


def staged_solve(g: np.ndarray, r: np.ndarray, n: int) -> np.ndarray:
    """The forces of ``twbr_model::contact`` without its split rule: the six Newton–Euler
    rows (ξ) exactly, then the q rows in least squares over what those leave free."""
    ge, re, gq, rq = g[n:], r[n:], g[:n], r[:n]
    f0 = np.linalg.pinv(ge) @ re
    free = _null_space(ge)
    if free.shape[1] == 0:
        return f0
    z = np.linalg.lstsq(gq @ free, rq - gq @ f0, rcond=None)[0]
    return f0 + free @ z


def check(model: Model, final: Reduced, problem: ContactProblem, rng: np.random.Generator) -> None:
    """At random states, inputs and parameters, with q̈r from the dynamics (24): the
    Newton–Euler rows are met to 1e-9 of their size, and the q rows miss by no more than
    the dissipative forces ∂D/∂q̇ (the model's rolling friction acts on the wheels' angles,
    not as a wrench of the ground; see the module docstring of ``twbr_model::contact``)."""
    q, qd, qr, u, p = model.q(), model.q_dot(), model.qr_dot(), model.u(), model.p()
    n = q.shape[0]
    fn = ca.Function(
        "contact_check",
        [q, qr, problem.qr_ddot, u, p],
        [problem.jt, problem.residual],
    )
    d = model.dissipation_function if model.dissipation_function is not None else ca.SX(0)
    dissipative = ca.substitute(ca.gradient(d, qd), qd, final.velocity_map @ qr)
    rhs = final.forces + (final.input_matrix @ u if u.shape[0] else 0)
    dyn = ca.Function("dyn", [q, qr, u, p], [final.mass_matrix, rhs, dissipative])
    for _ in range(CHECK_SAMPLES):
        qv, qrv = random_state(model, rng)
        uv = rng.uniform(-5, 5, u.shape[0])
        pv = random_parameters(model, rng)
        m, f, dv = (np.array(x) for x in dyn(qv, qrv, uv, pv))
        qrdd = np.linalg.solve(m, f)
        g, r = (np.array(x) for x in fn(qv, qrv, qrdd, uv, pv))
        r = r.ravel()
        forces = staged_solve(g, r, n)
        miss = g @ forces - r
        newton = float(np.linalg.norm(miss[n:]))
        scale = float(np.linalg.norm(r[n:])) + 1e-300
        allowed = float(np.linalg.norm(dv)) * (1 + 1e-9) + CONSISTENCY_TOLERANCE * scale
        problem_text = None
        if not np.isfinite(newton) or newton > CONSISTENCY_TOLERANCE * scale:
            problem_text = f"miss the Newton–Euler equations by {newton / scale:.3g} of their size"
        elif float(np.linalg.norm(miss[:n])) > allowed:
            problem_text = (
                f"miss Lagrange's equations by {float(np.linalg.norm(miss[:n])):.3g}, more than "
                f"the dissipative forces ({float(np.linalg.norm(dv)):.3g})"
            )
        if problem_text is not None:
            raise ModelError(
                model.name,
                "contact forces",
                f"the contact forces {problem_text} at q = {np.round(qv, 4).tolist()}",
            )


def contact_ir(
    model: Model, final: Reduced, rng: np.random.Generator
) -> tuple[dict[str, Any] | None, list[dict[str, Any]]]:
    """The IR's ``contact`` (None for a model without rolling discs) and its functions
    (``contact_problem``, or none when the contact is refused)."""
    if not model.rolling_discs:
        return None, []
    wheels = [d.body for d in disc_order(model)]
    if model.rolling_mismatch is not None:
        reason = (
            f"its typed constraints A disagree with its rolling discs: {model.rolling_mismatch}"
        )
        return {"wheels": wheels, "refused": reason}, []
    problem = contact_problem(model, final)
    check(model, final, problem, rng)
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    tape = build_tape(
        "contact_problem",
        [("q", q), ("qr_dot", qr), ("qr_ddot", problem.qr_ddot), ("u", u), ("p", p)],
        [("jt", problem.jt), ("residual", problem.residual)],
    )
    return {"wheels": wheels, "refused": None}, [tape]


__all__ = ["ContactProblem", "check", "contact_ir", "contact_problem", "staged_solve"]
