"""Forward dynamics by the articulated-body recursion along a kinematic tree, O(bodies).

A model whose bodies name their ``parent`` (``Model.body(..., parent=...)``) gets a
second derivation of its forward dynamics q̈r(q, q̇r, u), besides m⁻¹(f + SE u) of Routh's
equations (24): Featherstone's articulated-body algorithm in body coordinates, each body's
spatial velocity (ω, v) taken at its centroid in its own frame. Nothing about the tree is
typed in but the parents; the rest is read off the bodies:

* the bodies without a parent form the *base*; the quasi-velocities they move with are
  the base's own, K0 (for the twbr: r0_dot, alpha_dot, theta_b1_dot: the chassis and
  the wheels, whose spin the rolling constraints tie to r0_dot and alpha_dot);
* for a body b with parent p, ^bX_p is the rigid transform between their centroid frames,
  from the relative rotation R_bᵀR_p and position R_pᵀ(r_b − r_p) (expanded and
  shortened exactly, so the base's position and heading cancel out of it); the joint's
  motion is what is left of b's partial velocities, P_b − ^bX_p P_p, and it must be one
  motion subspace s_b(q) times one rate ż_b = q̇r_k + Σ z_j q̇r_j, where k is b's own
  quasi-velocity and the z_j are constants on ancestors' quasi-velocities (θ̇_b3 − θ̇_b2 for
  a relative pitch joint). This is checked at random states; a body that is not so is a
  ModelError naming it.

The recursion (Featherstone, Rigid Body Dynamics Algorithms, Table 7.1), with the joint
rates ż = Z q̇r (Z unit triangular in tree order):

1. out to the leaves: v_b = X_b v_p + s_b ż_b, c_b = Ẋ_b v_p + ṡ_b ż_b (time derivatives
   along q̇ = Sᵀq̇r (21)), p_b = v_b ×* I_b v_b;
2. back to the base: U = I^A s, D = sᵀU, u = τ − sᵀp^A, and the parent gets
   Xᵀ(I^A − U Uᵀ/D) X and Xᵀ(p^A + I^a c + U u/D);
3. at the base, H q̈_K0 = τ_K0 − Σ P_βᵀ(I^A_β b_β + p^A_β) with H = Σ P_βᵀ I^A_β P_β over the
   base bodies β (P_β their partial velocities, b_β = Ṗ_β q̇r), solved by LDLᵀ;
4. out again: a = X a_p + c, z̈ = (u − Uᵀa)/D, a += s z̈; q̈r from z̈ through Z.

τ = Z⁻ᵀ Q, where Q = −S(∂U/∂q + ∂D/∂q̇) + SE u are the applied generalized forces of the
potentials (10)–(11), the dissipation (15) and the inputs (16). The pivots (each D and
the base's LDLᵀ pivots) are all positive exactly when m is positive definite (a block
LDLᵀ of m in the coordinates ż, congruent to m), so they are an output too.

The result is checked against Routh's equations at random states (backward error of
m q̈r = f + SE u, relative to the sizes of its terms).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

import casadi as ca
import numpy as np

from .checks import random_parameters, random_state
from .lagrange import Lagrange, angular_velocity
from .model import Body, Model, ModelError, chain_rotation
from .routh import Reduced

Simplify = Callable[[str, ca.SX], ca.SX]
"""An exact expansion and shortening of a small expression (``pipeline._simplified``)."""


def _skew(r: ca.SX) -> ca.SX:
    return ca.vertcat(
        ca.horzcat(0, -r[2], r[1]),
        ca.horzcat(r[2], 0, -r[0]),
        ca.horzcat(-r[1], r[0], 0),
    )


def _crm(v: ca.SX) -> ca.SX:
    """v× on motion vectors (ω, v)."""
    w, l = _skew(v[0:3]), _skew(v[3:6])
    return ca.vertcat(ca.horzcat(w, ca.SX.zeros(3, 3)), ca.horzcat(l, w))


def _crf(v: ca.SX) -> ca.SX:
    """v×* on force vectors (n, f): −(v×)ᵀ."""
    return -_crm(v).T


def _symmetric(n: int, entry: Callable[[int, int], ca.SX]) -> ca.SX:
    """The symmetric n×n matrix of ``entry(i, j)`` for i ≥ j, each computed once."""
    out = ca.SX.zeros(n, n)
    for i in range(n):
        for j in range(i + 1):
            out[i, j] = out[j, i] = entry(i, j)
    return out


def _minus_outer(a: ca.SX, x: ca.SX, y: ca.SX) -> ca.SX:
    """A − x yᵀ for a symmetric A and parallel x, y, symmetric by construction."""
    return _symmetric(a.shape[0], lambda i, j: a[i, j] - x[i] * y[j])


def _congruence(x: ca.SX, a: ca.SX) -> ca.SX:
    """Xᵀ A X for a symmetric A, symmetric by construction."""
    t = a @ x
    return _symmetric(x.shape[1], lambda i, j: ca.dot(x[:, i], t[:, j]))


def _relative_rotation(child: Body, parent: Body) -> ca.SX:
    """R_bᵀ R_p, the rotations both bodies start with (e.g. the heading) cancelled."""
    i = 0
    while (
        i < min(len(child.rotations), len(parent.rotations))
        and child.rotations[i][0] == parent.rotations[i][0]
        and ca.is_equal(child.rotations[i][1], parent.rotations[i][1], 20)
    ):
        i += 1
    return chain_rotation(child.rotations[i:]).T @ chain_rotation(parent.rotations[i:])


@dataclass
class _Joint:
    """A tree body's joint: its own quasi-velocity and the rate ż = Σ z_j q̇r_j."""

    body: int
    parent: int
    own: int
    z: dict[int, Fraction]


