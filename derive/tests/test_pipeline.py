"""The derivation pipeline: IR shape, tape fidelity, determinism, committed IR freshness."""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import shutil
from fractions import Fraction
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import pytest
from ir_tape import IrModel

from twbr_derive import cache
from twbr_derive.__main__ import main
from twbr_derive.irjson import dumps
from twbr_derive.lagrange import lagrange
from twbr_derive.loader import ModelSource, discover, load_file
from twbr_derive.model import ModelError
from twbr_derive.pipeline import IR_VERSION, derive
from twbr_derive.routh import reduce
from twbr_derive.shorten import shorten_matrix
from twbr_derive.tape import build_tape
from twbr_derive.texprint import Printer
from twbr_derive.trigpoly import Ring, from_casadi

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def rigid_ir(rigid: ModelSource) -> dict[str, Any]:
    return derive(rigid.model, rigid.path, rigid.source).ir


def test_ir_is_self_describing(rigid_ir: dict[str, Any]) -> None:
    assert rigid_ir["ir_version"] == IR_VERSION
    assert rigid_ir["model"]["name"] == "rigid_twbr"
    assert rigid_ir["model"]["source"] == "derive/models/rigid_twbr.py"
    assert len(rigid_ir["model"]["source_sha256"]) == 64
    assert rigid_ir["sizes"] == {"q": 6, "qr_dot": 3, "u": 2, "p": 13}
    for p in rigid_ir["parameters"]:
        assert p["unit"] and math.isfinite(p["default"]) and p["meaning"]
    names = [f["name"] for f in rigid_ir["functions"]]
    assert names == [
        "mass_matrix", "forces", "input_matrix", "velocity_map", "energy",
        "residual_jacobian", "velocity_jacobian", "parameter_jacobian", "body_poses",
    ]  # fmt: skip
    assert set(rigid_ir["latex"]) == {
        "m11", "m12", "m13", "m22", "m23", "m33", "f1", "f2", "f3", "se1", "se2", "se3"
    }  # fmt: skip


def test_derivation_is_deterministic(rigid: ModelSource, rigid_ir: dict[str, Any]) -> None:
    again = derive(rigid.model, rigid.path, rigid.source).ir
    assert dumps(again) == dumps(rigid_ir)


def test_shortening_is_a_parameter_of_one_derivation(
    rigid: ModelSource, rigid_ir: dict[str, Any]
) -> None:
    """shorten=False keeps CasADi's expressions (longer tapes) and leaves no state behind."""
    long = derive(rigid.model, rigid.path, rigid.source, shorten=False)
    short = derive(rigid.model, rigid.path, rigid.source)
    assert long.operations["forces"] > short.operations["forces"]
    assert dumps(short.ir) == dumps(rigid_ir)


def test_committed_ir_gives_equation_numbers_only_where_the_model_file_does() -> None:
    """Only the paper's model file (both of its variants) gives the paper's numbers."""
    paper = {
        "mass_matrix": "(26)–(27)",
        "forces": "(28)–(29)",
        "input_matrix": "(30)",
        "velocity_map": "(20)–(21)",
        "energy": "(8)–(11), (15)",
    }
    for path in sorted((ROOT / "crates/twbr-model/ir").glob("*.json")):
        model = json.loads(path.read_text())["model"]
        expected = paper if model["source"] == "derive/models/flexible_twbr.py" else {}
        assert model["equations"] == expected, path.name


def test_tape_reproduces_casadi(rigid: ModelSource, rigid_ir: dict[str, Any]) -> None:
    """The IR tape evaluates to what the CasADi derivation evaluates to."""
    mdl = rigid.model
    red = reduce(mdl, lagrange(mdl))
    q, qr, p = mdl.q(), mdl.qr_dot(), mdl.p()
    ref = ca.Function("ref", [q, qr, p], [red.mass_matrix, red.forces, red.input_matrix])
    ir = IrModel(rigid_ir)
    rng = np.random.default_rng(3)
    defaults = np.array([x.default for x in mdl.parameters])
    for _ in range(30):
        qv, qrv = rng.uniform(-3, 3, 6), rng.uniform(-2, 2, 3)
        pv = defaults * rng.uniform(0.3, 3, defaults.shape)
        m, f, se = (np.array(x) for x in ref(qv, qrv, pv))
        qa, pa = {"q": qv, "p": pv}, {"q": qv, "qr_dot": qrv, "p": pv}
        assert np.allclose(ir.evaluate("mass_matrix", qa)["m"], m, rtol=1e-12, atol=1e-12)
        assert np.allclose(ir.evaluate("forces", pa)["f"], f, rtol=1e-11, atol=1e-11)
        assert np.allclose(ir.evaluate("input_matrix", qa)["se"], se, rtol=1e-12, atol=1e-12)


