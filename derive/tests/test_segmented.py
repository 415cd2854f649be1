"""The N-segment trunk family (derive/models/segmented_twbr.py).

* N = 1 is the paper's model: the same names, order, units and defaults as flexible_twbr,
  and the same derived m, f, SE, Sᵀ and energies to 1e-12 at random states and parameters;
* every member passes the derivation's self-checks (m symmetric positive definite, power
  balance);
* the defaults split the trunk consistently (total mass and height of Table 1's trunk,
  series joints with the waist's static compliance 1/k).
"""

from __future__ import annotations

import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from twbr_derive.checks import random_parameters, random_state, self_check
from twbr_derive.lagrange import lagrange
from twbr_derive.loader import ModelSource, load_file
from twbr_derive.model import Model
from twbr_derive.routh import Reduced, reduce

DERIVE = Path(__file__).resolve().parents[1]
ROOT = DERIVE.parent
FAMILY = DERIVE / "models" / "segmented_twbr.py"


@pytest.fixture(scope="module")
def family() -> list[ModelSource]:
    return load_file(FAMILY, ROOT)


def _outputs(model: Model, red: Reduced) -> ca.Function:
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    return ca.Function(
        "outputs",
        [q, qr, u, p],
        [
            red.mass_matrix,
            red.forces,
            red.input_matrix,
            red.velocity_map,
            red.kinetic,
            red.potential,
            red.dissipated_power,
        ],
    )


def test_family_members_and_sizes(family: list[ModelSource]) -> None:
    counts = (1, 2, 4, 8, 16, 32)
    assert [ms.model.name for ms in family] == [f"segmented_twbr_n{n}" for n in counts]
    for ms, n in zip(family, counts, strict=True):
        assert ms.model.sizes() == (6 + n, 3 + n, 2, 13 + 7 * n)
        assert ms.path == "derive/models/segmented_twbr.py"
        # Only N = 32 is opt-in (compiled with twbr-model's feature segments-32).
        assert ms.model.feature == ("segments-32" if n == 32 else None)


def test_n1_declares_what_flexible_twbr_declares(
    family: list[ModelSource], flexible: ModelSource
) -> None:
    n1, fl = family[0].model, flexible.model

    def decl(qs: list, with_default: bool = False) -> list[tuple]:  # type: ignore[type-arg]
        return [
            (x.name, x.unit, x.meaning, x.latex) + ((x.default, x.positive) if with_default else ())
            for x in qs
        ]

    assert decl(n1.parameters, True) == decl(fl.parameters, True)
    assert decl(n1.coordinates) == decl(fl.coordinates)
    assert decl(n1.quasi_velocities) == decl(fl.quasi_velocities)
    assert decl(n1.inputs) == decl(fl.inputs)
    assert n1.notes == fl.notes


def test_n1_equals_flexible_twbr(family: list[ModelSource], flexible: ModelSource) -> None:
    """Both derivations (CasADi, before any shortening) agree to 1e-12 at random points."""
    n1, fl = family[0].model, flexible.model
    mine, theirs = _outputs(n1, reduce(n1, lagrange(n1))), _outputs(fl, reduce(fl, lagrange(fl)))
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(100):
        qv, qrv = random_state(fl, rng)
        uv, pv = rng.uniform(-5, 5, 2), random_parameters(fl, rng)
        for a, b in zip(mine(qv, qrv, uv, pv), theirs(qv, qrv, uv, pv)):
            a, b = np.array(a), np.array(b)
            assert a.shape == b.shape
            worst = max(worst, float((np.abs(a - b) / np.maximum(1.0, np.abs(b))).max()))
    assert worst <= 1e-12, worst


def test_n1_comparison_sees_a_changed_parameter(
    family: list[ModelSource], flexible: ModelSource
) -> None:
    """The comparison above can fail: a 1e-6 change of the waist stiffness is seen."""
    n1, fl = family[0].model, flexible.model
    mine, theirs = _outputs(n1, reduce(n1, lagrange(n1))), _outputs(fl, reduce(fl, lagrange(fl)))
    rng = np.random.default_rng(12)
    qv, qrv = random_state(fl, rng)
    pv = np.array([p.default for p in fl.parameters])
    pk = pv.copy()
    pk[[p.name for p in fl.parameters].index("k")] *= 1 + 1e-6
    f_mine = np.array(mine(qv, qrv, np.zeros(2), pk)[1])
    f_theirs = np.array(theirs(qv, qrv, np.zeros(2), pv)[1])
    assert np.abs(f_mine - f_theirs).max() > 1e-9


