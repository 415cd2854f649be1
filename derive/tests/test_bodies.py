"""Body poses (bodies.py): the committed IR's ``body_poses`` tape against each model file's
own body expressions, the contact points of the rolling discs, and ``mdl.shape``."""

from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np
import numpy.typing as npt
import pytest
from ir_tape import IrModel

from twbr_derive.loader import load_file
from twbr_derive.model import AXES, Model, ModelError

ROOT = Path(__file__).resolve().parents[2]
IR = ROOT / "crates" / "twbr-model" / "ir"
MODELS = sorted((ROOT / "derive" / "models").glob("[!_]*.py"))
Array = npt.NDArray[np.float64]


def elementary(axis: str, angle: float) -> Array:
    """The rotation by ``angle`` about a fixed axis, written out here (not the package's)."""
    c, s = math.cos(angle), math.sin(angle)
    i = AXES.index(axis)
    j, k = (i + 1) % 3, (i + 2) % 3
    r = np.eye(3)
    r[j, j], r[j, k], r[k, j], r[k, k] = c, -s, s, c
    return r


def built_models() -> list[Model]:
    return [src.model for path in MODELS for src in load_file(path, ROOT)]


@pytest.mark.parametrize("model", built_models(), ids=lambda m: m.name)
def test_body_poses_equal_the_model_files_expressions(model: Model) -> None:
    ir = IrModel.load(IR / f"{model.name}.json")
    assert [b["name"] for b in ir.doc["bodies"]] == [b.name for b in model.bodies]
    q, p = model.q(), model.p()
    rng = np.random.default_rng(5)
    for _ in range(8):
        qv = rng.uniform(-math.pi, math.pi, q.shape[0])
        pv = ir.defaults * rng.uniform(0.5, 2.0, ir.defaults.shape)
        out = ir.evaluate("body_poses", {"q": qv, "p": pv})
        for j, b in enumerate(model.bodies):
            pos = np.array(ca.Function("r", [q, p], [b.position])(qv, pv)).ravel()
            np.testing.assert_allclose(out["positions"][:, j], pos, rtol=1e-12, atol=1e-12)
            rot = np.eye(3)
            for axis, angle in b.rotations:
                a = float(ca.Function("a", [q, p], [angle])(qv, pv))
                rot = rot @ elementary(axis, a)
            got = out["rotations"][:, 3 * j : 3 * j + 3]
            np.testing.assert_allclose(got, rot, rtol=1e-12, atol=1e-12)
            mass = ca.Function("m", [q, p], [ca.vertcat(b.mass, *b.inertia)])(qv, pv)
            np.testing.assert_allclose(out["inertias"][:, j], np.array(mass).ravel(), rtol=1e-12)


@pytest.mark.parametrize("name", ["rolling_disc", "flexible_twbr", "flexible_twbr_rolling"])
def test_contact_points_are_the_lowest_points_of_the_rims(name: str) -> None:
    """P − c has length ρ, is perpendicular to the axle and points as far down as the disc
    plane allows; all contact points of a model lie on one horizontal plane."""
    ir = IrModel.load(IR / f"{name}.json")
    discs = [(j, b) for j, b in enumerate(ir.doc["bodies"]) if b["drawn_as"] == "disc"]
    assert discs
    rng = np.random.default_rng(9)
    heights: list[float] = []
    for _ in range(20):
        qv = rng.uniform(-1.2, 1.2, len(ir.coordinates))
        out = ir.evaluate("body_poses", {"q": qv, "p": ir.defaults})
        for i, (j, b) in enumerate(discs):
            c, rho = out["positions"][:, j], out["dims"][0, j]
            axle = out["rotations"][:, 3 * j + AXES.index(b["axis"])]
            d = out["contacts"][:, i] - c
            assert abs(np.linalg.norm(d) - rho) < 1e-12
            assert abs(d @ axle) < 1e-12
            down = -(np.array([0.0, 0.0, 1.0]) - axle[2] * axle)
            np.testing.assert_allclose(d, rho * down / np.linalg.norm(down), atol=1e-12)
            heights.append(out["contacts"][2, i])
    assert max(heights) - min(heights) < 1e-12


def test_declared_shapes_and_their_dims() -> None:
    ir = IrModel.load(IR / "rigid_twbr.json")
    drawn = {b["name"]: (b["drawn_as"], b["axis"], b["colour"]) for b in ir.doc["bodies"]}
    assert drawn == {
        "body": ("inertia", None, None),
        "wheel_l": ("cylinder", "y", "#404040"),
        "wheel_r": ("cylinder", "y", "#404040"),
    }
    out = ir.evaluate("body_poses", {"q": np.zeros(6), "p": ir.defaults})
    r_w = ir.defaults[ir.parameters.index("r_w")]
    np.testing.assert_allclose(out["dims"][:, 1], [r_w, r_w / 5, 0.0])
    assert out["contacts"].shape == (3, 0)


def pendulum() -> Model:
    mdl = Model("pend", "pendulum")
    m = mdl.parameter("m", "kg", 1.0, "mass", "m", True)
    length = mdl.parameter("l", "m", 1.0, "length", "l", True)
    th = mdl.coordinate("theta", "rad", "angle", r"\theta")
    mdl.body("rod", m, [length * ca.sin(th), 0, -length * ca.cos(th)], [("y", th)], (1, 1, 1))
    return mdl


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("nobody", "box", [1, 1, 1]), "no body named 'nobody'"),
        (("rod", "cone", [1]), "kind 'cone' is not one of box, cylinder, sphere"),
        (("rod", "box", [1, 1]), "a box takes 3 dims"),
        (("rod", "sphere", [1], "red"), "colour 'red' must be '#rrggbb'"),
        (("rod", "cylinder", [1, 2], None, "w"), "axis 'w' is not x, y or z"),
    ],
)
def test_shape_mistakes_name_the_body(args: tuple[object, ...], words: str) -> None:
    mdl = pendulum()
    with pytest.raises(ModelError, match=words) as e:
        mdl.shape(*args)  # type: ignore[arg-type]
    assert "shape " in str(e.value)


def test_shape_dims_must_not_depend_on_coordinates() -> None:
    mdl = pendulum()
    th = mdl.coordinates[0].symbol
    with pytest.raises(ModelError, match="depend on parameters only"):
        mdl.shape("rod", "sphere", [th])
    mdl.shape("rod", "sphere", [0.1], colour="#ff8800")
    with pytest.raises(ModelError, match="declared twice"):
        mdl.shape("rod", "box", [1, 1, 1])
