"""The articulated-body recursion (twbr_derive/articulated.py).

* its IR tape ``forward_dynamics`` solves Routh's m q̈r = f + SE u (the IR's own tapes) at
  random states and parameters, for the segmented trunk and for a model written here
  that it was not written for (a cart with a two-link pendulum in relative angles);
* segmented_twbr_n1's recursion is flexible_twbr's forward dynamics (the N = 1 identity);
* a model without parents has no such tape, and a tree that is not one (a body whose
  motion relative to its parent is two joints, an unknown parent) is a ModelError that
  names the body.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from ir_tape import IrModel

from twbr_derive.loader import ModelSource, load_file
from twbr_derive.model import Model, ModelError
from twbr_derive.pipeline import derive

DERIVE = Path(__file__).resolve().parents[1]
ROOT = DERIVE.parent


def _ir(src: ModelSource | Model) -> IrModel:
    if isinstance(src, Model):
        return IrModel(derive(src, "test", b"test").ir)
    return IrModel(derive(src.model, src.path, src.source).ir)


def _routh(
    ir: IrModel, q: np.ndarray, qr: np.ndarray, u: np.ndarray, p: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    m = ir.evaluate("mass_matrix", {"q": q, "p": p})["m"]
    f = ir.evaluate("forces", {"q": q, "qr_dot": qr, "p": p})["f"][:, 0]
    se = ir.evaluate("input_matrix", {"q": q, "p": p})["se"]
    return m, f + se @ u


def _worst_backward_error(ir: IrModel, samples: int = 20) -> float:
    rng = np.random.default_rng(5)
    n, k = len(ir.coordinates), len(ir.quasi_velocities)
    nu = ir.doc["sizes"]["u"]
    worst = 0.0
    for _ in range(samples):
        q, qr, u = rng.uniform(-2, 2, n), rng.uniform(-2, 2, k), rng.uniform(-5, 5, nu)
        p = ir.defaults * rng.uniform(0.3, 3.0, ir.defaults.size)
        out = ir.evaluate("forward_dynamics", {"q": q, "qr_dot": qr, "u": u, "p": p})
        a, pivots = out["qr_ddot"][:, 0], out["pivots"][:, 0]
        assert np.all(pivots > 0), pivots
        m, rhs = _routh(ir, q, qr, u, p)
        r = m @ a - rhs
        worst = max(
            worst, float(np.abs(r).max() / (np.abs(m).max() * np.abs(a).max() + np.abs(rhs).max()))
        )
    return worst


@pytest.fixture(scope="module")
def family() -> list[ModelSource]:
    return load_file(DERIVE / "models" / "segmented_twbr.py", ROOT)


@pytest.mark.parametrize("n", [1, 2, 4])
def test_the_trunk_recursion_solves_rouths_equations(family: list[ModelSource], n: int) -> None:
    src = next(s for s in family if s.model.name == f"segmented_twbr_n{n}")
    assert _worst_backward_error(_ir(src)) < 1e-13


def test_n1_recursion_is_flexible_twbrs_forward_dynamics(
    family: list[ModelSource], flexible: ModelSource
) -> None:
    seg = _ir(next(s for s in family if s.model.name == "segmented_twbr_n1"))
    flex = _ir(flexible)
    assert "forward_dynamics" not in flex.functions
    assert seg.parameters == flex.parameters and seg.coordinates == flex.coordinates
    rng = np.random.default_rng(6)
    for _ in range(20):
        q, qr, u = rng.uniform(-2, 2, 7), rng.uniform(-2, 2, 4), rng.uniform(-5, 5, 2)
        p = flex.defaults * rng.uniform(0.3, 3.0, flex.defaults.size)
        a = seg.evaluate("forward_dynamics", {"q": q, "qr_dot": qr, "u": u, "p": p})["qr_ddot"]
        m, rhs = _routh(flex, q, qr, u, p)
        b = np.linalg.solve(m, rhs)
        assert np.abs(a[:, 0] - b).max() <= 1e-12 * np.linalg.cond(m) * np.abs(b).max()


def _cart_pendulum(skip: bool = False) -> Model:
    """A cart on a rail (x) carrying a two-link pendulum; link 2's angle is relative to link
    1's, and link 2 hangs from link 1 (or, ``skip``, wrongly from the cart)."""
    mdl = Model("cart_pendulum", "cart with a two-link pendulum")
    mc = mdl.parameter("m_c", "kg", 2.0, "cart mass", "m_c", True)
    m1 = mdl.parameter("m_1", "kg", 1.0, "link 1 mass", "m_1", True)
    m2 = mdl.parameter("m_2", "kg", 0.7, "link 2 mass", "m_2", True)
    l1 = mdl.parameter("l_1", "m", 0.6, "link 1 length", "l_1", True)
    l2 = mdl.parameter("l_2", "m", 0.4, "link 2 length", "l_2", True)
    k = mdl.parameter("k", "N*m/rad", 3.0, "joint 2 spring", "k")
    g = mdl.parameter("g", "m/s^2", 9.81, "gravity", "g")
    x = mdl.coordinate("x", "m", "cart position", "x")
    a1 = mdl.coordinate("a_1", "rad", "link 1 from upright", "a_1")
    a2 = mdl.coordinate("a_2", "rad", "link 2 relative to link 1", "a_2")
    mdl.body("cart", mc, [x, 0, 0], [], (0.1, 0.2, 0.3))
    s1, c1 = ca.sin(a1), ca.cos(a1)
    s12, c12 = ca.sin(a1 + a2), ca.cos(a1 + a2)
    mdl.body(
        "link_1",
        m1,
        [x + l1 / 2 * s1, 0, l1 / 2 * c1],
        [("y", a1)],
        (m1 * l1**2 / 12, m1 * l1**2 / 12, 0.01),
        parent="cart",
    )
    mdl.body(
        "link_2",
        m2,
        [x + l1 * s1 + l2 / 2 * s12, 0, l1 * c1 + l2 / 2 * c12],
        [("y", a1 + a2)],
        (m2 * l2**2 / 12, m2 * l2**2 / 12, 0.02),
        parent="cart" if skip else "link_1",
    )
    mdl.gravity(g)
    mdl.potential("joint 2 spring", k / 2 * a2**2)
    mdl.input("force", "N", "force on the cart", "F")
    e = ca.DM.zeros(3, 1)
    e[0, 0] = 1
    mdl.input_map(ca.SX(e))
    for name, unit, c in (("x_dot", "m/s", x), ("a_1_dot", "rad/s", a1), ("a_2_dot", "rad/s", a2)):
        mdl.quasi_velocity(name, unit, f"rate of {name[:-4]}", name, mdl.dot(c))
    return mdl


def test_a_model_it_was_not_written_for() -> None:
    ir = _ir(_cart_pendulum())
    assert "forward_dynamics" in ir.functions
    assert _worst_backward_error(ir) < 1e-13


def test_without_parents_there_is_no_recursion(flexible: ModelSource) -> None:
    assert all(b.parent is None for b in flexible.model.bodies)


def test_a_body_that_is_not_one_joint_from_its_parent_is_named() -> None:
    with pytest.raises(ModelError, match="body link_2.*2 quasi-velocities of its own"):
        derive(_cart_pendulum(skip=True), "test", b"test")


def test_an_unknown_parent_is_named() -> None:
    mdl = Model("bad", "bad")
    with pytest.raises(ModelError, match="body b.*parent 'nope'"):
        mdl.body("b", 1.0, [0, 0, 0], [], (1.0, 1.0, 1.0), parent="nope")
