"""Energies and Lagrange's equations (8)–(15), (19): T, U, D → M(q), V(q, q̇)."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from .model import AXES, Body, Model, elementary_rotation


def _unit(axis: str) -> ca.SX:
    e = ca.SX.zeros(3, 1)
    e[AXES.index(axis)] = 1
    return e


def angular_velocity(body: Body, q: ca.SX, q_dot: ca.SX) -> ca.SX:
    """Body-frame angular velocity ω of R = R_1(a_1)…R_k(a_k) (6).

    ω = Σ_i (R_{i+1}…R_k)ᵀ e_i ȧ_i, exact without trigonometric simplification.
    """
    omega = ca.SX.zeros(3, 1)
    inner = ca.SX.eye(3)  # R_{i+1}…R_k, built from the innermost rotation outwards
    for axis, angle in reversed(body.rotations):
        rate = ca.jtimes(angle, q, q_dot)
        omega = omega + inner.T @ _unit(axis) * rate
        inner = elementary_rotation(axis, angle) @ inner
    return omega


def kinetic_energy(model: Model) -> ca.SX:
    """T (9): Σ over bodies of ½ ṙᵀ M ṙ + ½ ωᵀ J ω (8)."""
    q, qd = model.q(), model.q_dot()
    t = ca.SX(0)
    for b in model.bodies:
        r_dot = ca.jtimes(b.position, q, qd)
        omega = angular_velocity(b, q, qd)
        j = ca.diag(ca.vertcat(*b.inertia))
        t = t + 0.5 * b.mass * ca.dot(r_dot, r_dot) + 0.5 * (omega.T @ j @ omega)
    return t


def potential_energy(model: Model) -> ca.SX:
    """U = U^G + U^E (10)–(11): gravity Σ m g z over the bodies, plus declared potentials."""
    u = ca.SX(0)
    if model.gravity_accel is not None:
        for b in model.bodies:
            u = u + b.mass * model.gravity_accel * b.position[2]
    for _, expr in model.potentials:
        u = u + expr
    return u


def dissipation(model: Model) -> ca.SX:
    """D (15), zero when the model declares none."""
    return model.dissipation_function if model.dissipation_function is not None else ca.SX(0)


@dataclass(frozen=True)
class Lagrange:
    """The terms of (13) written as (19): M(q) q̈ + V(q, q̇) = E(q) u + Aᵀ(q) λ."""

    kinetic: ca.SX
    potential: ca.SX
    dissipation: ca.SX
    mass_matrix: ca.SX  # M(q) = ∂²T/∂q̇², n×n
    velocity_terms: ca.SX  # V(q, q̇), n×1


def lagrange(model: Model) -> Lagrange:
    """Applies d/dt(∂L/∂q̇) − ∂L/∂q + ∂D/∂q̇ (13) with L = T − U (14)."""
    q, qd = model.q(), model.q_dot()
    t, u, d = kinetic_energy(model), potential_energy(model), dissipation(model)
    dt_dqd = ca.gradient(t, qd)
    m = ca.jacobian(dt_dqd, qd)
    # d/dt(∂T/∂q̇) = M q̈ + (∂(∂T/∂q̇)/∂q) q̇; the M q̈ part is kept on the left of (19).
    v = ca.jacobian(dt_dqd, q) @ qd - ca.gradient(t, q) + ca.gradient(u, q) + ca.gradient(d, qd)
    return Lagrange(t, u, d, m, v)
