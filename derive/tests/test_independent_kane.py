"""twbr's IR against the independent Kane derivation (twbr_compare.kane_reference).

The reference builds flexible_twbr, rigid_twbr and flexible_twbr_rolling again with
sympy.physics.mechanics from the physical description, nothing of twbr_derive on its side
(see its docstring). With the independent speeds u = q̇r, Kane's generalized inertia and
active forces are S times Lagrange's, and the reduced Kane system (mass matrix)·u̇ =
forcing must be exactly m(q)·q̇r' = f(q, q̇r) + SE(q)·u of the IR. The IR is evaluated by
interpreting its tapes, the Kane results by lambdify; they are compared at random states,
inputs and (general, positive) parameters. The velocity map Sᵀ of the IR is compared with
Kane's kinematic relations, and the IR's exact linearization with central differences of
Kane's equations.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from ir_tape import Array, IrModel

from twbr_compare.kane_reference import FLEXIBLE, RIGID, ROLLING, KaneNumeric, Robot, kane_model

IR_DIR = Path(__file__).resolve().parents[2] / "crates" / "twbr-model" / "ir"
SAMPLES = 40
TOL = 1e-9
SEED = 71_2026


@functools.cache
def kane(robot: Robot) -> KaneNumeric:
    """The reference's Kane equations of a robot, lambdified (built once per session)."""
    return KaneNumeric.of(kane_model(robot))


# -- the comparison -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Sample:
    q: Array
    qr: Array
    tau: Array
    p_ir: Array  # in the IR's parameter order


def samples(ir: IrModel, count: int, seed: int) -> list[Sample]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        q = rng.uniform(-math.pi, math.pi, len(ir.coordinates))
        qr = rng.uniform(-2.0, 2.0, len(ir.quasi_velocities))
        tau = rng.uniform(-5.0, 5.0, 2)
        p = ir.defaults * rng.uniform(0.3, 3.0, len(ir.defaults))
        out.append(Sample(q, qr, tau, p))
    return out


def relative_differences(
    ir: IrModel, km: KaneNumeric, pts: Sequence[Sample], kane_scale: Array | None = None
) -> dict[str, float]:
    """Max over the samples of |IR − Kane| / max(1, |Kane|), entrywise, per output.

    ``kane_scale`` (IR parameter order) scales the parameters given to Kane's side only.
    """
    assert ir.coordinates == km.coordinates
    assert ir.quasi_velocities == km.speeds
    assert sorted(ir.parameters) == sorted(km.parameters)
    order = [ir.parameters.index(n) for n in km.parameters]
    worst = {"s_t": 0.0, "m": 0.0, "f + SE u": 0.0}
    for s in pts:
        pk = s.p_ir[order] if kane_scale is None else (s.p_ir * kane_scale)[order]
        kane = km.reduced(s.q, s.qr, pk, s.tau)
        s_t = ir.evaluate("velocity_map", {"q": s.q, "p": s.p_ir})["s_t"]
        m = ir.evaluate("mass_matrix", {"q": s.q, "p": s.p_ir})["m"]
        f = ir.evaluate("forces", {"q": s.q, "qr_dot": s.qr, "p": s.p_ir})["f"].reshape(-1)
        se = ir.evaluate("input_matrix", {"q": s.q, "p": s.p_ir})["se"]
        for key, mine, theirs in (
            ("s_t", s_t, kane.s_t),
            ("m", m, kane.mass),
            ("f + SE u", f + se @ s.tau, kane.forcing),
        ):
            assert mine.shape == theirs.shape, (key, mine.shape, theirs.shape)
            err = np.abs(mine - theirs) / np.maximum(1.0, np.abs(theirs))
            worst[key] = max(worst[key], float(err.max()))
    return worst