def test_tape_shares_subexpressions_and_skips_zeros() -> None:
    x = ca.SX.sym("x", 2)
    s = ca.sin(x[0])
    fn = build_tape("t", [("q", x)], [("y", ca.vertcat(s * x[1], s + 1, 0))])
    ops = [i[0] for i in fn["tape"]]
    assert ops.count("sin") == 1
    assert [e[0] for e in fn["outputs"][0]["entries"]] == [0, 1]


def test_committed_ir_parses_and_names_its_model() -> None:
    for path in sorted((ROOT / "crates/twbr-model/ir").glob("*.json")):
        ir = json.loads(path.read_text())
        assert ir["ir_version"] == IR_VERSION
        assert path.stem == ir["model"]["name"]


def test_every_model_file_is_discovered() -> None:
    names = [ms.model.name for ms in discover(ROOT / "derive/models", ROOT)]
    assert names == [
        "double_pendulum",
        "flexible_twbr",
        "flexible_twbr_rolling",
        "rigid_twbr",
        "rolling_disc",
        "segmented_twbr_n1",
        "segmented_twbr_n2",
        "segmented_twbr_n4",
        "segmented_twbr_n8",
        "segmented_twbr_n16",
        "segmented_twbr_n32",
    ]


# -- shortening: polynomial in sin/cos of the coordinates ------------------------------------


def test_trig_polynomials_expand_angle_sums_and_reduce_cos_squared() -> None:
    a, b, p = ca.SX.sym("a"), ca.SX.sym("b"), ca.SX.sym("p")
    ring = Ring(3, 2, 2)
    fn = ca.Function(
        "t",
        [ca.vertcat(a, b, p)],
        [
            ca.vertcat(
                ca.sin(a) ** 2 + ca.cos(a) ** 2 - 1,  # identically zero
                ca.sin(2 * a) - 2 * ca.sin(a) * ca.cos(a),  # identically zero
                ca.sin(a - b),
                p * ca.cos(a) ** 2 / (2 * p**2),
            )
        ],
    )
    zero1, zero2, diff, quot = from_casadi(ring, fn)[0]
    assert zero1 == {} and zero2 == {}
    sa, ca_ = ring.trig(0)
    sb, cb = ring.trig(1)
    assert diff == {((sa, 1), (cb, 1)): 1, ((ca_, 1), (sb, 1)): -1}
    pv = ring.symbol_var[2]
    assert quot == {((pv, -1),): Fraction(1, 2), ((pv, -1), (sa, 2)): Fraction(-1, 2)}


def _trig_of_coordinates_only(fn: dict[str, Any]) -> dict[str, int]:
    """Counts sin/cos per tape; asserts each is of a coordinate input, at most once."""
    tape = fn["tape"]
    seen: set[tuple[str, int]] = set()
    for ins in tape:
        if ins[0] in ("sin", "cos"):
            arg = tape[ins[1]]
            assert arg[0] == "input" and arg[1] == "q", f"{fn['name']}: {ins[0]} of {arg}"
            assert (ins[0], arg[2]) not in seen, f"{fn['name']}: {ins[0]}(q[{arg[2]}]) twice"
            seen.add((ins[0], arg[2]))
    return {k: sum(1 for op, _ in seen if op == k) for k in ("sin", "cos")}


def test_flexible_model_is_short_and_polynomial_in_sin_cos(flexible: ModelSource) -> None:
    """m, f, SE of the paper's model: ≤ 240 operations (issue 11), trig of q only."""
    d = derive(flexible.model, flexible.path, flexible.source)
    assert (
        d.operations["mass_matrix"] + d.operations["forces"] + d.operations["input_matrix"] <= 240
    )
    for fn in d.ir["functions"]:
        _trig_of_coordinates_only(fn)
    angles = {c["latex"] for c in d.ir["coordinates"]}
    trig = re.compile(r"\\(?:sin|cos)(?:\^\{\d+\})?\{\\left\((.*?) \\right\)\}")
    args = {a for tex in d.ir["latex"].values() for a in trig.findall(tex)}
    assert args and args <= angles, args - angles


