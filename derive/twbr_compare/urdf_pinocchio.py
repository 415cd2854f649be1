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

import casadi as ca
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


# The same bases as Pinocchio's own root joints: q = (x, y, cos yaw, sin yaw) and
# (position, quaternion x y z w); v the root frame's twist in the root frame.
NATIVE_JOINTS = {"planar": "JointModelPlanar", "floating": "JointModelFreeFlyer"}


def pinocchio_model(
    urdf: Path, lock: tuple[str, ...] = (), base: str = "fixed", native: bool = False
) -> Any:
    if base == "fixed":
        model = pin.buildModelFromUrdf(str(urdf))
    elif native:
        model = pin.buildModelFromUrdf(str(urdf), getattr(pin, NATIVE_JOINTS[base])())
    else:
        root = pin.JointModelComposite()
        for j in BASE_JOINTS[base]:
            root.addJoint(getattr(pin, f"JointModel{j}")())
        model = pin.buildModelFromUrdf(str(urdf), root)
    if lock:
        ids = [model.getJointId(j) for j in lock]
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    return model


def _rot(axis: str, a: ca.SX) -> ca.SX:
    c, s = ca.cos(a), ca.sin(a)
    if axis == "x":
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    if axis == "y":
        return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def native_base_map(base: str) -> ca.Function:
    """``(q_b, q̇_b) ↦ (R, G, Ġ q̇_b)`` of the importer's base coordinates: R the root link's
    rotation and G the map of their rates onto the velocity of Pinocchio's native root
    joint (v = G q̇: the linear velocity in the root frame, Rᵀ ṗ, and for the floating base
    the angular velocity in it, Rᵀ ω), so v̇ = G q̈ + Ġ q̇."""
    nb = len(BASE_JOINTS[base])
    qb, qd = ca.SX.sym("q", nb), ca.SX.sym("qd", nb)
    if base == "planar":
        r = _rot("z", qb[2])
        g = ca.diagcat(r[:2, :2].T, ca.SX(1))
    else:
        rz, ry, rx = _rot("z", qb[3]), _rot("y", qb[4]), _rot("x", qb[5])
        r = rz @ ry @ rx
        # ω = ψ̇ e_z + θ̇ Rz e_y + φ̇ Rz Ry e_x, in the root frame Rᵀ ω.
        e = ca.horzcat(ca.SX([0, 0, 1]), rz[:, 1], (rz @ ry)[:, 0])
        g = ca.diagcat(r.T, r.T @ e)
    gdot = ca.jtimes(g @ qd, qb, qd)
    return ca.Function("base_map", [qb, qd], [r, g, gdot])


def largest_constant(ir: dict[str, Any]) -> float:
    """The largest |constant| of the IR's tapes: the single-precision code compiles only
    where every constant is finite in f32 (below 3.4e38)."""
    largest = 0.0

    def walk(x: Any) -> None:
        nonlocal largest
        if isinstance(x, list):
            if len(x) == 2 and x[0] == "const" and isinstance(x[1], (int, float)):
                largest = max(largest, abs(float(x[1])))
            else:
                for y in x:
                    walk(y)
        elif isinstance(x, dict):
            for y in x.values():
                walk(y)

    walk(ir)
    return largest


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

    if nb:
        pn = pinocchio_model(urdf, lock, base, native=True)
        data_n = pn.createData()
        native = {ident(pn.names[j]): pn.joints[j] for j in range(2, pn.njoints)}
        if sorted(native) != sorted(coords[nb:]) or pn.nv != n:
            raise AssertionError(f"joints differ: twbr {coords}, Pinocchio {sorted(native)}")
        base_map = native_base_map(base)
    worst_native_aba, worst_native_crba = 0.0, 0.0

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
        if nb:
            # The native root joint: v = G q̇ (G the base block of base_map, 1 elsewhere),
            # so its aba is G q̈ + Ġ q̇ and twbr's m is Gᵀ crba G.
            r, gb, gdot = (np.array(z) for z in base_map(q[:nb], v[:nb]))
            qn = pin.neutral(pn)
            if base == "planar":
                qn[:4] = [q[0], q[1], np.cos(q[2]), np.sin(q[2])]
            else:
                qn[:7] = pin.SE3ToXYZQUAT(pin.SE3(r, q[:3]))
            g_full = np.eye(n)
            g_full[:nb, :nb] = gb
            vn_twbr = g_full @ v  # in twbr's order
            # Pinocchio's order: the base first (as in twbr), then each joint's v index.
            order = list(range(nb)) + [native[c].idx_v for c in coords[nb:]]
            vn = np.zeros(n)
            vn[order] = vn_twbr
            for i, c in enumerate(coords[nb:], nb):
                jm = native[c]
                if jm.nq == 2:
                    qn[jm.idx_q : jm.idx_q + 2] = [np.cos(q[i]), np.sin(q[i])]
                else:
                    qn[jm.idx_q] = q[i]
            tau_n = -pn.damping * vn
            for k, i in enumerate(input_joint):
                tau_n[order[i]] += u[k]
            an_ref = pin.aba(pn, data_n, qn, vn, tau_n)[order]
            an_twbr = g_full @ a_twbr
            an_twbr[:nb] += gdot.ravel()
            mn = pin.crba(pn, data_n, qn)
            mn = np.triu(mn) + np.triu(mn, 1).T
            mn_ref = g_full.T @ mn[np.ix_(order, order)] @ g_full
            worst_native_aba = max(
                worst_native_aba, float(np.max(np.abs(an_twbr - an_ref)) / np.max(np.abs(an_ref)))
            )
            worst_native_crba = max(
                worst_native_crba, float(np.max(np.abs(m_twbr - mn_ref)) / np.max(np.abs(mn_ref)))
            )
    return {
        "model": ir["model"]["name"],
        "n": n,
        "samples": samples,
        "aba_rel": worst_aba,
        "crba_rel": worst_crba,
        **(
            {
                "native_root": NATIVE_JOINTS[base],
                "native_aba_rel": worst_native_aba,
                "native_crba_rel": worst_native_crba,
            }
            if nb
            else {}
        ),
        "largest_constant": largest_constant(ir),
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
