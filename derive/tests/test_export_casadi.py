"""The CasADi export (twbr_export) from the committed IR: every model, round trips through
``Function.save``/``Function.load``, the operation counts against the IR's, the values
against a plain interpreter of the IR's tapes, the AD Jacobian against central
differences, and the command's bad arguments. The comparison with the Rust crate is
``tests/tests/casadi_export.rs``."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from ir_tape import IrModel

from twbr_export import FUNCTIONS, build, load_ir, operation_count, repository_ir_dir

DERIVE = Path(__file__).resolve().parents[1]
MODELS = sorted(p.stem for p in repository_ir_dir().glob("*.json"))
SMALL = [m for m in MODELS if m not in ("segmented_twbr_n16", "segmented_twbr_n32")]


def _state(ir: IrModel, rng: np.random.Generator) -> dict[str, np.ndarray]:
    nq, nk = len(ir.coordinates), len(ir.quasi_velocities)
    nu = len(ir.doc["inputs"])
    return {
        "q": rng.uniform(-1, 1, nq),
        "qr_dot": rng.uniform(-1, 1, nk),
        "u": rng.uniform(-5, 5, nu),
        "p": ir.defaults * rng.uniform(0.5, 2.0, len(ir.defaults)),
    }


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "twbr_export", *args],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(DERIVE), "PATH": "/usr/bin:/bin"},
        check=False,
    )


def test_every_model_exports_and_its_files_load_back(tmp_path: Path) -> None:
    """Each model's every function saved by the command and loaded with Function.load;
    the loaded functions keep the names and compute what the built ones compute."""
    rng = np.random.default_rng(1)
    for model in MODELS:
        out = tmp_path / model
        start = time.perf_counter()
        r = _run("casadi", "--model", model, "--function", "all", "--out", str(out), "--quiet")
        seconds = time.perf_counter() - start
        assert r.returncode == 0, r.stderr
        assert seconds < 60, f"{model}: export took {seconds:.1f} s"
        built = build(load_ir(model)).functions
        ir = IrModel.load(repository_ir_dir() / f"{model}.json")
        s = _state(ir, rng)
        args = {"x": np.concatenate([s["q"], s["qr_dot"]]), **s}
        for name in FUNCTIONS:
            loaded = ca.Function.load(str(out / f"{name}.casadi"))
            assert loaded.name() == name
            assert loaded.name_in() == built[name].name_in()
            assert loaded.name_out() == built[name].name_out()
            call = {i: args[i] for i in loaded.name_in()}
            for o in loaded.name_out():
                a = np.array(loaded(**call)[o])
                b = np.array(built[name](**call)[o])
                assert np.array_equal(a, b), (model, name, o)
        sd = ca.Function.load(str(out / "state_derivative.casadi"))
        assert sd.name_in() == ["x", "u", "p"] and sd.name_out() == ["x_dot"]
        # The symbols carry the model's names.
        names = [str(e) for e in ca.vertsplit(sd.sx_in(0))]
        assert names == ir.coordinates + ir.quasi_velocities
        p = ca.Function.load(str(out / "default_parameters.casadi"))()["p"]
        assert np.array_equal(np.array(p).ravel(), ir.defaults)


@pytest.mark.parametrize("model", MODELS)
def test_operation_counts_survive(model: str) -> None:
    """m, f, SE and Sᵀ have the IR's operation count (within 3 %); state_derivative at most
    3 % above the IR's tapes it reads plus the solve and products around them."""
    e = build(load_ir(model))
    for name in ("mass_matrix", "forces", "input_matrix", "velocity_map"):
        ours, theirs = operation_count(e.functions[name]), e.ir_operations[name]
        assert abs(ours - theirs) <= 0.03 * theirs, (name, ours, theirs)
    ours, theirs = (
        operation_count(e.functions["state_derivative"]),
        e.ir_operations["state_derivative"],
    )
    assert 0.5 * theirs <= ours <= 1.03 * theirs, (ours, theirs)


@pytest.mark.parametrize("model", SMALL + ["segmented_twbr_n16"])
def test_values_equal_the_ir_interpreter(model: str) -> None:
    """At random states: m, f, SE, Sᵀ as the IR's tapes run by a plain interpreter (the
    same operations in the same order: to a few ulp), ẋ as numpy's solve with them."""
    ir = IrModel.load(repository_ir_dir() / f"{model}.json")
    fns = build(ir.doc).functions
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(20):
        s = _state(ir, rng)
        ref = {
            "m": ir.evaluate("mass_matrix", {"q": s["q"], "p": s["p"]})["m"],
            "f": ir.evaluate("forces", {"q": s["q"], "qr_dot": s["qr_dot"], "p": s["p"]})["f"],
            "se": ir.evaluate("input_matrix", {"q": s["q"], "p": s["p"]})["se"],
            "s_t": ir.evaluate("velocity_map", {"q": s["q"], "p": s["p"]})["s_t"],
        }
        for name, out in (
            ("mass_matrix", "m"),
            ("forces", "f"),
            ("input_matrix", "se"),
            ("velocity_map", "s_t"),
        ):
            call = {i: s[i] for i in fns[name].name_in()}
            got = np.array(fns[name](**call)[out])
            scale = max(1.0, float(np.abs(ref[out]).max(initial=0.0)))
            assert np.abs(got - ref[out]).max(initial=0.0) <= 1e-14 * scale, (name, got, ref[out])
        rhs = ref["f"][:, 0] + ref["se"] @ s["u"]
        want = np.concatenate([ref["s_t"] @ s["qr_dot"], np.linalg.solve(ref["m"], rhs)])
        x = np.concatenate([s["q"], s["qr_dot"]])
        got = np.array(fns["state_derivative"](x, s["u"], s["p"])).ravel()
        err = np.abs(got - want).max() / max(1.0, np.abs(want).max()) / np.linalg.cond(ref["m"])
        worst = max(worst, err)
    assert worst <= 1e-14, worst


