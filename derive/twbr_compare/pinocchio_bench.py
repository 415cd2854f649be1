"""The models of the Pinocchio comparison of ``cargo xtask bench-peers``: each one derived by
the pipeline into an IR file (codegen turns it into Rust at benchmark time, in a scratch
crate) and built as a Pinocchio model, described for the C++ harness
(``peers/pinocchio/harness.cpp``), with random states both sides read.

``python -m twbr_compare.pinocchio_bench --out DIR [--chain N …] [--states S] [--no-urdf]``
(with ``PYTHONPATH=derive``) writes into DIR, per model NAME:

* ``ir/NAME.json``: the IR (``twbr_derive.pipeline.derive``);
* ``NAME.pin``: the Pinocchio model as plain lines the harness rebuilds with ``addJoint``
  and ``appendBodyToJoint`` (no URDF parser in C++: cmeel's Pinocchio ships without the
  urdfdom headers), joint by joint: parent, type, placement, inertia, twbr's coordinate;
* ``NAME.params``: the parameter vector twbr evaluates, one number a line (below);
* ``NAME.states``: S states in twbr's order (q ∈ [−π, π], q̇ ∈ [−2, 2], u ∈ [−1, 1]), one
  line each, round-trip decimals;

and ``models.json``: per model its sizes, the parameter vector twbr evaluates (the defaults
with every joint damping set to 0, since Pinocchio's ``aba`` has no joint damping), the
joint of each input, the derivation's seconds and operation counts.

The models: the chain of ``chain.py`` in relative angles (N uniform rods, joints about y, a
torque at the pivot; the Pinocchio model built joint by joint from the same lengths and
masses) and, from URDFs through ``pin.buildModelFromUrdf``, ``docs/examples/planar_chain.py``
and the Unitree Z1 ``docs/examples/z1_arm.py`` (gripper locked by ``buildReducedModel``),
when example-robot-data is installed. Not on the regen path.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import sysconfig
import time
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]

from twbr_compare import chain
from twbr_compare.urdf_pinocchio import ident, pinocchio_model
from twbr_derive import pipeline
from twbr_derive.irjson import dumps
from twbr_derive.loader import load_file

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "docs" / "examples"
DEFAULT_CHAIN = [2, 4, 8, 16, 32]
SEED = 27
# The joint types the harness rebuilds (Pinocchio's short names without "JointModel").
JOINT_TYPES = ("RX", "RY", "RZ", "PX", "PY", "PZ")


def z1_urdf() -> Path:
    """The Z1 of example-robot-data in the cmeel prefix (may be missing)."""
    return (
        Path(sysconfig.get_paths()["purelib"])
        / "cmeel.prefix/share/example-robot-data/robots/z1_description/urdf/z1.urdf"
    )


def chain_pinocchio(n: int) -> Any:
    """The chain of ``chain.build_chain(n, "relative")`` at its default parameters as a
    Pinocchio model: rod i a revolute joint about y at the lower end of rod i − 1, its
    centroid half a length down, inertia m l²/12 about x and y."""
    m, length = 1.0 / n, 1.0 / n
    model = pin.Model()
    parent = 0
    for i in range(n):
        placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, -length if i else 0.0]))
        parent = model.addJoint(parent, pin.JointModelRY(), placement, f"q_{i + 1}")
        inertia = pin.Inertia(
            m, np.array([0.0, 0.0, -length / 2]), np.diag([m * length**2 / 12] * 2 + [0.0])
        )
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    return model


def describe(pm: Any, coords: list[str], joint_name: Any) -> str:
    """The harness's model file: ``gravity gx gy gz``, then one line per joint, in
    Pinocchio's order: ``joint NAME PARENT TYPE COORD`` R (9, row-major) t (3) mass
    lever (3) inertia about the centroid (9, row-major)."""
    lines = ["gravity " + " ".join(repr(float(x)) for x in pm.gravity.linear)]
    for j in range(1, pm.njoints):
        kind = pm.joints[j].shortname().removeprefix("JointModel")
        if kind not in JOINT_TYPES:
            raise ValueError(f"joint {pm.names[j]}: type {kind} is not one the harness builds")
        coord = coords.index(joint_name(pm.names[j]))
        mp, inertia = pm.jointPlacements[j], pm.inertias[j]
        nums = [
            *mp.rotation.ravel(),
            *mp.translation,
            inertia.mass,
            *inertia.lever,
            *inertia.inertia.ravel(),
        ]
        lines.append(
            f"joint {pm.names[j]} {pm.parents[j]} {kind} {coord} "
            + " ".join(repr(float(x)) for x in nums)
        )
    return "\n".join(lines) + "\n"


def write_states(path: Path, n: int, nu: int, count: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    rows = [f"{count} {n} {nu}"]
    for _ in range(count):
        x = np.concatenate(
            [rng.uniform(-np.pi, np.pi, n), rng.uniform(-2.0, 2.0, n), rng.uniform(-1.0, 1.0, nu)]
        )
        rows.append(" ".join(repr(float(v)) for v in x))
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


def emit(
    out: Path,
    mdl: Any,
    rel: str,
    source: bytes,
    pm: Any,
    label: str,
    joint_name: Any,
    states: int,
) -> dict[str, Any]:
    """Derives ``mdl``, writes its IR, Pinocchio description and states; its manifest entry."""
    t0 = time.perf_counter()
    d = pipeline.derive(mdl, rel, source)
    seconds = time.perf_counter() - t0
    ir = d.ir
    name = ir["model"]["name"]
    (out / "ir" / f"{name}.json").write_text(dumps(ir) + "\n", encoding="utf-8")
    coords = [c["name"] for c in ir["coordinates"]]
    inputs = [i["name"] for i in ir["inputs"]]
    n = len(coords)
    if pm.nv != n or pm.nq != n:
        raise ValueError(f"{name}: Pinocchio has nq = {pm.nq}, nv = {pm.nv}; twbr {n}")
    # Input k acts on the joint it names (tau_<joint>); the chain's one torque on joint 1.
    input_coord = [
        coords.index(re.sub(r"^(tau|f)_", "", u)) if re.sub(r"^(tau|f)_", "", u) in coords else 0
        for u in inputs
    ]
    params = ir["parameters"]
    zeroed = [p["name"] for p in params if re.fullmatch(r"c_\w+", p["name"])]
    values = [0.0 if p["name"] in zeroed else float(p["default"]) for p in params]
    text = describe(pm, coords, joint_name)
    text += "inputs " + " ".join(str(i) for i in input_coord) + "\n"
    (out / f"{name}.pin").write_text(text, encoding="utf-8")
    (out / f"{name}.params").write_text("\n".join(repr(v) for v in values) + "\n", encoding="utf-8")
    write_states(out / f"{name}.states", n, len(inputs), states, SEED + n)
    return {
        "name": name,
        "label": label,
        "nq": n,
        "nu": len(inputs),
        "params": values,
        "zeroed": zeroed,
        "input_coordinate": input_coord,
        "derive_seconds": round(seconds, 2),
        "operations": d.operations,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twbr_compare.pinocchio_bench", description=__doc__)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--chain", type=int, nargs="*", default=DEFAULT_CHAIN, metavar="N")
    ap.add_argument("--states", type=int, default=1000)
    ap.add_argument("--no-urdf", action="store_true", help="only the chains")
    a = ap.parse_args(argv)
    (a.out / "ir").mkdir(parents=True, exist_ok=True)
    for old in (a.out / "ir").glob("*.json"):
        old.unlink()
    models = []
    src = Path(chain.__file__)
    for n in a.chain:
        print(f"pinocchio_bench: deriving the chain of {n} rods", file=sys.stderr, flush=True)
        models.append(
            emit(
                a.out,
                chain.build_chain(n, "relative"),
                src.relative_to(ROOT).as_posix(),
                src.read_bytes(),
                chain_pinocchio(n),
                f"chain of {n} rods",
                lambda s: s,
                a.states,
            )
        )
    urdfs: list[tuple[str, Path, tuple[str, ...], str]] = [
        ("planar_chain.py", EXAMPLES / "planar_chain.urdf", (), "`planar_chain.urdf` (4 rods)")
    ]
    if z1_urdf().is_file():
        urdfs.append(("z1_arm.py", z1_urdf(), ("jointGripper",), "Unitree Z1 arm (6 joints)"))
    else:
        print(f"pinocchio_bench: {z1_urdf()} is missing: no Z1", file=sys.stderr)
    for file, urdf, lock, label in [] if a.no_urdf else urdfs:
        print(f"pinocchio_bench: deriving {file}", file=sys.stderr, flush=True)
        ms = load_file(EXAMPLES / file, ROOT)[0]
        models.append(
            emit(
                a.out,
                ms.model,
                ms.path,
                ms.source,
                pinocchio_model(urdf, lock),
                label,
                ident,
                a.states,
            )
        )
    manifest = {"pinocchio": pin.__version__, "states": a.states, "models": models}
    (a.out / "models.json").write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
