"""A two-wheeled robot's URDF, imported, against the paper's robot: ``tests/data/twbr_wheeled.urdf``
(Hominid 1 of Table 1 written by hand the URDF way) imported by ``twbr import-urdf --base
balancing --rolling-disc wheel_left,wheel_right`` into ``tests/data/twbr_wheeled.py``, derived
by the pipeline, against the committed IR of ``flexible_twbr_rolling`` (the paper's robot with
A derived from the rolling of its wheels), both run through twbr_export's CasADi functions.

What URDF cannot say is switched off in the reference: the waist spring (k = 0) and the
rolling friction (F = 0); the waist damping c is the URDF's joint damping. The imported
model's angles are the URDF's, each joint relative to its parent link, so the change of
coordinates is linear and constant (``T`` on q, ``C`` on the quasi-velocities):

    x, y, α = base_x, base_y, base_yaw          (P0, the midpoint of the wheel centres)
    θ_b1 = base_pitch                           (the chassis is the root link)
    θ_b2 = base_pitch + waist                   (the trunk relative to the chassis)
    φ_l, φ_r = base_pitch + wheel_{left,right}_joint
    ṙ0, α̇, θ̇_b1, θ̇_b2 = base_s_dot, base_yaw_dot, base_pitch_dot, base_pitch_dot + waist_dot

and the wheel motors' torques are the wheel joints' torques (reaction on the chassis, as E
(16)). At random states x_i of the imported model, ẋ_ref(T x_i) = diag(T, C) ẋ_i.

``python -m twbr_compare.urdf_wheeled`` prints one JSON line: the largest relative difference
of the state derivatives, the derivation's seconds and the operation counts.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from twbr_derive.loader import load_file
from twbr_derive.pipeline import derive
from twbr_export.casadi_export import build

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "tests/data/twbr_wheeled.py"
REFERENCE = ROOT / "crates/twbr-model/ir/flexible_twbr_rolling.json"

# Reference coordinate ← imported coordinates (each a sum with coefficient 1).
Q_MAP: dict[str, tuple[str, ...]] = {
    "x": ("base_x",),
    "y": ("base_y",),
    "alpha": ("base_yaw",),
    "theta_b1": ("base_pitch",),
    "theta_b2": ("base_pitch", "waist"),
    "phi_l": ("base_pitch", "wheel_left_joint"),
    "phi_r": ("base_pitch", "wheel_right_joint"),
}
QR_MAP: dict[str, tuple[str, ...]] = {
    "r0_dot": ("base_s_dot",),
    "alpha_dot": ("base_yaw_dot",),
    "theta_b1_dot": ("base_pitch_dot",),
    "theta_b2_dot": ("base_pitch_dot", "waist_dot"),
}
U_MAP: dict[str, tuple[str, ...]] = {
    "tau_l": ("tau_wheel_left_joint",),
    "tau_r": ("tau_wheel_right_joint",),
}
# Reference parameters that URDF cannot express; g is the paper's.
REFERENCE_PARAMETERS = {"k": 0.0, "f_roll": 0.0}
IMPORTED_PARAMETERS = {"g": 9.8}


def _names(ir: dict[str, Any], key: str) -> list[str]:
    return [str(x["name"]) for x in ir[key]]


def _matrix(rows: list[str], cols: list[str], spec: dict[str, tuple[str, ...]]) -> np.ndarray:
    """The 0/1 matrix of ``spec`` (row name ← the column names it sums)."""
    if sorted(spec) != sorted(rows):
        raise AssertionError(f"reference {rows}, mapped {sorted(spec)}")
    t = np.zeros((len(rows), len(cols)))
    for i, r in enumerate(rows):
        for c in spec[r]:
            t[i, cols.index(c)] = 1.0
    return t


def _parameters(ir: dict[str, Any], values: dict[str, float]) -> np.ndarray:
    p = np.array([float(x["default"]) for x in ir["parameters"]])
    names = _names(ir, "parameters")
    for k, v in values.items():
        p[names.index(k)] = v
    return p


def compare(samples: int = 20, seed: int = 27, model: Path = MODEL) -> dict[str, Any]:
    """Derives the imported ``model`` (by default tests/data/twbr_wheeled.py) and compares
    it with flexible_twbr_rolling at random states."""
    src = load_file(model, ROOT)[0]
    t0 = time.perf_counter()
    derived = derive(src.model, src.path, src.source)
    seconds = time.perf_counter() - t0
    ir_i = derived.ir
    ir_r = json.loads(REFERENCE.read_text())
    sd_i = build(ir_i).functions["state_derivative"]
    sd_r = build(ir_r).functions["state_derivative"]
    q_i, qr_i, u_i = (_names(ir_i, k) for k in ("coordinates", "quasi_velocities", "inputs"))
    q_r, qr_r, u_r = (_names(ir_r, k) for k in ("coordinates", "quasi_velocities", "inputs"))
    t_q, t_qr, t_u = _matrix(q_r, q_i, Q_MAP), _matrix(qr_r, qr_i, QR_MAP), _matrix(u_r, u_i, U_MAP)
    t_x = np.block(
        [[t_q, np.zeros((len(q_r), len(qr_i)))], [np.zeros((len(qr_r), len(q_i))), t_qr]]
    )
    p_i = _parameters(ir_i, IMPORTED_PARAMETERS)
    p_r = _parameters(ir_r, REFERENCE_PARAMETERS)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        x = np.concatenate(
            [rng.uniform(-np.pi, np.pi, len(q_i)), rng.uniform(-2.0, 2.0, len(qr_i))]
        )
        u = rng.uniform(-1.0, 1.0, len(u_i))
        xd_i = np.array(sd_i(x, u, p_i)).ravel()
        xd_r = np.array(sd_r(t_x @ x, t_u @ u, p_r)).ravel()
        worst = max(worst, float(np.max(np.abs(t_x @ xd_i - xd_r)) / np.max(np.abs(xd_r))))
    return {
        "model": ir_i["model"]["name"],
        "coordinates": q_i,
        "quasi_velocities": qr_i,
        "samples": samples,
        "state_derivative_rel": worst,
        "derive_seconds": round(seconds, 2),
        "operations": derived.operations,
        "constraints": [n for n in ir_i["notes"] if n.startswith("constraints A")],
    }


def main() -> None:
    print(json.dumps(compare()))


if __name__ == "__main__":
    main()