def test_latex_groups_by_state_monomial_with_factored_coefficients(
    rigid_ir: dict[str, Any],
) -> None:
    tex = rigid_ir["latex"]
    assert tex["m11"] == r"M_{b} + 2 M_{w} + \frac{2 J_{w yy}}{R_{w}^{2}}"
    assert tex["se3"] == r"- \tau_{l} - \tau_{r}"
    assert r"\cos{\left(\theta_{b} \right)}" in tex["m13"]


# -- caching: content hashes in the IR --------------------------------------------------------


def _ir_text(model_source: ModelSource) -> str:
    return cache.seal(
        dumps(derive(model_source.model, model_source.path, model_source.source).ir) + "\n"
    )


def test_sealed_ir_notices_a_hand_edit(rigid: ModelSource) -> None:
    text = _ir_text(rigid)
    assert cache.intact(text)
    assert not cache.intact(text.replace('"rigid_twbr"', '"rigid_twbx"', 1))
    assert not cache.intact(text.replace('["mul"', '["add"', 1))


def test_package_hash_covers_the_package_requirements_and_helpers(tmp_path: Path) -> None:
    derive_dir = tmp_path / "derive"
    (derive_dir / "twbr_derive" / "__pycache__").mkdir(parents=True)
    (derive_dir / "models").mkdir()
    (derive_dir / "requirements.txt").write_text("casadi==3.8.2\n")
    (derive_dir / "twbr_derive" / "a.py").write_text("x = 1\n")
    (derive_dir / "twbr_derive" / "__pycache__" / "a.cpython-311.pyc").write_bytes(b"\0")
    (derive_dir / "models" / "robot.py").write_text("# a model\n")
    h0 = cache.package_sha256(derive_dir)
    assert cache.package_manifest(derive_dir).splitlines()[0].endswith("  derive/requirements.txt")
    (derive_dir / "twbr_derive" / "__pycache__" / "a.cpython-311.pyc").write_bytes(b"\1")
    (derive_dir / "models" / "robot.py").write_text("# another model\n")
    assert cache.package_sha256(derive_dir) == h0  # caches and model files are not the package
    for edit in ("twbr_derive/a.py", "requirements.txt", "models/_helper.py"):
        before = cache.package_sha256(derive_dir)
        (derive_dir / edit).write_text(
            (derive_dir / edit).read_text() + "# edit\n"
            if (derive_dir / edit).exists()
            else "y = 2\n"
        )
        assert cache.package_sha256(derive_dir) != before, edit


@pytest.fixture(scope="module")
def derived_ir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The IR of the repository's models, derived from scratch (no reuse) once."""
    root = tmp_path_factory.mktemp("derived")
    shutil.copytree(ROOT / "derive" / "models", root / "derive" / "models")
    rc, text, _ = _run(root)
    assert rc == 0, text
    return root / "out"


def _scratch(tmp_path: Path, derived_ir: Path) -> Path:
    """A copy of the models and their IR, as regen would find them."""
    root = tmp_path / "repo"
    shutil.copytree(ROOT / "derive" / "models", root / "derive" / "models")
    shutil.copytree(derived_ir, root / "ir")
    return root


def _run(root: Path, *extra: str) -> tuple[int, str, dict[str, bytes]]:
    out = root / "out"
    shutil.rmtree(out, ignore_errors=True)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(
            [
                "--models",
                str(root / "derive" / "models"),
                "--root",
                str(root),
                "--out",
                str(out),
                *extra,
            ]
        )
    files = {p.name: p.read_bytes() for p in sorted(out.glob("*.json"))} if out.exists() else {}
    return rc, buf.getvalue(), files


def test_unchanged_models_are_reused_byte_for_byte(tmp_path: Path, derived_ir: Path) -> None:
    root = _scratch(tmp_path, derived_ir)
    rc, text, files = _run(root, "--reuse", str(root / "ir"))
    assert rc == 0 and "derived" not in text, text
    assert "unchanged flexible_twbr from derive/models/flexible_twbr.py" in text
    assert files == {p.name: p.read_bytes() for p in sorted((root / "ir").glob("*.json"))}


