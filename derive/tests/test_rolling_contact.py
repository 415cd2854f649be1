"""Rolling contact: constraint rows of A derived from ``mdl.rolling_disc`` (contact.py)."""

from __future__ import annotations

import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from ir_tape import IrModel

from twbr_derive.contact import disc_rows, with_rolling_constraints
from twbr_derive.loader import ModelSource, load_file
from twbr_derive.model import Model, ModelError
from twbr_derive.pipeline import constrained, derive
from twbr_derive.validate import validate

ROOT = Path(__file__).resolve().parents[2]
IR = ROOT / "crates" / "twbr-model" / "ir"


def coin(height: str = "lean", axle: str = "y") -> Model:
    """A disc of radius R; ``height`` 'lean' puts the centre at R cos θ (right), 'fixed' at R."""
    mdl = Model("coin", "coin")
    m = mdl.parameter("mass", "kg", 0.1, "mass", "m", True)
    r = mdl.parameter("radius", "m", 0.05, "radius", "R", True)
    g = mdl.parameter("g", "m/s^2", 9.8, "gravity", "g")
    x = mdl.coordinate("x", "m", "x", "x")
    y = mdl.coordinate("y", "m", "y", "y")
    psi = mdl.coordinate("psi", "rad", "yaw", r"\psi")
    th = mdl.coordinate("theta", "rad", "lean", r"\theta")
    ph = mdl.coordinate("phi", "rad", "spin", r"\phi")
    z = r * ca.cos(th) if height == "lean" else r
    if axle == "y":
        chain = [("z", psi), ("x", th), ("y", ph)]
    else:  # the same coin with its axle along the body x axis: lean about y
        chain = [("z", psi), ("y", th), ("x", ph)]
    jd = (
        (m * r**2 / 4, m * r**2 / 2, m * r**2 / 4)
        if axle == "y"
        else (m * r**2 / 2, m * r**2 / 4, m * r**2 / 4)
    )
    mdl.body("disc", m, [x, y, z], chain, jd)
    mdl.rolling_disc("disc", r, axle=axle)
    mdl.gravity(g)
    for name, c in (("psi_dot", psi), ("theta_dot", th), ("phi_dot", ph)):
        mdl.quasi_velocity(name, "rad/s", "rate", name, mdl.dot(c))
    return mdl


def test_coin_rows_are_the_textbook_rolling_conditions() -> None:
    mdl = coin()
    rows = disc_rows(mdl, mdl.rolling_discs[0])
    q, qd, p = mdl.q(), mdl.q_dot(), mdl.p()
    fn = ca.Function("rows", [q, qd, p], [rows.rows @ qd, rows.vertical @ qd])
    rng = np.random.default_rng(2)
    for _ in range(20):
        qv, qdv = rng.uniform(-3, 3, 5), rng.uniform(-2, 2, 5)
        pv = np.array([0.1, 0.05, 9.8]) * rng.uniform(0.5, 2, 3)
        (_, _, psi, th, _), (xd, yd, psid, thd, phd) = qv, qdv
        r = pv[1]
        got, vert = (np.array(v).ravel() for v in fn(qv, qdv, pv))
        # Along the heading: the centre advances by R times the spin about the axle,
        # φ̇ + ψ̇ sin θ; across it the centre moves only by the lean, R cos θ θ̇.
        fwd = np.cos(psi) * xd + np.sin(psi) * yd - r * (phd + psid * np.sin(th))
        lat = -np.sin(psi) * xd + np.cos(psi) * yd + r * np.cos(th) * thd
        assert np.allclose(got, [fwd, lat], atol=1e-13)
        assert abs(vert[0]) < 1e-13


def test_the_contact_stays_smooth_past_a_lean_of_90_degrees() -> None:
    """The lowest-point direction is signed to be smooth (cos θ, not |cos θ|)."""
    mdl = coin()
    text = " ".join(disc_rows(mdl, mdl.rolling_discs[0]).readable)
    assert "Abs" not in text and "sqrt" not in text, text


def test_a_disc_at_the_wrong_height_is_caught_naming_it() -> None:
    with pytest.raises(ModelError) as e:
        derive(coin(height="fixed"), "test/coin.py", b"")
    assert e.value.item == "rolling_disc disc"
    assert "contact point's vertical velocity is not zero" in e.value.problem


def test_another_axle_and_chain_derive_and_pass_the_self_checks() -> None:
    d = derive(coin(axle="x"), "test/coin.py", b"")
    assert d.ir["sizes"]["qr_dot"] == 3 and d.checks.max_power_residual < 1e-9
    assert d.checks.singular_samples > 0  # the edge samples at θ = ±π/2, reported


@pytest.mark.parametrize(
    ("body", "axle", "words"),
    [("wheel", "y", "no body named 'wheel'"), ("disc", "w", "axle 'w' is not x, y or z")],
)
def test_declaration_errors(body: str, axle: str, words: str) -> None:
    mdl = Model("coin", "coin")
    r = mdl.parameter("radius", "m", 0.05, "radius", "R", True)
    th = mdl.coordinate("theta", "rad", "lean", "x")
    mdl.body("disc", 1.0, [0, 0, r * ca.cos(th)], [("x", th)], (1, 1, 1))
    with pytest.raises(ModelError, match=words):
        mdl.rolling_disc(body, r, axle=axle)


