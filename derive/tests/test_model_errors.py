"""A wrong model gets one ModelError naming the model, the item and what is wrong."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import pytest

from twbr_derive import checks
from twbr_derive.__main__ import main
from twbr_derive.loader import load_file
from twbr_derive.model import Model, ModelError
from twbr_derive.pipeline import derive

Edit = Callable[[Model, dict[str, ca.SX]], None]


def cart_pole(edit: Edit | None = None, mass_pole: float = 0.5) -> Model:
    """A small valid model: a cart on a rail with a pendulum, one input force."""
    mdl = Model("cart_pole", "cart-pole")
    s: dict[str, ca.SX] = {}
    s["m_c"] = mdl.parameter("m_c", "kg", 1.0, "cart mass", "m_c", True)
    s["m_p"] = mdl.parameter("m_p", "kg", mass_pole, "pole mass", "m_p")
    s["l"] = mdl.parameter("l", "m", 0.5, "pole length", "l", True)
    s["g"] = mdl.parameter("g", "m/s^2", 9.8, "gravity", "g")
    s["x"] = mdl.coordinate("x", "m", "cart position", "x")
    s["th"] = mdl.coordinate("theta", "rad", "pole angle", r"\theta")
    mdl.body("cart", s["m_c"], [s["x"], 0, 0], [], (0, 0, 0))
    mdl.body(
        "pole",
        s["m_p"],
        [s["x"] + s["l"] * ca.sin(s["th"]), 0, s["l"] * ca.cos(s["th"])],
        [("y", s["th"])],
        (0, 0, 0),
    )
    mdl.gravity(s["g"])
    mdl.input("force", "N", "force on the cart", "F")
    mdl.input_map(ca.SX(ca.DM([[1.0], [0.0]])))
    if edit is not None:
        edit(mdl, s)
    if not mdl.quasi_velocities:
        mdl.quasi_velocity("x_dot", "m/s", "cart speed", r"\dot x", mdl.dot(s["x"]))
        mdl.quasi_velocity("theta_dot", "rad/s", "pole rate", r"\dot\theta", mdl.dot(s["th"]))
    return mdl


def expect(edit: Edit | None, item: str, words: str, **kw: float) -> None:
    with pytest.raises(ModelError) as e:
        mdl = cart_pole(edit, **kw)
        derive(mdl, "test/cart_pole.py", b"")
    assert e.value.model == "cart_pole"
    assert item in e.value.item, str(e.value)
    assert words in e.value.problem, str(e.value)


def test_the_valid_model_derives() -> None:
    d = derive(cart_pole(), "test/cart_pole.py", b"")
    assert d.checks.max_power_residual < 1e-9


def test_input_map_of_wrong_size() -> None:
    expect(lambda m, s: m.input_map(ca.SX.ones(3, 1)), "input map E", "n×m = 2×1")


def test_constraint_matrix_of_wrong_size() -> None:
    expect(lambda m, s: m.constraints(ca.SX.ones(1, 3)), "constraints A", "r×n")


def test_undeclared_symbol() -> None:
    expect(
        lambda m, s: m.potential("extra", ca.SX.sym("zeta") * s["x"]),
        "potential extra",
        "zeta",
    )


def test_parameter_without_default() -> None:
    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.parameter("k", "N/m", None, "spring", "k")

    expect(edit, "parameter k", "no default")


def test_parameter_without_unit() -> None:
    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.parameter("k", "", 1.0, "spring", "k")

    expect(edit, "parameter k", "unit")


def test_non_finite_default() -> None:
    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.parameter("k", "N/m", math.nan, "spring", "k")

    expect(edit, "parameter k", "not a finite number")


def test_declared_twice() -> None:
    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.parameter("l", "m", 1.0, "again", "l")

    expect(edit, "parameter l", "declared twice")


def test_dependent_constraint_rows() -> None:
    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.constraints(ca.SX(ca.DM([[1.0, 0.0], [2.0, 0.0]])))
        m.quasi_velocity("theta_dot", "rad/s", "pole rate", "", m.dot(s["th"]))
        m.quasi_velocity("unused", "rad/s", "x", "", m.dot(s["th"]))

    expect(edit, "quasi-velocities", "n − r")  # 2 declared but n − r = 0


def test_dependent_constraint_rows_with_right_count() -> None:
    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.constraints(ca.horzcat(0.0 * s["th"], 0.0))  # a row of zeros: rank 0 < 1
        m.quasi_velocity("theta_dot", "rad/s", "pole rate", "", m.dot(s["th"]))

    expect(edit, "constraints A", "linearly dependent")


def test_quasi_velocities_that_do_not_determine_the_rest() -> None:
    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.quasi_velocity("x_dot", "m/s", "cart speed", "", m.dot(s["x"]))
        m.quasi_velocity("x_dot_twice", "m/s", "again", "", 2 * m.dot(s["x"]))

    expect(edit, "quasi-velocities", "do not determine")


def test_quasi_velocity_not_linear() -> None:
    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.quasi_velocity("x_dot", "m/s", "cart speed", "", m.dot(s["x"]) ** 2)
        m.quasi_velocity("theta_dot", "rad/s", "", "", m.dot(s["th"]))

    expect(edit, "quasi-velocity x_dot", "linear")


def test_singular_mass_matrix() -> None:
    expect(None, "mass matrix m", "not positive definite", mass_pole=0.0)


def test_failed_power_balance_names_the_row(monkeypatch: pytest.MonkeyPatch) -> None:
    real = checks.self_check

    def corrupted(model: Model, red: object, rng: object) -> object:
        broken = red.__class__(**{**red.__dict__, "forces": red.forces * ca.vertcat(1, 1.5)})  # type: ignore[attr-defined]
        return real(model, broken, rng)  # type: ignore[arg-type]

    monkeypatch.setattr("twbr_derive.pipeline.self_check", corrupted)
    expect(None, "power balance", "theta_dot (f2)")


def test_bad_model_file_names_the_file(tmp_path: Path) -> None:
    bad = tmp_path / "models" / "broken.py"
    bad.parent.mkdir()
    bad.write_text("raise RuntimeError('typo')\n")
    with pytest.raises(ModelError) as e:
        load_file(bad, tmp_path)
    assert "models/broken.py" in str(e.value) and "typo" in str(e.value)


def test_cli_exits_2_with_one_error_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    models = tmp_path / "models"
    models.mkdir()
    (models / "nobuild.py").write_text("X = 1\n")
    out = tmp_path / "ir"
    assert main(["--models", str(models), "--out", str(out), "--root", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: model models/nobuild.py: build()")
    assert not out.exists()


@pytest.mark.parametrize(
    ("numbers", "words"),
    [
        ({"mass": "(26)"}, "'mass' is not a derived function (one of mass_matrix, forces"),
        ({"forces": ""}, "forces: the equation numbers must be a non-empty string"),
        ({"forces": "  "}, "must be a non-empty string"),
        ({"energy": 8}, "must be a non-empty string, got 8"),
        ({"energy": "(8)\n(9)"}, "must be one line"),
        ({}, "names no function"),
    ],
)
def test_equation_numbers_are_checked_when_declared(numbers: dict[str, object], words: str) -> None:
    mdl = cart_pole()
    with pytest.raises(ModelError) as e:
        mdl.equations(**numbers)  # type: ignore[arg-type]
    assert (e.value.model, e.value.item) == ("cart_pole", "equations")
    assert words in e.value.problem, str(e.value)


def test_equation_numbers_declared_twice_and_a_bad_one_set_directly() -> None:
    mdl = cart_pole()
    mdl.equations(mass_matrix="(3)")
    with pytest.raises(ModelError, match="mass_matrix: declared twice"):
        mdl.equations(forces="(4)", mass_matrix="(5)")

    def edit(m: Model, s: dict[str, ca.SX]) -> None:
        m.equation_numbers = {"forces": ""}

    expect(edit, "equations", "forces: the equation numbers must be a non-empty string")


def test_equation_numbers_reach_the_ir_in_the_order_of_the_functions() -> None:
    mdl = cart_pole()
    mdl.equations(energy="(1)–(2)", mass_matrix="(3)")
    assert derive(mdl, "test/cart_pole.py", b"").ir["model"]["equations"] == {
        "mass_matrix": "(3)",
        "energy": "(1)–(2)",
    }
    assert derive(cart_pole(), "test/cart_pole.py", b"").ir["model"]["equations"] == {}


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("segments_32", "kebab-case"),
        ("Segments-32", "kebab-case"),
        ("a--b", "kebab-case"),
        ("std", "default feature"),
        ("default", "default feature"),
    ],
)
def test_cargo_feature_is_checked_when_declared(name: str, words: str) -> None:
    mdl = cart_pole()
    with pytest.raises(ModelError) as e:
        mdl.cargo_feature(name)
    assert (e.value.model, e.value.item) == ("cart_pole", "cargo_feature")
    assert words in e.value.problem, str(e.value)


def test_cargo_feature_goes_into_the_ir_and_only_when_declared() -> None:
    plain = derive(cart_pole(), "test/cart_pole.py", b"").ir
    assert "cargo_feature" not in plain["model"]
    mdl = cart_pole()
    mdl.cargo_feature("big-models")
    assert derive(mdl, "test/cart_pole.py", b"").ir["model"]["cargo_feature"] == "big-models"
    with pytest.raises(ModelError, match="declared twice"):
        mdl.cargo_feature("other")
