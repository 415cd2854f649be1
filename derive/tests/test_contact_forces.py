"""The contact problem of the rolling discs (twbr_derive.contact_forces), in the derivation.

At rest the ground carries the weight: the coin upright at rest has N = m g and no
tangential force; Hominid (rolling A) upright at rest without roll friction carries its
weight on two equal normal loads. A typed A that disagrees with the discs gets a reason
and no tape; a model without discs no ``contact``.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np

from twbr_derive import loader
from twbr_derive.contact_forces import contact_ir, contact_problem, staged_solve
from twbr_derive.lagrange import lagrange
from twbr_derive.model import Model
from twbr_derive.pipeline import constrained
from twbr_derive.routh import reduce

ROOT = Path(__file__).resolve().parents[2]


def _model(file: str, name: str) -> Model:
    for ms in loader.load_file(ROOT / "derive" / "models" / f"{file}.py", ROOT):
        if ms.model.name == name:
            return constrained(ms.model)
    raise AssertionError(name)


def _at_rest(mdl: Model, q: list[float], changes: dict[str, float]) -> np.ndarray:
    red = reduce(mdl, lagrange(mdl))
    pr = contact_problem(mdl, red)
    n, k, n_u, _ = mdl.sizes()
    p = np.array([x.default for x in mdl.parameters], dtype=float)
    for name, v in changes.items():
        p[[x.name for x in mdl.parameters].index(name)] = v
    fn = ca.Function(
        "c", [mdl.q(), mdl.qr_dot(), pr.qr_ddot, mdl.u(), mdl.p()], [pr.jt, pr.residual]
    )
    g, r = (np.array(x) for x in fn(q, np.zeros(k), np.zeros(k), np.zeros(n_u), p))
    return staged_solve(g, r.ravel(), n)


def test_the_coin_upright_at_rest_carries_its_weight() -> None:
    forces = _at_rest(_model("rolling_disc", "rolling_disc"), [0.3, -0.2, 0.7, 0.0, 1.1], {})
    assert abs(forces[0] - 0.1 * 9.8) < 1e-12
    assert np.abs(forces[1:]).max() < 1e-12


def test_hominid_at_rest_without_roll_friction_has_two_equal_normal_loads() -> None:
    mdl = _model("flexible_twbr", "flexible_twbr_rolling")
    forces = _at_rest(mdl, [0.5, 1.0, 0.4, 0.0, 0.0, 0.3, -0.3], {"f_roll": 0.0})
    weight = (10 + 10 + 2 * 1.5) * 9.8
    assert abs(forces[0] - weight / 2) < 1e-9 * weight
    assert abs(forces[4] - weight / 2) < 1e-9 * weight
    assert np.abs(forces[[1, 3, 5, 7]]).max() < 1e-9 * weight


def test_a_typed_a_that_disagrees_is_refused_and_a_model_without_discs_has_no_contact() -> None:
    mdl = _model("flexible_twbr", "flexible_twbr")
    red = reduce(mdl, lagrange(mdl))
    contact, tapes = contact_ir(mdl, red, np.random.default_rng(0))
    assert contact is not None and tapes == []
    assert contact["wheels"] == ["wheel_l", "wheel_r"]
    assert "typed row(s) 2, 3 are not implied by rolling" in contact["refused"]
    pendulum = _model("double_pendulum", "double_pendulum")
    assert contact_ir(pendulum, reduce(pendulum, lagrange(pendulum)), np.random.default_rng(0)) == (
        None,
        [],
    )