def test_declared_twice_and_undeclared_radius() -> None:
    mdl = coin()
    with pytest.raises(ModelError, match="rolling_disc disc: declared twice"):
        mdl.rolling_disc("disc", 0.05)
    other = Model("coin2", "coin")
    th = other.coordinate("theta", "rad", "lean", "x")
    other.body("disc", 1.0, [0, 0, ca.cos(th)], [("x", th)], (1, 1, 1))
    other.rolling_disc("disc", ca.SX.sym("rr"))
    other.quasi_velocity("theta_dot", "rad/s", "rate", "x", other.dot(th))
    with pytest.raises(ModelError, match="rolling_disc disc radius: uses rr"):
        derive(other, "test/coin.py", b"")


def test_two_wheels_on_one_axle_give_three_independent_rows(flexible: ModelSource) -> None:
    """Hominid 1's wheels (4)–(5): 4 rolling rows of rank 3 — the no-side-slip row is shared
    and implied, so no separate axle constraint is needed."""
    rolling = load_file(ROOT / "derive/models/flexible_twbr.py", ROOT)[1].model
    assert rolling.name == "flexible_twbr_rolling"
    a = with_rolling_constraints(rolling).constraint_matrix
    assert a is not None and a.shape == (3, 7)
    q, p = rolling.q(), rolling.p()
    fn = ca.Function("a", [q, p], [a])
    rng = np.random.default_rng(4)
    defaults = np.array([x.default for x in rolling.parameters])
    names = [x.name for x in rolling.parameters]
    for _ in range(10):
        qv = rng.uniform(-3, 3, 7)
        pv = defaults * rng.uniform(0.5, 2, len(defaults))
        av = np.array(fn(qv, pv))
        ca_, sa = np.cos(qv[2]), np.sin(qv[2])
        half, r = pv[names.index("l_b1")] / 2, pv[names.index("r_w")]
        expected = np.array(
            [
                [ca_, sa, -half, 0, 0, -r, 0],  # left wheel at +L/2 along the axle (4)
                [-sa, ca_, 0, 0, 0, 0, 0],  # no side slip
                [ca_, sa, half, 0, 0, 0, -r],  # right wheel (5)
            ]
        )
        assert np.allclose(av, expected, atol=1e-14)
        assert np.linalg.matrix_rank(av) == 3


def test_validation_only_checks_and_the_pipeline_builds_a() -> None:
    """validate() leaves the declaration as it is; A comes from the contact step."""
    mdl = coin()
    assert validate(mdl) is None  # type: ignore[func-returns-value]
    assert mdl.constraint_matrix is None and not mdl.notes
    derived = constrained(mdl)
    assert derived.constraint_matrix is not None and derived.constraint_matrix.shape == (2, 5)
    assert derived.notes[-1].startswith("constraints A: derived from rolling without slip")
    assert mdl.constraint_matrix is None


def test_typed_a_is_compared_with_rolling_and_the_difference_recorded() -> None:
    """flexible_twbr uses (17) as printed; its IR notes say how (17) differs from rolling."""
    notes = json.loads((IR / "flexible_twbr.json").read_text())["notes"]
    note = next(n for n in notes if n.startswith("constraints A (typed, used) differ"))
    assert "typed row(s) 2, 3 are not implied by rolling" in note
    assert "rolling(wheel_l): -alpha_dot*l_b1/2 - phi_l_dot*r_w" in note
    rolling = json.loads((IR / "flexible_twbr_rolling.json").read_text())["notes"]
    assert any(n.startswith("constraints A: derived from rolling without slip") for n in rolling)


def test_typed_a_equal_to_rolling_is_noted_as_equal() -> None:
    """rigid_twbr with the rolling rows typed in (sign of the yaw term as (4)–(5)) agrees."""
    mdl = load_file(ROOT / "derive/models/rigid_twbr.py", ROOT)[0].model
    x, y, al = (c.symbol for c in mdl.coordinates[:3])
    r_w = next(p.symbol for p in mdl.parameters if p.name == "r_w")
    l_b = next(p.symbol for p in mdl.parameters if p.name == "l_b")
    ca_, sa = ca.cos(al), ca.sin(al)
    mdl.constraints(
        ca.vertcat(
            ca.horzcat(-sa, ca_, 0, 0, 0, 0),
            ca.horzcat(ca_, sa, -l_b / 2, 0, -r_w, 0),
            ca.horzcat(ca_, sa, l_b / 2, 0, 0, -r_w),
        )
    )
    mdl.rolling_disc("wheel_l", r_w)
    mdl.rolling_disc("wheel_r", r_w)
    note = with_rolling_constraints(mdl).notes[-1]
    assert note.startswith("constraints A (typed, used) equal rolling without slip"), note
    del x, y


def yaw_acceleration(name: str) -> float:
    """α̈ at rest, upright, under u = [τl, τr] = [0, 1] N·m: (m⁻¹ SE u)₂."""
    ir = IrModel.load(IR / f"{name}.json")
    q, p = np.zeros(7), ir.defaults
    m = ir.evaluate("mass_matrix", {"q": q, "p": p})["m"]
    se = ir.evaluate("input_matrix", {"q": q, "p": p})["se"]
    return float(np.linalg.solve(m, se @ np.array([0.0, 1.0]))[1])


def test_yaw_direction_under_a_right_wheel_torque() -> None:
    """τr > τl spins the right wheel faster. Rolling at (4)–(5) (left wheel at +L/2, i.e. on
    the +Y side when α = 0): the right wheel's contact advances faster, the robot turns to
    its left (counter-clockwise seen from +Z) and α increases. With (17) as printed the sign
    of the yaw term is swapped and α decreases."""
    rolling, printed = yaw_acceleration("flexible_twbr_rolling"), yaw_acceleration("flexible_twbr")
    print(f"alpha_ddot(0) under u = [0, 1]: rolling {rolling:+.6g}, (17) {printed:+.6g} rad/s²")
    assert rolling > 0 > printed
    assert np.isclose(rolling, -printed)  # mirror images of each other
