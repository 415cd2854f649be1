"""The derivation against the equations the paper prints in Section 3 (not the appendix)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import sympy as sp  # type: ignore[import-untyped]

from twbr_derive.lagrange import angular_velocity, potential_energy
from twbr_derive.loader import ModelSource
from twbr_derive.routh import velocity_map
from twbr_derive.symbolic import simplify_entry, to_sympy


def _sym(model_source: ModelSource, expr: ca.SX) -> sp.Matrix:
    mdl = model_source.model
    qs = mdl.coordinates + mdl.velocities + mdl.parameters
    return to_sympy(expr, [x.symbol for x in qs], [x.name for x in qs]).applyfunc(simplify_entry)


def test_velocity_map_equals_the_printed_s_of_20(flexible: ModelSource) -> None:
    """S(q) computed from A (17) and q̇r (22) is exactly the printed (20)."""
    s_t = _sym(flexible, velocity_map(flexible.model))
    a, r, l_b1 = sp.symbols("alpha r_w l_b1", real=True)
    printed_s = sp.Matrix(
        [
            [sp.cos(a), sp.sin(a), 0, 0, 0, 1 / r, 1 / r],
            [0, 0, 1, 0, 0, l_b1 / (2 * r), -l_b1 / (2 * r)],
            [0, 0, 0, 1, 0, 0, 0],
            [0, 0, 0, 0, 1, 0, 0],
        ]
    )
    assert sp.simplify(s_t - printed_s.T) == sp.zeros(7, 4)


def test_gravity_equals_the_printed_10(flexible: ModelSource) -> None:
    """U^G = Σ m g z over the bodies equals (10) as printed."""
    mdl = flexible.model
    spring = [u for _, u in mdl.potentials]
    u_g = _sym(flexible, potential_energy(mdl) - sum(spring, ca.SX(0)))[0, 0]
    m1, m2, g, h1, h2, t1, t2 = sp.symbols("m_b1 m_b2 g h_b1 h_b2 theta_b1 theta_b2", real=True)
    printed = m1 * g * h1 / 2 * sp.cos(t1) + m2 * g * (h1 * sp.cos(t1) + h2 / 2 * sp.cos(t2))
    assert sp.simplify(u_g - printed) == 0


def test_angular_velocity_is_the_printed_6_up_to_the_x_sign(flexible: ModelSource) -> None:
    """ω of R = Rz(α)Ry(θ) is [−α̇ sθ, θ̇, α̇ cθ]; (6) prints +α̇ sθ, which T cannot see."""
    mdl = flexible.model
    body1 = mdl.bodies[0]
    w = _sym(flexible, angular_velocity(body1, mdl.q(), mdl.q_dot()))
    t, ad, td = sp.symbols("theta_b1 alpha_dot theta_b1_dot", real=True)
    assert sp.simplify(w - sp.Matrix([-ad * sp.sin(t), td, ad * sp.cos(t)])) == sp.zeros(3, 1)


def test_omega_from_rotation_matches_the_matrix_definition(rigid: ModelSource) -> None:
    """skew(ω) = Rᵀ Ṙ, numerically, for every body of a model."""
    mdl = rigid.model
    q, qd = mdl.q(), mdl.q_dot()
    rng = np.random.default_rng(0)
    from twbr_derive.model import elementary_rotation

    for body in mdl.bodies:
        r = ca.SX.eye(3)
        for axis, angle in body.rotations:
            r = r @ elementary_rotation(axis, angle)
        r_dot = ca.reshape(ca.jtimes(ca.vec(r), q, qd), 3, 3)
        fn = ca.Function("w", [q, qd], [r.T @ r_dot, angular_velocity(body, q, qd)])
        for _ in range(10):
            skew, w = (np.array(x) for x in fn(rng.uniform(-3, 3, 6), rng.uniform(-2, 2, 6)))
            assert np.allclose([skew[2, 1], skew[0, 2], skew[1, 0]], w.ravel(), atol=1e-12)
