"""The self-checks never reject a correct derivation and still catch every wrong one."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from test_model_errors import cart_pole, expect

from twbr_derive import checks
from twbr_derive.lagrange import lagrange
from twbr_derive.loader import load_file
from twbr_derive.model import Model
from twbr_derive.pipeline import constrained
from twbr_derive.routh import Reduced, reduce

ROOT = Path(__file__).resolve().parents[2]


def coin() -> Model:
    return constrained(load_file(ROOT / "derive/models/rolling_disc.py", ROOT)[0].model)


def test_a_model_with_a_coordinate_singularity_derives_and_reports_it() -> None:
    """rolling_disc (z–x–y chain: yaw and spin axes align at a lean of ±π/2) passes; the
    samples at the singularity are counted and named, not failed."""
    mdl = coin()
    red = reduce(mdl, lagrange(mdl))
    report = checks.self_check(mdl, red, np.random.default_rng(1))
    assert report.singular_samples > 0
    assert "1.570796" in report.singular_example  # θ = π/2
    assert "coordinate singularity" in report.summary()
    assert report.max_power_residual < 1e-12


def test_identities_hold_at_and_next_to_the_singularity_where_a_solve_does_not() -> None:
    """Next to θ = ±π/2 m is nearly singular; the old check (q̈r from a solve with m, then
    d/dt(T+U) against the supplied power) amplifies round-off by cond(m), the identities
    without a solve stay at round-off."""
    mdl = coin()
    red = reduce(mdl, lagrange(mdl))
    ev = checks._Evaluator(mdl, red)
    q, qr, p = mdl.q(), mdl.qr_dot(), mdl.p()
    acc = ca.SX.sym("acc", 3)
    energy = red.kinetic + red.potential
    de_dt = ca.jtimes(energy, q, red.velocity_map @ qr) + ca.jtimes(energy, qr, acc)
    old = ca.Function("old", [q, qr, p, acc], [red.mass_matrix, red.forces, de_dt])
    pv = np.array([x.default for x in mdl.parameters])
    worst_old = 0.0
    for lean in (np.pi / 2, np.pi / 2 - 1e-5, -np.pi / 2 + 1e-6):
        qv, qrv = np.array([0.3, -0.2, 1.0, lean, 0.7]), np.array([1.5, -2.0, 30.0])
        ids = ev.identities(qv, qrv, np.zeros(0), pv)
        assert ids.worst()[1] < 1e-12, ids
        m, f, _ = (np.array(x) for x in old(qv, qrv, pv, np.zeros(3)))
        if abs(lean) != np.pi / 2:
            a = np.linalg.solve(m, f.ravel())
            de = float(old(qv, qrv, pv, a)[2])
            worst_old = max(worst_old, abs(de) / float(np.abs(qrv * f.ravel()).sum()))
    print(f"old solve-based balance next to the singularity: relative residual {worst_old:.2e}")
    assert worst_old > 1e-9  # what used to reject a valid model


def corrupt(monkeypatch: pytest.MonkeyPatch, **changes: object) -> None:
    real = checks.self_check

    def corrupted(model: Model, red: Reduced, rng: np.random.Generator) -> object:
        fields = {**red.__dict__}
        for k, fn in changes.items():
            fields[k] = fn(fields[k])  # type: ignore[operator]
        return real(model, Reduced(**fields), rng)

    monkeypatch.setattr("twbr_derive.pipeline.self_check", corrupted)


def test_a_wrong_off_diagonal_mass_entry_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    def scale_m12(m: ca.SX) -> ca.SX:
        m = ca.SX(m)
        m[0, 1] = 1.2 * m[0, 1]
        m[1, 0] = 1.2 * m[1, 0]
        return m

    corrupt(monkeypatch, mass_matrix=scale_m12)
    expect(None, "mass matrix m", "fails along m12")


def test_a_wrong_diagonal_mass_entry_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    corrupt(monkeypatch, mass_matrix=lambda m: m * ca.DM([[1, 1], [1, 1.01]]))
    expect(None, "mass matrix m", "fails along m22")


def test_a_wrong_input_matrix_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    corrupt(monkeypatch, input_matrix=lambda se: se * 1.001)
    expect(None, "input matrix SE", "x_dot (se1)")


def test_a_wrong_force_is_caught_and_named(monkeypatch: pytest.MonkeyPatch) -> None:
    corrupt(monkeypatch, forces=lambda f: f + ca.vertcat(1e-6, 0))
    expect(None, "power balance", "x_dot (f1)")


def test_an_indefinite_mass_matrix_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    corrupt(monkeypatch, mass_matrix=lambda m: m * ca.DM([[1, 1], [1, -1]]))
    expect(None, "mass matrix m", "not positive definite")


def test_a_mass_matrix_singular_everywhere_fails_clearly() -> None:
    """A massless pole: m singular at every sample — not a coordinate singularity."""
    expect(
        None, "mass matrix m", "singular, so not positive definite, at 200 of 200", mass_pole=0.0
    )


def test_the_cart_pole_passes_with_round_off_residuals() -> None:
    mdl = constrained(cart_pole())
    report = checks.self_check(mdl, reduce(mdl, lagrange(mdl)), np.random.default_rng(0))
    assert report.singular_samples == 0 and report.max_power_residual < 1e-13