def test_an_edited_model_a_new_one_and_an_edited_ir_are_derived(
    tmp_path: Path, derived_ir: Path
) -> None:
    root = _scratch(tmp_path, derived_ir)
    models = root / "derive" / "models"
    rigid = models / "rigid_twbr.py"
    rigid.write_text(rigid.read_text() + "\n# an edit that changes no equation\n")
    new = (
        (models / "flexible_twbr.py")
        .read_text()
        .replace('"flexible_twbr",', '"flexible_copy",', 1)
        .replace('"flexible_twbr_rolling",', '"flexible_copy_rolling",', 1)
    )
    (models / "zz_copy.py").write_text(new)
    flex_ir = root / "ir" / "flexible_twbr.json"
    flex_ir.write_text(flex_ir.read_text().replace('"k"', '"kk"', 1))
    rc, text, files = _run(root, "--reuse", str(root / "ir"))
    assert rc == 0, text
    for name, path in (
        ("flexible_twbr", "flexible_twbr.py"),
        ("rigid_twbr", "rigid_twbr.py"),
        ("flexible_copy", "zz_copy.py"),
    ):
        assert f"derived {name} from derive/models/{path}" in text, text
    every = {p.name for p in derived_ir.glob("*.json")}
    assert set(files) == every | {"flexible_copy.json", "flexible_copy_rolling.json"}
    assert files["flexible_twbr.json"] == (derived_ir / "flexible_twbr.json").read_bytes()


def test_a_deleted_model_file_leaves_its_ir_out(tmp_path: Path, derived_ir: Path) -> None:
    root = _scratch(tmp_path, derived_ir)
    (root / "derive" / "models" / "rigid_twbr.py").unlink()
    rc, text, files = _run(root, "--reuse", str(root / "ir"))
    assert rc == 0 and "derived" not in text, text
    assert set(files) == {p.name for p in derived_ir.glob("*.json")} - {"rigid_twbr.json"}


def test_a_name_taken_by_an_unchanged_file_is_an_error(tmp_path: Path, derived_ir: Path) -> None:
    root = _scratch(tmp_path, derived_ir)
    models = root / "derive" / "models"
    (models / "zz_dup.py").write_text((models / "rigid_twbr.py").read_text())
    rc, _, files = _run(root, "--reuse", str(root / "ir"))
    assert rc == 2 and files == {}


def test_a_model_file_may_not_import_another_model_file(tmp_path: Path, derived_ir: Path) -> None:
    root = _scratch(tmp_path, derived_ir)
    models = root / "derive" / "models"
    (models / "zz_importer.py").write_text(
        "import importlib.util, sys\n"
        f"spec = importlib.util.spec_from_file_location('rigid_twbr', {str(models / 'rigid_twbr.py')!r})\n"
        "mod = importlib.util.module_from_spec(spec)\n"
        "sys.modules['rigid_twbr'] = mod\n"
        "spec.loader.exec_module(mod)\n"
        "def build():\n"
        "    return mod.build()\n"
    )
    with pytest.raises(ModelError, match="imports the model file rigid_twbr.py"):
        load_file(models / "zz_importer.py", root)


def test_non_polynomial_parts_become_atoms_and_rebuild_exactly() -> None:
    """Divisions by sums, roots and trig of non-coordinates survive the shortening."""
    a, b, v, p = (ca.SX.sym(n) for n in "abvp")
    syms = [a, b, v, p]
    expr = ca.vertcat(
        v**2 * ca.sin(a) / (1 + p * ca.cos(a)) + ca.sqrt(p) * ca.cos(a + 2 * b),
        ca.sin(p * a) + ca.exp(v) / p**3 - ca.atan2(v, p),
    )
    ring = Ring(4, 2, 3)
    fn = ca.Function("e", [ca.vertcat(*syms)], [expr])
    polys = from_casadi(ring, fn)[0]
    short = shorten_matrix(ring, syms, polys, (2, 1))
    cmp = ca.Function("c", [ca.vertcat(*syms)], [expr, short])
    rng = np.random.default_rng(5)
    for _ in range(20):
        x = np.concatenate([rng.uniform(-3, 3, 3), rng.uniform(0.5, 2, 1)])
        e0, e1 = (np.array(y) for y in cmp(x))
        assert np.allclose(e0, e1, rtol=1e-12, atol=1e-12)
    ops = [ins[0] for ins in build_tape("t", [("q", ca.vertcat(*syms))], [("y", short)])["tape"]]
    assert "sqrt" in ops and "exp" in ops and "atan2" in ops
    tex = Printer(ring, ["a", "b", "v", "p"]).entry(polys[0])
    assert r"\sqrt{p}" in tex
    assert r"\frac{v^{2} \sin{\left(a \right)}}{\left(1 + p \cos{\left(a \right)}\right)}" in tex