@pytest.mark.parametrize("model", ["flexible_twbr", "rolling_disc", "segmented_twbr_n16"])
def test_ad_jacobian_equals_central_differences(model: str) -> None:
    """CasADi's AD Jacobian of the saved state_derivative against central differences of
    it, column-relative (each column against max(‖column‖∞, ‖ẋ‖∞, 1))."""
    ir = IrModel.load(repository_ir_dir() / f"{model}.json")
    f = build(ir.doc).functions["state_derivative"]
    x, u, p = (
        ca.SX.sym("x", f.size1_in(0)),
        ca.SX.sym("u", f.size1_in(1)),
        ca.SX.sym("p", f.size1_in(2)),
    )
    xu = ca.vertcat(x, u)
    jac = ca.Function("jacobian_xu", [x, u, p], [ca.jacobian(f(x, u, p), xu)])
    rng = np.random.default_rng(3)
    for _ in range(5):
        s = _state(ir, rng)
        z = np.concatenate([s["q"], s["qr_dot"], s["u"]])
        nx = f.size1_in(0)

        def g(z: np.ndarray, nx: int = nx, p: np.ndarray = s["p"]) -> np.ndarray:
            return np.array(f(z[:nx], z[nx:], p)).ravel()

        exact = np.array(jac(z[:nx], z[nx:], s["p"]))
        scale_x = max(1.0, np.abs(g(z)).max())
        for j in range(z.size):
            h = np.finfo(float).eps ** (1 / 3) * max(1.0, abs(z[j]))
            dz = np.zeros_like(z)
            dz[j] = h
            fd = (g(z + dz) - g(z - dz)) / (2 * h)
            scale = max(np.abs(exact[:, j]).max(), scale_x)
            assert np.abs(fd - exact[:, j]).max() <= 1e-6 * scale, (model, j)


def test_the_recursion_and_the_factorisation_agree() -> None:
    """segmented_twbr_n8 both ways: the IR's forward_dynamics and the unrolled LDLᵀ."""
    ir = load_ir("segmented_twbr_n8")
    a = build(ir, solve="recursion").functions["state_derivative"]
    b = build(ir, solve="cholesky").functions["state_derivative"]
    rng = np.random.default_rng(4)
    model = IrModel(ir)
    for _ in range(10):
        s = _state(model, rng)
        x = np.concatenate([s["q"], s["qr_dot"]])
        va, vb = np.array(a(x, s["u"], s["p"])), np.array(b(x, s["u"], s["p"]))
        assert np.abs(va - vb).max() <= 1e-9 * max(1.0, np.abs(vb).max())


def test_bad_arguments_are_one_line_exit_2_and_write_nothing(tmp_path: Path) -> None:
    target = tmp_path / "f.casadi"
    target.write_bytes(b"before")
    bad_ir = tmp_path / "ir"
    bad_ir.mkdir()
    (bad_ir / "broken.json").write_text("{not json", encoding="utf-8")
    cases = [
        (["casadi", "--model", "no_such_model", "--out", str(target)], "unknown model"),
        (["casadi", "--model", "broken", "--ir", str(bad_ir), "--out", str(target)], "cannot read"),
        (
            [
                "casadi",
                "--model",
                "flexible_twbr",
                "--ir",
                str(tmp_path / "none"),
                "--out",
                str(target),
            ],
            "no IR",
        ),
        (
            ["casadi", "--model", "flexible_twbr", "--out", str(tmp_path / "no" / "f.casadi")],
            "does not exist",
        ),
        (["casadi", "--model", "flexible_twbr", "--out", str(tmp_path)], "is a directory"),
        (
            ["casadi", "--model", "flexible_twbr", "--function", "all", "--out", str(target)],
            "needs a directory",
        ),
        (
            ["casadi", "--model", "flexible_twbr", "--function", "nope", "--out", str(target)],
            "invalid choice",
        ),
        (
            ["casadi", "--model", "double_pendulum", "--solve", "recursion", "--out", str(target)],
            "no function forward_dynamics",
        ),
        (["casadi", "--out", str(target)], "required"),
        (["fmu"], "invalid choice"),
    ]
    for args, message in cases:
        r = _run(*args)
        assert r.returncode == 2, (args, r.stderr)
        lines = r.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], (
            args,
            r.stderr,
        )
        assert r.stdout == ""
        assert target.read_bytes() == b"before", args
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.casadi", "ir"]


def test_a_good_export_replaces_the_file_atomically(tmp_path: Path) -> None:
    target = tmp_path / "f.casadi"
    target.write_bytes(b"before")
    r = _run("casadi", "--model", "rigid_twbr", "--out", str(target))
    assert r.returncode == 0, r.stderr
    assert "rigid_twbr: wrote" in r.stdout
    assert [p.name for p in tmp_path.iterdir()] == ["f.casadi"]  # no temporary left
    f = ca.Function.load(str(target))
    assert f.name() == "state_derivative" and f.size1_in(0) == 9


def test_the_export_reads_only_the_ir() -> None:
    """A target of the IR: nothing of the derivation or of a model file is imported."""
    for path in (DERIVE / "twbr_export").glob("*.py"):
        text = path.read_text(encoding="utf-8")
        for banned in ("twbr_derive", "twbr_compare", "models."):
            assert f"import {banned}" not in text and f"from {banned}" not in text, path