@pytest.mark.parametrize("index", [0, 1, 2, 3, 4], ids=["n1", "n2", "n4", "n8", "n16"])
def test_every_member_passes_the_self_checks(family: list[ModelSource], index: int) -> None:
    model = family[index].model
    report = self_check(model, reduce(model, lagrange(model)), np.random.default_rng(5))
    assert report.max_power_residual <= 1e-9
    assert report.min_mass_eigenvalue > 0


@pytest.mark.parametrize("index", [1, 2, 3, 4, 5], ids=["n2", "n4", "n8", "n16", "n32"])
def test_defaults_split_the_trunk(family: list[ModelSource], index: int) -> None:
    """N segments of m_b2/N and h_b2/N; N joints of N·k, N·c in series (compliance 1/k)."""
    model = family[index].model
    n = len(model.quasi_velocities) - 3
    p: dict[str, float] = {x.name: float(x.default or 0.0) for x in model.parameters}
    segs = [f"b{i + 1}" for i in range(1, n + 1)]
    assert [x.name for x in model.coordinates] == [
        "x", "y", "alpha", "theta_b1", *[f"theta_{b}" for b in segs], "phi_l", "phi_r"
    ]  # fmt: skip
    assert [x.name for x in model.quasi_velocities] == [
        "r0_dot", "alpha_dot", "theta_b1_dot", *[f"theta_{b}_dot" for b in segs]
    ]  # fmt: skip
    assert sum(p[f"m_{b}"] for b in segs) == pytest.approx(10.0)
    assert sum(p[f"h_{b}"] for b in segs) == pytest.approx(0.25)
    springs = ["k", *[f"k_{i}" for i in range(2, n + 1)]]
    dampers = ["c", *[f"c_{i}" for i in range(2, n + 1)]]
    assert sum(1 / p[s] for s in springs) == pytest.approx(1 / 25.0)
    assert sum(1 / p[d] for d in dampers) == pytest.approx(1 / 1.0)
    assert p["j_b2yy"] == pytest.approx((10.0 / n) * (0.1**2 + (0.25 / n) ** 2) / 12)


def test_statically_bent_trunk_has_the_waist_compliance(family: list[ModelSource]) -> None:
    """Without gravity, a moment M at the top of the trunk bends it by M/k for every N.

    The generalized force of a torque M on the top segment about the axle is M on its pitch
    (and nothing else); the static equilibrium ∂U/∂θ = E_M·M is solved for the pitches
    with θb1 = 0 held, from the derived potential's gradient.
    """
    for ms in family:
        model = ms.model
        n = len(model.quasi_velocities) - 3
        q, p = model.q(), model.p()
        red = reduce(model, lagrange(model))
        grad = ca.Function("g", [q, p], [ca.gradient(red.potential, q)])
        pv = np.array([x.default if x.name != "g" else 0.0 for x in model.parameters])
        pitches = list(range(4, 4 + n))  # segment pitches; θb1 (index 3) held at 0
        stiffness = np.zeros((n, n))
        for j, col in enumerate(pitches):
            e = np.zeros(q.shape[0])
            e[col] = 1.0
            stiffness[:, j] = np.array(grad(e, pv)).ravel()[pitches]
        moment = np.zeros(n)
        moment[-1] = 2.0
        tip = np.linalg.solve(stiffness, moment)[-1]
        assert tip == pytest.approx(2.0 / 25.0, rel=1e-12), (model.name, tip)


# -- the independent reference (derive/twbr_compare/kane_reference.py) is the same model ---------