@dataclass(frozen=True)
class ForwardDynamics:
    """q̈r(q, q̇r, u) by the recursion, and the pivots that are positive iff m is."""

    qr_ddot: ca.SX  # k×1
    pivots: ca.SX  # (k)×1


def _partial_velocities(model: Model, s_t: ca.SX) -> list[ca.SX]:
    """P_b (6×k): (ω, v) of each body's centroid in its frame = P_b q̇r."""
    q, qd, qr = model.q(), model.q_dot(), model.qr_dot()
    qd_of_qr = s_t @ qr
    out = []
    for b in model.bodies:
        r = chain_rotation(b.rotations)
        w = angular_velocity(b, q, qd)
        v = r.T @ ca.jtimes(b.position, q, qd)
        twist = ca.substitute(ca.vertcat(w, v), qd, qd_of_qr)
        out.append(ca.jacobian(twist, qr))
    return out


def _rational(x: float) -> Fraction | None:
    f = Fraction(x).limit_denominator(64)
    return f if abs(float(f) - x) <= 1e-9 * max(1.0, abs(x)) else None


def _joints(
    model: Model,
    parents: list[int | None],
    p_fns: ca.Function,
    x_fns: ca.Function,
    rng: np.random.Generator,
) -> tuple[list[int], list[_Joint]]:
    """K0 and each tree body's joint, read off P_b − X_b P_p at random states."""
    n_b = len(model.bodies)
    _, k, _, _ = model.sizes()
    samples = []
    for _ in range(4):
        qv, _ = random_state(model, rng)
        pv = random_parameters(model, rng)
        ps = [np.array(x) for x in p_fns(qv, pv)]
        xs = [np.array(x) for x in x_fns(qv, pv)]
        samples.append((ps, xs))

    def nonzero(cols: list[np.ndarray]) -> list[int]:
        scale = max(1.0, max(float(np.abs(c).max()) for c in cols))
        return [j for j in range(k) if any(np.abs(c[:, j]).max() > 1e-12 * scale for c in cols)]

    k0 = sorted(
        {j for b in range(n_b) if parents[b] is None for j in nonzero([s[0][b] for s in samples])}
    )
    owner: dict[int, int] = {j: -1 for j in k0}
    ancestors: dict[int, set[int]] = {}
    joints: list[_Joint] = []
    for b in range(n_b):
        parent = parents[b]
        if parent is None:
            continue
        name = model.bodies[b].name
        d = [s[0][b] - s[1][b] @ s[0][parent] for s in samples]
        cols = nonzero(d)
        up = set(k0) | ancestors.get(parent, set())
        own = [j for j in cols if j not in up]
        if len(own) != 1:
            raise ModelError(
                model.name,
                f"body {name}",
                f"its motion relative to its parent {model.bodies[parent].name} moves "
                f"{len(own)} quasi-velocities of its own ({[model.quasi_velocities[j].name for j in own]}); "
                "a tree joint needs exactly one",
            )
        if own[0] in owner:
            raise ModelError(
                model.name,
                f"body {name}",
                f"quasi-velocity {model.quasi_velocities[own[0]].name} is already another joint's",
            )
        z: dict[int, Fraction] = {}
        for j in cols:
            ratios = []
            for di in d:
                s_col = di[:, own[0]]
                ratio = float(s_col @ di[:, j]) / float(s_col @ s_col)
                if np.abs(di[:, j] - ratio * s_col).max() > 1e-9 * max(1.0, np.abs(di).max()):
                    raise ModelError(
                        model.name,
                        f"body {name}",
                        "its motion relative to its parent is not one joint motion: the "
                        f"columns of {model.quasi_velocities[own[0]].name} and "
                        f"{model.quasi_velocities[j].name} are not parallel",
                    )
                ratios.append(ratio)
            exact = _rational(ratios[0])
            if exact is None or any(abs(r - float(exact)) > 1e-9 for r in ratios):
                raise ModelError(
                    model.name,
                    f"body {name}",
                    f"its joint rate does not combine {model.quasi_velocities[j].name} with "
                    f"a constant coefficient (seen {ratios[:2]})",
                )
            z[j] = exact
        owner[own[0]] = b
        ancestors[b] = up | {own[0]}
        joints.append(_Joint(b, parent, own[0], z))
    if len(owner) != k:
        missing = [model.quasi_velocities[j].name for j in range(k) if j not in owner]
        raise ModelError(
            model.name,
            "body parents",
            f"the tree's joints and base do not move every quasi-velocity (not: {missing})",
        )
    return k0, joints


