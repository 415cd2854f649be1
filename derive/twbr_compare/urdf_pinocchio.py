"""The URDF importer against Pinocchio: a model file written by ``twbr import-urdf`` from a
URDF, derived by ``twbr_derive.pipeline.derive`` and run through ``twbr_export`` (the
IR's tapes as CasADi functions, no Rust), against Pinocchio's ``aba`` (q̈ of
τ = E u − damping·q̇) and ``crba`` (the mass matrix) on the same URDF at random states.

``python -m twbr_compare.urdf_pinocchio --urdf ROBOT.urdf --model FILE.py [--lock J,…]
[--base planar|floating]`` prints one JSON line: the largest relative differences, the
derivation's seconds and the operation counts. Locked joints (``twbr import-urdf --lock``)
are held at zero in Pinocchio by ``buildReducedModel``. A moving base (``--base planar``:
x, y, yaw; ``floating``: x, y, z, then Z-Y-X Euler angles yaw, pitch, roll) is Pinocchio's
root joint as a composite of its elementary joints in that order (PX, PY, RZ or PX, PY, PZ,
RZ, RY, RX), whose q and v are then the importer's base coordinates and their rates. Used by
``tests/test_urdf_import.py``.
"""

from __future__ import annotations

import argparse
import json
import re
import time
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]

from twbr_derive.loader import load_file
from twbr_derive.pipeline import derive
from twbr_export.casadi_export import build


def ident(name: str) -> str:
    """A URDF name as ``twbr import-urdf`` names its coordinate (lower_snake_case)."""
    s = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    return s if s[:1].isalpha() else f"l_{s}"


# The importer's base coordinates, in order, as Pinocchio's elementary joints.
BASE_JOINTS = {
    "planar": ("PX", "PY", "RZ"),
    "floating": ("PX", "PY", "PZ", "RZ", "RY", "RX"),
}


def pinocchio_model(urdf: Path, lock: tuple[str, ...] = (), base: str = "fixed") -> Any:
    if base == "fixed":
        model = pin.buildModelFromUrdf(str(urdf))
    else:
        root = pin.JointModelComposite()
        for j in BASE_JOINTS[base]:
            root.addJoint(getattr(pin, f"JointModel{j}")())
        model = pin.buildModelFromUrdf(str(urdf), root)
    if lock:
        ids = [model.getJointId(j) for j in lock]
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    return model


def compare(
    urdf: Path,
    model_file: Path,
    lock: tuple[str, ...] = (),
    samples: int = 20,
    seed: int = 27,
    base: str = "fixed",
) -> dict[str, Any]:
    """Derives ``model_file`` and compares it with Pinocchio at ``samples`` random states."""
    src = load_file(model_file, model_file.parent)[0]
    t0 = time.perf_counter()
    derived = derive(src.model, src.path, src.source)
    seconds = time.perf_counter() - t0
    exp = build(derived.ir)
    sd, mm = exp.functions["state_derivative"], exp.functions["mass_matrix"]
    p = np.array(exp.functions["default_parameters"]()["p"]).ravel()
    ir = derived.ir
    coords = [c["name"] for c in ir["coordinates"]]
    inputs = [i["name"] for i in ir["inputs"]]
    n = len(coords)

    pm = pinocchio_model(urdf, lock, base)
    data = pm.createData()
    # The base's coordinates are the root joint's q = v, in the order of BASE_JOINTS.
    nb = len(BASE_JOINTS.get(base, ()))
    if [c.startswith("base_") for c in coords] != [i < nb for i in range(n)]:
        raise AssertionError(f"twbr {coords}: not {nb} base coordinates first")
    # twbr coordinate i ↔ Pinocchio joint: its q (1 or, continuous, cos/sin 2) and v index.
    joint_of = {ident(pm.names[j]): j for j in range(1 + (nb > 0), pm.njoints)}
    if sorted(joint_of) != sorted(coords[nb:]) or pm.nv != n:
        raise AssertionError(f"joints differ: twbr {coords}, Pinocchio {sorted(joint_of)}")
    vidx = list(range(nb)) + [pm.joints[joint_of[c]].idx_v for c in coords[nb:]]
    # The inputs act on the joints they name (tau_<joint>, f_<joint>).
    input_joint = [coords.index(re.sub(r"^(tau|f)_", "", u)) for u in inputs]

    rng = np.random.default_rng(seed)
    worst_aba, worst_crba = 0.0, 0.0
    for _ in range(samples):
        q = rng.uniform(-np.pi, np.pi, n)
        v = rng.uniform(-2.0, 2.0, n)
        u = rng.uniform(-1.0, 1.0, len(inputs))
        qp = pin.neutral(pm)
        vp = np.zeros(pm.nv)
        qp[:nb] = q[:nb]
        vp[:nb] = v[:nb]
        for i, c in enumerate(coords[nb:], nb):
            jm = pm.joints[joint_of[c]]
            if jm.nq == 2:  # continuous: (cos q, sin q)
                qp[jm.idx_q : jm.idx_q + 2] = [np.cos(q[i]), np.sin(q[i])]
            else:
                qp[jm.idx_q] = q[i]
            vp[vidx[i]] = v[i]
        tau = -pm.damping * vp
        for k, i in enumerate(input_joint):
            tau[vidx[i]] += u[k]
        a_pin = pin.aba(pm, data, qp, vp, tau)
        m_pin = pin.crba(pm, data, qp)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        x = np.concatenate([q, v])
        xd = np.array(sd(x, u, p)).ravel()
        a_twbr = xd[n:]
        m_twbr = np.array(mm(q, p))
        a_ref = a_pin[vidx]
        m_ref = m_pin[np.ix_(vidx, vidx)]
        worst_aba = max(worst_aba, float(np.max(np.abs(a_twbr - a_ref)) / np.max(np.abs(a_ref))))
        worst_crba = max(worst_crba, float(np.max(np.abs(m_twbr - m_ref)) / np.max(np.abs(m_ref))))
    return {
        "model": ir["model"]["name"],
        "n": n,
        "samples": samples,
        "aba_rel": worst_aba,
        "crba_rel": worst_crba,
        "derive_seconds": round(seconds, 2),
        "operations": derived.operations,
        "state_derivative_operations": exp.ir_operations["state_derivative"],
        "solve": exp.solve,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--urdf", type=Path, required=True)
    ap.add_argument("--model", type=Path, required=True, help="the imported model file")
    ap.add_argument("--lock", default="", help="joints held at zero, comma-separated")
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--base", default="fixed", choices=["fixed", *BASE_JOINTS])
    a = ap.parse_args()
    lock = tuple(j for j in a.lock.split(",") if j)
    print(json.dumps(compare(a.urdf, a.model, lock, a.samples, base=a.base)))


if __name__ == "__main__":
    main()