def test_kane_n1_equals_twbr_n1(family: list[ModelSource]) -> None:
    """Kane's N = 1 robot of the reference (which the comparison tool times) is twbr's N = 1
    (to 1e-9, relative)."""
    from twbr_compare.kane_reference import KaneNumeric, kane_model, parameter_names, segmented

    model = family[0].model
    red = reduce(model, lagrange(model))
    q, qr, p = model.q(), model.qr_dot(), model.p()
    ours = ca.Function("ours", [q, qr, p], [red.velocity_map, red.mass_matrix, red.forces])
    se = ca.Function("se", [q, p], [red.input_matrix])
    km = kane_model(segmented(1))
    kane = KaneNumeric.of(km)
    kane_names = parameter_names(segmented(1))
    names = [x.name for x in model.parameters]
    assert sorted(names) == sorted(kane_names) and kane.parameters == kane_names
    assert kane.coordinates == [x.name for x in model.coordinates]
    assert kane.speeds == [x.name for x in model.quasi_velocities]
    order = [names.index(n) for n in kane_names]
    rng = np.random.default_rng(13)
    for _ in range(5):
        qv, qrv = random_state(model, rng)
        pv, tau = random_parameters(model, rng), rng.uniform(-5, 5, 2)
        s_t, m, f = (np.array(x) for x in ours(qv, qrv, pv))
        rhs = f.ravel() + np.array(se(qv, pv)) @ tau
        theirs = kane.reduced(qv, qrv, pv[order], tau)
        for mine, ref in ((s_t, theirs.s_t), (m, theirs.mass), (rhs, theirs.forcing)):
            err = np.abs(mine - ref) / np.maximum(1.0, np.abs(ref))
            assert err.max() <= 1e-9, err.max()
        # and the comparison can fail: another joint stiffness on Kane's side is seen
        pk = pv[order].copy()
        pk[kane_names.index("k")] *= 1.001
        assert np.abs(kane.reduced(qv, qrv, pk, tau).forcing - rhs).max() > 1e-6


def test_kane_compare_runs_for_n1(capsys: pytest.CaptureFixture[str]) -> None:
    """The script prints one row per N with both times and both operation counts."""
    from twbr_compare.kane_compare import main

    assert main(["--segments", "1", "--shortening", "off", "--timeout", "300"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("| N | twbr derive, no shortening |")
    row = [c.strip() for c in out[2].strip("|").split("|")]
    assert row[0] == "1" and row[1].endswith(" s") and row[3].endswith(" s")
    assert int(row[2]) > 0 and int(row[4]) > 0


def test_kane_compare_rejects_a_missing_member(capsys: pytest.CaptureFixture[str]) -> None:
    from twbr_compare.kane_compare import main

    assert main(["--segments", "3"]) == 2
    assert "no member N = 3" in capsys.readouterr().err


def _sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def _fail(message: str) -> tuple[float, int]:
    raise ValueError(message)


def test_bounded_derivations_time_out_and_report_failures() -> None:
    """A derivation that overruns its limit is killed and reported, never waited for."""
    from twbr_compare.kane_compare import Measured, bounded, bounded_call, fmt_time

    t0 = time.perf_counter()
    assert bounded_call(_sleep, (60.0,), 0.5) == ("timeout", None)
    assert time.perf_counter() - t0 < 30
    assert bounded_call(_sleep, (0.0,), 30) == ("ok", 0.0)
    assert bounded_call(_fail, ("no",), 30) == ("error", "ValueError: no")
    assert fmt_time(Measured(None, None), 120) == "> 120 s"
    assert bounded(_fail, ("no",), 30).error == "ValueError: no"


def test_scale_derives_a_member_and_writes_its_ir(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """twbr_compare.scale (read by `cargo xtask scale-report`): one JSON line per member."""
    import json

    from twbr_compare.scale import main

    assert main(["--segments", "1", "--shortening", "off", "--out", str(tmp_path)]) == 0
    row = json.loads(capsys.readouterr().out.strip())
    assert row["model"] == "segmented_twbr_n1" and row["seconds"] > 0
    assert set(row["operations"]) >= {"mass_matrix", "forces", "input_matrix"}
    ir = json.loads((tmp_path / "segmented_twbr_n1.json").read_text())
    assert ir["model"]["name"] == "segmented_twbr_n1"
    assert main(["--segments", "1", "--out", str(tmp_path / "missing")]) == 2
    assert "not a folder" in capsys.readouterr().err