def _ldl_solve(h: ca.SX, rhs: ca.SX) -> tuple[ca.SX, list[ca.SX]]:
    """h x = rhs by an unrolled LDLᵀ of the small symmetric h; its pivots."""
    n = h.shape[0]
    lo = [[ca.SX(0)] * n for _ in range(n)]
    d: list[ca.SX] = []
    for j in range(n):
        dj = h[j, j] - sum((lo[j][i] * lo[j][i] * d[i] for i in range(j)), ca.SX(0))
        d.append(dj)
        for i in range(j + 1, n):
            lij = h[i, j] - sum((lo[i][t] * lo[j][t] * d[t] for t in range(j)), ca.SX(0))
            lo[i][j] = lij / dj
    y: list[ca.SX] = []
    for i in range(n):
        y.append(rhs[i] - sum((lo[i][t] * y[t] for t in range(i)), ca.SX(0)))
    x: list[ca.SX] = [ca.SX(0)] * n
    for i in reversed(range(n)):
        x[i] = y[i] / d[i] - sum((lo[t][i] * x[t] for t in range(i + 1, n)), ca.SX(0))
    return ca.vertcat(*x), d


def forward_dynamics(
    model: Model,
    lg: Lagrange,
    final: Reduced,
    simplify: Simplify,
    rng: np.random.Generator,
) -> ForwardDynamics | None:
    """The articulated-body forward dynamics of a model with a tree, else None.

    ``simplify(name, expr)`` returns an exactly expanded and shortened form of ``expr``.
    """
    names = [b.name for b in model.bodies]
    parents = [None if b.parent is None else names.index(b.parent) for b in model.bodies]
    if all(p is None for p in parents):
        return None
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    qd = model.q_dot()
    s_t = final.velocity_map
    qd_of_qr = s_t @ qr
    bodies = model.bodies
    n_b = len(bodies)

    pv = _partial_velocities(model, s_t)
    xs: list[ca.SX] = []
    for b in range(n_b):
        parent = parents[b]
        if parent is None:
            xs.append(ca.SX.zeros(6, 6))
            continue
        e = simplify(f"E/{names[b]}", _relative_rotation(bodies[b], bodies[parent]))
        rp = chain_rotation(bodies[parent].rotations)
        r = simplify(f"r/{names[b]}", rp.T @ (bodies[b].position - bodies[parent].position))
        xs.append(ca.vertcat(ca.horzcat(e, ca.SX.zeros(3, 3)), ca.horzcat(-e @ _skew(r), e)))
    p_fn = ca.Function("P", [q, p], pv)
    x_fn = ca.Function("X", [q, p], xs)
    k0, joints = _joints(model, parents, p_fn, x_fn, rng)
    _, k, _, _ = model.sizes()

    # Applied generalized forces Q = −S(∂U/∂q + ∂D/∂q̇) + SE u, and τ = Z⁻ᵀQ.
    grad_d = ca.substitute(ca.gradient(lg.dissipation, qd), qd, qd_of_qr)
    applied = -s_t.T @ (ca.gradient(lg.potential, q) + grad_d) + final.input_matrix @ u
    tau: dict[int, ca.SX] = {j: applied[j] for j in range(k)}
    for jt in reversed(joints):  # Zᵀτ = Q, leaves first
        own = tau[jt.own] / float(jt.z[jt.own])
        tau[jt.own] = own
        for j, zj in jt.z.items():
            if j != jt.own:
                tau[j] = tau[j] - float(zj) * own

    # Pass 1: velocities and bias accelerations, base to leaves.
    inertia = [ca.diag(ca.vertcat(*b.inertia, b.mass, b.mass, b.mass)) for b in bodies]
    vel: dict[int, ca.SX] = {}
    bias: dict[int, ca.SX] = {}
    subspace: dict[int, ca.SX] = {}
    base_p: dict[int, ca.SX] = {}
    for b in range(n_b):
        if parents[b] is None:
            pb = simplify(f"P/{names[b]}", pv[b][:, k0])
            base_p[b] = pb
            vel[b] = pb @ qr[k0]
            bias[b] = ca.jtimes(vel[b], q, qd_of_qr)
    for jt in joints:
        b, par = jt.body, jt.parent
        s_b = simplify(f"s/{names[b]}", pv[b][:, jt.own])
        subspace[b] = s_b
        rate = sum((float(zj) * qr[j] for j, zj in jt.z.items()), ca.SX(0))
        vp = vel[par]
        x_b = xs[b]
        vel[b] = x_b @ vp + s_b * rate
        x_dot = ca.reshape(ca.jtimes(ca.vec(x_b), q, qd_of_qr), 6, 6)
        bias[b] = x_dot @ vp + ca.jtimes(s_b, q, qd_of_qr) * rate
    ia = list(inertia)
    pa: list[ca.SX] = []
    for b in range(n_b):
        pa.append(_crf(vel[b]) @ inertia[b] @ vel[b])

    # Pass 2: articulated inertias and biases, leaves to base.
    big_u: dict[int, ca.SX] = {}
    big_d: dict[int, ca.SX] = {}
    small_u: dict[int, ca.SX] = {}
    inv: dict[int, ca.SX] = {}
    for jt in reversed(joints):
        b, par = jt.body, jt.parent
        s_b = subspace[b]
        ub = ia[b] @ s_b
        db = (s_b.T @ ub)[0, 0]
        inv_d = 1 / db
        uu = tau[jt.own] - (s_b.T @ pa[b])[0, 0]
        big_u[b], big_d[b], small_u[b], inv[b] = ub, db, uu, inv_d
        ub_d = ub * inv_d
        i_a = _minus_outer(ia[b], ub_d, ub)
        p_a = pa[b] + i_a @ bias[b] + ub_d * uu
        ia[par] = ia[par] + _congruence(xs[b], i_a)
        pa[par] = pa[par] + xs[b].T @ p_a

    # Pass 3: the base, then accelerations out to the leaves.
    h = ca.SX.zeros(len(k0), len(k0))
    rhs = ca.vertcat(*[tau[j] for j in k0])
    for b, pb in base_p.items():
        h = h + _congruence(pb, ia[b])
        rhs = rhs - pb.T @ (ia[b] @ bias[b] + pa[b])
    base_acc, base_pivots = _ldl_solve(h, rhs)
    acc: dict[int, ca.SX] = {}
    qdd: dict[int, ca.SX] = {j: base_acc[i] for i, j in enumerate(k0)}
    for b, pb in base_p.items():
        acc[b] = pb @ base_acc + bias[b]
    for jt in joints:
        b, par = jt.body, jt.parent
        a = xs[b] @ acc[par] + bias[b]
        zdd = (small_u[b] - (big_u[b].T @ a)[0, 0]) * inv[b]
        acc[b] = a + subspace[b] * zdd
        own = zdd
        for j, zj in jt.z.items():
            if j != jt.own:
                own = own - float(zj) * qdd[j]
        qdd[jt.own] = own / float(jt.z[jt.own])
    qr_ddot = ca.vertcat(*[qdd[j] for j in range(k)])
    pivots = ca.vertcat(*base_pivots, *[big_d[jt.body] for jt in joints])
    result = ForwardDynamics(qr_ddot, pivots)
    _check(model, final, result, rng)
    return result


