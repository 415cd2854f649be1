"""Relative angles (issue 27): the ring's angles, and the same robot in both conventions.

* the ring's angles (twbr_derive.angles): a chain's sums of coordinates become basis
  angles, the normal form stays canonical (the addition theorems' identities are zero in
  it), a model of single-coordinate angles keeps the identity;
* the segmented trunk written in relative angles (``build_segmented(N, angles="relative")``,
  each joint's bending angle a coordinate) derives to the dynamics of the absolute one
  (the family's members) after the linear change of coordinates θ = L q and of
  quasi-velocities, at random states, inputs and parameters: the state derivatives of
  both IRs' CasADi functions (twbr_export: m, f, SE with an LDLᵀ, and the articulated-body
  recursion), to round-off; a changed parameter is seen;
* the chain of rods (twbr_compare.chain) likewise;
* the relative trunk's Jacobian tapes (mapped back, not AD of the mapped-back equations)
  equal AD of its own m, f, SE and Sᵀ tapes.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import pytest

from twbr_compare.chain import build_chain
from twbr_derive.angles import AngleBasis, choose_basis, scan
from twbr_derive.checks import random_parameters
from twbr_derive.model import Model
from twbr_derive.pipeline import derive
from twbr_derive.trigpoly import Ring, from_casadi
from twbr_export.casadi_export import build, run_tape

FAMILY = Path(__file__).resolve().parents[1] / "models" / "segmented_twbr.py"


def _segmented() -> Any:
    spec = importlib.util.spec_from_file_location("segmented_twbr_for_angles", FAMILY)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# -- the ring's angles ------------------------------------------------------------------------


def test_a_chain_of_sums_becomes_the_basis() -> None:
    q = ca.SX.sym("q", 3)
    fn = ca.Function(
        "t", [q], [ca.vertcat(ca.sin(q[0]), ca.cos(q[0] + q[1]), ca.sin(q[0] + q[1] + q[2]))]
    )
    angles = scan(fn, 3)
    assert angles == [(1, 0, 0), (1, 1, 0), (1, 1, 1)]
    basis = choose_basis(angles, 3)
    assert basis.rows == ((1, 0, 0), (1, 1, 0), (1, 1, 1))
    assert basis.inverse == ((1, 0, 0), (-1, 1, 0), (0, -1, 1))
    # Single coordinates keep the identity, even beside a sum of them.
    assert choose_basis([(1, 0, 0), (0, 1, 0), (1, 1, 0)], 3).is_identity
    # 2·q₁ + 3·q₂ is primitive: a unimodular basis holds it (Euclid), B B⁻¹ = I.
    b = choose_basis([(2, 3)], 2)
    assert (2, 3) in b.rows
    prod = np.array(b.rows) @ np.array(b.inverse)
    assert (prod == np.eye(2)).all()


def test_the_normal_form_stays_canonical_in_the_chosen_angles() -> None:
    q1, q2, p = ca.SX.sym("q1"), ca.SX.sym("q2"), ca.SX.sym("p")
    basis = AngleBasis(((1, 0), (1, 1)), ((1, 0), (-1, 1)))
    ring = Ring(3, 2, 2, basis)
    fn = ca.Function(
        "t",
        [ca.vertcat(q1, q2, p)],
        [
            ca.vertcat(
                ca.sin(q1 + q2) - ca.sin(q1) * ca.cos(q2) - ca.cos(q1) * ca.sin(q2),  # zero
                ca.cos(q2) ** 2 + ca.sin(q2) ** 2 - 1,  # zero
                ca.sin(2 * q1 + q2) - ca.sin(q1 + (q1 + q2)),  # zero
                p * ca.sin(q1 + q2),
            )
        ],
    )
    zero1, zero2, zero3, one = from_casadi(ring, fn)[0]
    assert zero1 == {} and zero2 == {} and zero3 == {}
    s12, _ = ring.trig_angle(1)
    assert one == {tuple(sorted([(s12, 1), (ring.symbol_var[2], 1)])): 1}


# -- the same robot in two conventions --------------------------------------------------------


def _mapping(n_q: int, n_r: int, first: int, count: int, first_r: int) -> tuple[Any, Any]:
    """θ = L q and θ̇r = Lr q̇r: the pitch of body ``first`` + i is the sum of the relative
    angles up to it (the same for the rates from ``first_r``)."""
    lq, lr = np.eye(n_q), np.eye(n_r)
    for i in range(1, count + 1):
        lq[first + i, first : first + i] = 1
        lr[first_r + i, first_r : first_r + i] = 1
    return lq, lr


_DERIVED: dict[str, Any] = {}


def _derived(model: Model) -> Any:
    """The derivation of a model, once per test session (by its name)."""
    if model.name not in _DERIVED:
        _DERIVED[model.name] = derive(model, f"{model.name}.py", b"")
    return _DERIVED[model.name]


def _compare(
    absolute: Model,
    relative: Model,
    maps: tuple[Any, Any],
    seed: int,
    change: Callable[[np.ndarray], np.ndarray] | None = None,
) -> float:
    """The worst relative difference of the state derivatives, both solves, 20 samples."""
    lq, lr = maps
    worst = 0.0
    da, dr = _derived(absolute), _derived(relative)
    assert dr.ir["latex"] == {}  # not printed for a model derived in its angles' coordinates
    for solve in ("cholesky", "recursion"):
        fa = build(da.ir, solve=solve).functions["state_derivative"]
        fr = build(dr.ir, solve=solve).functions["state_derivative"]
        rng = np.random.default_rng(seed)
        n_q = lq.shape[0]
        for _ in range(20):
            q = rng.uniform(-np.pi, np.pi, n_q)
            qr = rng.uniform(-2, 2, lr.shape[0])
            u = rng.uniform(-5, 5, absolute.u().shape[0])
            p = random_parameters(absolute, rng)
            xr = np.array(fr(np.concatenate([q, qr]), u, p)).ravel()
            p_abs = p if change is None else change(p)
            xa = np.array(fa(np.concatenate([lq @ q, lr @ qr]), u, p_abs)).ravel()
            mapped = np.concatenate([lq @ xr[:n_q], lr @ xr[n_q:]])
            worst = max(worst, float((np.abs(mapped - xa) / (1.0 + np.abs(xa))).max()))
    return worst


@pytest.mark.parametrize("n", [2, 4])
def test_relative_trunk_has_the_dynamics_of_the_absolute_one(n: int) -> None:
    seg = _segmented()
    absolute, relative = seg.build_segmented(n), seg.build_segmented(n, angles="relative")
    assert relative.name == f"segmented_twbr_relative_n{n}"
    assert [c.name for c in relative.coordinates][3 : 4 + n] == ["theta_b1"] + [
        f"psi_b{i + 1}" for i in range(1, n + 1)
    ]
    assert [p.name for p in relative.parameters] == [p.name for p in absolute.parameters]
    # q = [x, y, alpha, theta_b1, segment pitches, phi_l, phi_r]; q̇r = [r0, alpha, theta_b1, …]
    maps = _mapping(6 + n, 3 + n, 3, n, 2)
    assert _compare(absolute, relative, maps, seed=27 + n) <= 1e-9


def test_the_comparison_sees_a_changed_stiffness() -> None:
    seg = _segmented()
    absolute, relative = seg.build_segmented(2), seg.build_segmented(2, angles="relative")
    k = [p.name for p in absolute.parameters].index("k_2")

    def stiffer(p: np.ndarray) -> np.ndarray:
        out = p.copy()
        out[k] *= 1 + 1e-6
        return out

    assert _compare(absolute, relative, _mapping(8, 5, 3, 2, 2), 3, stiffer) > 1e-9


def test_relative_chain_has_the_dynamics_of_the_absolute_one() -> None:
    n = 3
    maps = _mapping(n, n, 0, n - 1, 0)
    assert _compare(build_chain(n), build_chain(n, "relative"), maps, seed=5) <= 1e-9


def test_relative_jacobians_are_those_of_its_own_equations() -> None:
    """The IR's Jacobian tapes of the relative trunk (mapped back from the model in its
    angles' coordinates) equal CasADi's AD of its own m, f, SE and Sᵀ tapes."""
    relative = _segmented().build_segmented(2, angles="relative")
    fns = {f["name"]: f for f in _derived(relative).ir["functions"]}
    n, k, n_u, n_p = relative.sizes()
    vec = {
        "q": ca.SX.sym("q", n),
        "qr_dot": ca.SX.sym("qr", k),
        "qr_ddot": ca.SX.sym("a", k),
        "u": ca.SX.sym("u", n_u),
        "p": ca.SX.sym("p", n_p),
    }
    sym = {name: [v[i] for i in range(v.shape[0])] for name, v in vec.items()}
    m = run_tape(fns["mass_matrix"], sym)["m"]
    f = run_tape(fns["forces"], sym)["f"]
    se = run_tape(fns["input_matrix"], sym)["se"]
    s_t = run_tape(fns["velocity_map"], sym)["s_t"]
    r = f + se @ vec["u"] - m @ vec["qr_ddot"]
    ad = [
        ca.jacobian(r, vec["q"]),
        ca.jacobian(r, vec["qr_dot"]),
        ca.jacobian(s_t @ vec["qr_dot"], vec["q"]),
        ca.jacobian(r, vec["p"]),
    ]
    residual = run_tape(fns["residual_jacobian"], sym)
    tapes = [
        residual["dr_dq"],
        residual["dr_dqr"],
        run_tape(fns["velocity_jacobian"], sym)["dqdot_dq"],
        run_tape(fns["parameter_jacobian"], sym)["dr_dp"],
    ]
    fn = ca.Function("jacobians", list(vec.values()), ad + tapes)
    rng = np.random.default_rng(9)
    for _ in range(10):
        p = random_parameters(relative, rng)
        args = [rng.uniform(-2, 2, x.shape[0]) for x in list(vec.values())[:4]] + [p]
        out = [np.array(x) for x in fn(*args)]
        for a, b in zip(out[:4], out[4:], strict=True):
            assert np.abs(a - b).max() <= 1e-9 * (1.0 + np.abs(a).max())


def test_a_convention_that_does_not_exist_is_refused() -> None:
    seg = _segmented()
    with pytest.raises(ValueError, match="angles must be one of absolute, relative, got 'polar'"):
        seg.build_segmented(2, angles="polar")
    with pytest.raises(ValueError, match="angles must be one of absolute, relative"):
        build_chain(2, "polar")
