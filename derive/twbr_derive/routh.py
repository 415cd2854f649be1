"""Routh's elimination of the constraint forces (20)–(30).

S(q) is not typed in: Sᵀ(q) solves [A(q); B(q)] q̇ = [0; q̇r], where A q̇ = 0 are the
constraints (17)–(18) and q̇r = B(q) q̇ defines the independent quasi-velocities (22). Then
q̇ = Sᵀ q̇r (21), A Sᵀ = 0, and multiplying (19) by S removes λ:

    m(q) = S M Sᵀ                              (26)
    f(q, q̇r) = −S (M Ṡᵀ q̇r + V(q, Sᵀ q̇r))     (28)
    SE(q) = S E                                 (30)
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .lagrange import Lagrange
from .model import Model, ModelError


def block_solve(k: ca.SX, rhs: ca.SX) -> ca.SX:
    """Solves k x = rhs symbolically, block by block in block-triangular (BTF) order.

    Each diagonal block is inverted exactly by minors (no pivoting, no square roots), so a
    constraint system that is triangular up to small blocks gives short expressions. Raises ValueError when k is
    structurally singular.
    """
    n = k.shape[0]
    sp = k.sparsity()
    if ca.sprank(sp) < n:
        raise ValueError("structurally singular")
    nb, rowperm, colperm, rowblock, colblock, _, _ = sp.btf()
    x: list[ca.SX | None] = [None] * n
    blocks = [
        (rowperm[rowblock[b] : rowblock[b + 1]], colperm[colblock[b] : colblock[b + 1]])
        for b in range(nb)
    ]
    # The blocks are triangular: solve each once the unknowns it couples to are known.
    while blocks:
        for bi, (rows, cols) in enumerate(blocks):
            if len(rows) != len(cols):
                raise ValueError("structurally singular block")
            coupled = [j for j in range(n) if j not in cols and k[rows, j].nnz() > 0]
            if all(x[j] is not None for j in coupled):
                break
        else:
            raise ValueError("blocks are not triangular")
        r = rhs[rows, :]
        for j in coupled:
            xj = x[j]
            assert xj is not None  # ensured by the choice of the block
            r = r - k[rows, j] @ xj
        kb = k[rows, cols]
        sol = ca.inv_minor(kb) @ r if len(rows) > 1 else r / kb
        for i, c in enumerate(cols):
            x[c] = sol[i, :]
        del blocks[bi]
    return ca.vertcat(*[xi for xi in x if xi is not None])


@dataclass(frozen=True)
class Reduced:
    """The input-affine model (24)–(30) and what it is made of."""

    velocity_map: ca.SX  # Sᵀ(q), n×k (21)
    mass_matrix: ca.SX  # m(q), k×k (26)
    forces: ca.SX  # f(q, q̇r), k×1 (28)
    input_matrix: ca.SX  # SE(q), k×m (30)
    kinetic: ca.SX  # T(q, Sᵀ q̇r)
    potential: ca.SX  # U(q)
    dissipated_power: ca.SX  # q̇ᵀ ∂D/∂q̇ at q̇ = Sᵀ q̇r


def _constraint_rank_check(model: Model, a: ca.SX, stacked: ca.SX) -> None:
    """A of full row rank and [A; B] invertible at random states, else a ModelError."""
    q, p = model.q(), model.p()
    fn = ca.Function("ranks", [q, p], [a, stacked])
    defaults = np.array([x.default for x in model.parameters], dtype=float)
    rng = np.random.default_rng(1)
    for _ in range(20):
        qv = rng.uniform(-3, 3, q.shape[0])
        av, kv = (np.array(x) for x in fn(qv, defaults))
        if a.shape[0] and np.linalg.matrix_rank(av) < a.shape[0]:
            raise ModelError(
                model.name,
                "constraints A",
                f"rows are linearly dependent (rank {np.linalg.matrix_rank(av)} < "
                f"{a.shape[0]}) at q = {np.round(qv, 3).tolist()}",
            )
        if np.linalg.matrix_rank(kv) < kv.shape[0]:
            raise ModelError(
                model.name,
                "quasi-velocities",
                "together with the constraints A they do not determine every velocity q̇ "
                f"(the stacked matrix [A; B] is singular at q = {np.round(qv, 3).tolist()})",
            )


def velocity_map(model: Model) -> ca.SX:
    """Sᵀ(q), from A(q) and the quasi-velocity definitions (20)–(22)."""
    n, k, _, _ = model.sizes()
    qd = model.q_dot()
    b = ca.jacobian(ca.vertcat(*model.quasi_velocity_definitions), qd)
    a = model.constraint_matrix if model.constraint_matrix is not None else ca.SX(0, n)
    r = a.shape[0]
    stacked = ca.vertcat(a, b)
    _constraint_rank_check(model, a, stacked)
    rhs = ca.vertcat(ca.SX.zeros(r, k), ca.SX.eye(k))
    try:
        return block_solve(stacked, rhs)
    except ValueError as e:
        raise ModelError(
            model.name,
            "quasi-velocities",
            f"together with A they do not determine q̇ ({e}): choose independent velocities "
            "that, with the constraints, fix every coordinate rate",
        ) from e


def reduce(model: Model, lg: Lagrange) -> Reduced:
    """Eliminates λ with S (20)–(28)."""
    q, qd, qr = model.q(), model.q_dot(), model.qr_dot()
    s_t = velocity_map(model)
    s = s_t.T
    qd_of_qr = s_t @ qr  # (21)
    m = s @ lg.mass_matrix @ s_t  # (26)
    s_t_dot_qr = ca.jtimes(qd_of_qr, q, qd_of_qr)  # Ṡᵀ q̇r, with q̇ = Sᵀ q̇r
    v = ca.substitute(lg.velocity_terms, qd, qd_of_qr)
    f = -s @ (ca.substitute(lg.mass_matrix, qd, qd_of_qr) @ s_t_dot_qr + v)  # (28)
    se = s @ model.e()  # (30)
    t = ca.substitute(lg.kinetic, qd, qd_of_qr)
    power = ca.substitute(ca.dot(qd, ca.gradient(lg.dissipation, qd)), qd, qd_of_qr)
    return Reduced(s_t, m, f, se, t, lg.potential, power)


def check_constraints_numerically(model: Model, s_t: ca.SX, rng: np.random.Generator) -> None:
    """A(q) Sᵀ(q) = 0 at random states and parameters (a ModelError otherwise)."""
    if model.constraint_matrix is None:
        return
    q, p = model.q(), model.p()
    fa = ca.Function("a", [q, p], [model.constraint_matrix, model.constraint_matrix @ s_t])
    defaults = np.array([x.default for x in model.parameters], dtype=float)
    for _ in range(20):
        qv = rng.uniform(-3, 3, q.shape[0])
        a, ast = (np.array(x) for x in fa(qv, defaults))
        scale = max(1.0, float(np.abs(a).max()))
        if not np.all(np.isfinite(ast)) or np.abs(ast).max() > 1e-10 * scale:
            raise ModelError(
                model.name,
                "S(q)",
                f"A·Sᵀ ≠ 0 (max |A·Sᵀ| = {np.abs(ast).max():.3g}) at q = {qv.tolist()}",
            )