def _check(model: Model, final: Reduced, fd: ForwardDynamics, rng: np.random.Generator) -> None:
    """m q̈r = f + SE u at random states, to rounding relative to the terms' sizes."""
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    fn = ca.Function(
        "fd_check",
        [q, qr, u, p],
        [fd.qr_ddot, fd.pivots, final.mass_matrix, final.forces + final.input_matrix @ u],
    )
    for _ in range(30):
        qv, qrv = random_state(model, rng)
        uv = rng.uniform(-5, 5, u.shape[0])
        pv = random_parameters(model, rng)
        a, piv, m, r = (np.array(x) for x in fn(qv, qrv, uv, pv))
        ma = m @ a
        scale = float(np.abs(m).max() * np.abs(a).max() + np.abs(r).max())
        err = float(np.abs(ma - r).max())
        if not np.all(np.isfinite(a)) or err > 1e-10 * scale or not np.all(piv > 0):
            raise ModelError(
                model.name,
                "forward dynamics",
                f"the articulated-body recursion disagrees with Routh's equations "
                f"(|m q̈r − f − SE u| = {err:.3g} against terms of {scale:.3g}, pivots "
                f"{'positive' if np.all(piv > 0) else 'not all positive'}) at q = "
                f"{np.round(qv, 3).tolist()}",
            )