@pytest.fixture(scope="module", params=[FLEXIBLE, RIGID, ROLLING], ids=lambda r: r.name)
def models(request: pytest.FixtureRequest) -> tuple[IrModel, KaneNumeric]:
    robot: Robot = request.param
    path = IR_DIR / f"{robot.name}.json"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo xtask regen`")
    return IrModel.load(path), kane(robot)


def test_ir_equals_kane(models: tuple[IrModel, KaneNumeric]) -> None:
    ir, km = models
    worst = relative_differences(ir, km, samples(ir, SAMPLES, SEED))
    print(f"{ir.doc['model']['name']}: max relative differences {worst}")
    assert all(v <= TOL for v in worst.values()), worst


def test_comparison_sees_every_parameter(models: tuple[IrModel, KaneNumeric]) -> None:
    """The comparison can fail: a 1e-4 change of any one parameter on Kane's side is seen."""
    ir, km = models
    pts = samples(ir, 4, SEED + 1)
    for i, name in enumerate(ir.parameters):
        scale = np.ones(len(ir.parameters))
        scale[i] = 1 + 1e-4
        worst = relative_differences(ir, km, pts, kane_scale=scale)
        assert max(worst.values()) > 10 * TOL, (name, worst)


def test_rolling_and_printed_constraints_are_different_robots() -> None:
    """The comparison tells the two apart: Kane's rolling robot is not flexible_twbr ((17))."""
    path = IR_DIR / "flexible_twbr.json"
    ir = IrModel.load(path)
    worst = relative_differences(ir, kane(ROLLING), samples(ir, 4, SEED + 2))
    assert worst["s_t"] > 1e-2 and worst["f + SE u"] > 1e-2, worst


# -- linearization: the IR's exact Jacobians against differences of Kane's equations ----------


def _kane_x_dot(km: KaneNumeric, order: list[int], s: Sample, x: Array, tau: Array) -> Array:
    """ẋ = [Sᵀq̇r, q̈r] of Kane's equations at x = [q, q̇r] (parameters in Kane's order)."""
    n = len(s.q)
    red = km.reduced(x[:n], x[n:], s.p_ir[order], tau)
    return np.concatenate([red.s_t @ x[n:], np.linalg.solve(red.mass, red.forcing)])


def _ir_linearization(ir: IrModel, s: Sample) -> tuple[Array, Array]:
    """A = ∂ẋ/∂x, B = ∂ẋ/∂u from the IR's residual_jacobian and velocity_jacobian tapes,
    combined as the generated `linearize` does: q̈r = m⁻¹(f + SE u), then
    A = [[∂(Sᵀq̇r)/∂q, Sᵀ], [m⁻¹∂r/∂q, m⁻¹∂r/∂q̇r]], B = [[0], [m⁻¹SE]]."""
    q, qr, u, p = s.q, s.qr, s.tau, s.p_ir
    s_t = ir.evaluate("velocity_map", {"q": q, "p": p})["s_t"]
    m = ir.evaluate("mass_matrix", {"q": q, "p": p})["m"]
    f = ir.evaluate("forces", {"q": q, "qr_dot": qr, "p": p})["f"].reshape(-1)
    se = ir.evaluate("input_matrix", {"q": q, "p": p})["se"]
    qdd: Array = np.asarray(np.linalg.solve(m, f + se @ u), dtype=np.float64)
    rj = ir.evaluate("residual_jacobian", {"q": q, "qr_dot": qr, "qr_ddot": qdd, "u": u, "p": p})
    vj = ir.evaluate("velocity_jacobian", {"q": q, "qr_dot": qr, "p": p})["dqdot_dq"]
    n, k = len(q), len(qr)
    a = np.block([[vj, s_t], [np.linalg.solve(m, rj["dr_dq"]), np.linalg.solve(m, rj["dr_dqr"])]])
    b = np.vstack([np.zeros((n, se.shape[1])), np.linalg.solve(m, se)])
    assert a.shape == (n + k, n + k)
    return a, b


def test_linearization_equals_differences_of_kane(models: tuple[IrModel, KaneNumeric]) -> None:
    """twbr's exact A and B (the IR tapes the generated `linearize` is built from) against
    central differences of the independent Kane derivation, column by column relative to
    max(‖column‖∞, ‖ẋ‖∞, 1): to 1e-6 at random states, inputs and parameters."""
    ir, km = models
    order = [ir.parameters.index(name) for name in km.parameters]
    worst = 0.0
    for s in samples(ir, 6, SEED + 1):
        x = np.concatenate([s.q, s.qr])
        x_dot = _kane_x_dot(km, order, s, x, s.tau)
        a, b = _ir_linearization(ir, s)
        for mine, var, count in ((a, "x", len(x)), (b, "u", len(s.tau))):
            for j in range(count):
                base = x if var == "x" else s.tau
                h = 1e-5 * max(1.0, abs(base[j]))
                plus, minus = base.copy(), base.copy()
                plus[j] += h
                minus[j] -= h
                if var == "x":
                    col = (
                        _kane_x_dot(km, order, s, plus, s.tau)
                        - _kane_x_dot(km, order, s, minus, s.tau)
                    ) / (2 * h)
                else:
                    col = (
                        _kane_x_dot(km, order, s, x, plus) - _kane_x_dot(km, order, s, x, minus)
                    ) / (2 * h)
                scale = max(1.0, float(np.abs(col).max()), float(np.abs(x_dot).max()))
                worst = max(worst, float(np.abs(mine[:, j] - col).max()) / scale)
    print(f"{ir.doc['model']['name']}: max column-relative |A, B − Kane differences| {worst:.1e}")
    assert worst <= 1e-6, worst