def test_decimal_coefficients_leave_no_huge_constants() -> None:
    """A URDF's decimal constants (binary fractions of 2^-52) keep their own coefficients:
    no content of 2^-150 is factored out, which left constants of 1e45 (beyond f32)."""
    a, b, p = (ca.SX.sym(n) for n in "abp")
    syms = [a, b, p]
    c1, c2, c3 = 0.67332551, 0.0585, -0.00025198
    expr = ca.vertcat(
        c1 * c2 * p * ca.sin(a) * ca.cos(b) + c3 * c1 * ca.cos(a) + c2 * c3 * c1 * p**2,
        (c1 * ca.sin(a) + c3 * ca.cos(b)) * (c2 * ca.cos(a) - c1 * c3 * ca.sin(b)),
    )
    ring = Ring(3, 2, 3)
    fn = ca.Function("e", [ca.vertcat(*syms)], [expr])
    polys = from_casadi(ring, fn)[0]
    short = shorten_matrix(ring, syms, polys, (2, 1))
    tape = build_tape("t", [("q", ca.vertcat(*syms))], [("y", short)])["tape"]
    constants = [abs(float(ins[1])) for ins in tape if ins[0] == "const"]
    assert constants and max(constants) < 1e3 and min(c for c in constants if c) > 1e-12
    cmp = ca.Function("c", [ca.vertcat(*syms)], [expr, short])
    rng = np.random.default_rng(7)
    for _ in range(20):
        e0, e1 = (np.array(y) for y in cmp(rng.uniform(-3, 3, 3)))
        assert np.allclose(e0, e1, rtol=1e-14, atol=1e-15)


def _ad_jacobians(source: ModelSource, monkeypatch: pytest.MonkeyPatch) -> Any:
    """The derivation with ∂r/∂q and ∂r/∂q̇r as AD gives them (jacobians.shortened off)."""
    from twbr_derive import pipeline

    with monkeypatch.context() as m:
        m.setattr(pipeline, "shortened", lambda model, final, basis, given, rng: given)
        return derive(source.model, source.path, source.source)


def test_residual_jacobian_is_shortened_and_equals_ad(
    flexible: ModelSource, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The expanded, rebuilt ∂r/∂q and ∂r/∂q̇r (jacobians.shortened) have a shorter tape
    than AD's and its values, to round-off: the paper's model and a 6-rod chain in
    relative angles (derived in its angles' coordinates and mapped back)."""
    from twbr_compare.chain import build_chain

    chain = ModelSource(build_chain(6, "relative"), "chain.py", b"chain")
    for source in (flexible, chain):
        short = derive(source.model, source.path, source.source)
        ad = _ad_jacobians(source, monkeypatch)
        ops = (short.operations["residual_jacobian"], ad.operations["residual_jacobian"])
        assert ops[0] < 0.8 * ops[1], ops
        rng = np.random.default_rng(3)
        got, want = IrModel(short.ir), IrModel(ad.ir)
        n, k = len(got.coordinates), len(got.quasi_velocities)
        n_u = len(short.ir["inputs"])
        for _ in range(10):
            args = {
                "q": rng.uniform(-2, 2, n),
                "qr_dot": rng.uniform(-2, 2, k),
                "qr_ddot": rng.uniform(-5, 5, k),
                "u": rng.uniform(-5, 5, n_u),
                "p": got.defaults,
            }
            a = got.evaluate("residual_jacobian", args)
            b = want.evaluate("residual_jacobian", args)
            for name in ("dr_dq", "dr_dqr"):
                scale = 1.0 + np.abs(b[name]).max(axis=1, keepdims=True)
                assert (np.abs(a[name] - b[name]) / scale).max() <= 1e-10, name


def test_residual_jacobian_keeps_ad_when_the_expansion_is_too_large(
    rigid: ModelSource, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Past jacobians.MAX_TERMS the expansion is given up and AD's form is kept as it is."""
    from twbr_derive import jacobians

    ad = _ad_jacobians(rigid, monkeypatch)
    monkeypatch.setattr(jacobians, "MAX_TERMS", 3)
    small = derive(rigid.model, rigid.path, rigid.source)
    tape = [f for f in small.ir["functions"] if f["name"] == "residual_jacobian"]
    want = [f for f in ad.ir["functions"] if f["name"] == "residual_jacobian"]
    assert tape == want
