"""The models of the Pinocchio comparison of ``cargo xtask bench-peers``: each one derived by
the pipeline into an IR file (codegen turns it into Rust at benchmark time, in a scratch
crate) and built as a Pinocchio model, described for the C++ harness
(``peers/pinocchio/harness.cpp``), with random states both sides read.

``python -m twbr_compare.pinocchio_bench --out DIR [--chain N …] [--angles A …] [--states S]
[--no-urdf]`` (with ``PYTHONPATH=derive``) writes into DIR, per model NAME:

* ``ir/NAME.json``: the IR (``twbr_derive.pipeline.derive``);
* ``NAME.pin``: the Pinocchio model as plain lines the harness rebuilds with ``addJoint``
  and ``appendBodyToJoint`` (no URDF parser in C++: the wheel ships urdfdom's parser
  headers without the ``urdf_model`` headers they include), joint by joint: parent, type,
  placement, inertia; then the map T from twbr's coordinates to Pinocchio's (a permutation,
  times the change to relative angles for the absolute chain) and Pinocchio's joint
  torques of the inputs, T⁻ᵀ E;
* ``NAME.params``: the parameter vector twbr evaluates, one number a line (below);
* ``NAME.states``: S states in twbr's coordinates (q ∈ [−π, π], q̇ ∈ [−2, 2], u ∈ [−1, 1]),
  one line each, round-trip decimals;

and ``models.json``: per model its sizes, the parameter vector twbr evaluates (the defaults
with every joint damping set to 0, since Pinocchio's ``aba`` has no joint damping), the
map T, the derivation's seconds and operation counts.

The models: the chain of ``chain.py`` in relative and in absolute angles (N uniform rods,
joints about y, a torque at the pivot; the Pinocchio model built joint by joint from the
same lengths and masses, in relative angles) and, from URDFs through
``pin.buildModelFromUrdf``, ``docs/examples/planar_chain.py`` and the Unitree Z1
``docs/examples/z1_arm.py`` (gripper locked by ``buildReducedModel``), when
example-robot-data is installed. Not on the regen path.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import sysconfig
import time
from collections.abc import Callable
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


def describe(pm: Any) -> str:
    """The harness's model: ``gravity gx gy gz``, then one line per joint, in Pinocchio's
    order: ``joint NAME PARENT TYPE`` R (9, row-major) t (3) mass lever (3) inertia about
    the centroid (9, row-major)."""
    lines = ["gravity " + " ".join(repr(float(x)) for x in pm.gravity.linear)]
    for j in range(1, pm.njoints):
        kind = pm.joints[j].shortname().removeprefix("JointModel")
        if kind not in JOINT_TYPES:
            raise ValueError(f"joint {pm.names[j]}: type {kind} is not one the harness builds")
        if pm.joints[j].idx_v != j - 1:
            raise ValueError(f"joint {pm.names[j]}: velocity index {pm.joints[j].idx_v}")
        mp, inertia = pm.jointPlacements[j], pm.inertias[j]
        nums = [
            *mp.rotation.ravel(),
            *mp.translation,
            inertia.mass,
            *inertia.lever,
            *inertia.inertia.ravel(),
        ]
        lines.append(f"joint {pm.names[j]} {pm.parents[j]} {kind} " + " ".join(_nums(nums)))
    return "\n".join(lines) + "\n"


def _nums(xs: Any) -> list[str]:
    return [repr(float(x)) for x in np.asarray(xs, dtype=float).ravel()]


def coordinate_map(pm: Any, coords: list[str], joint_name: Callable[[str], str]) -> np.ndarray:
    """The permutation P with Pinocchio's coordinates = P · twbr's: joint j (velocity index
    j − 1) is twbr's coordinate ``joint_name(its name)``."""
    p = np.zeros((len(coords), len(coords)))
    for j in range(1, pm.njoints):
        p[j - 1, coords.index(joint_name(pm.names[j]))] = 1.0
    return p


def relative_from_absolute(n: int) -> np.ndarray:
    """L⁻¹: the relative angles q of a chain from its absolute angles θ (θ = L q, L lower
    triangular of ones), q_1 = θ_1, q_i = θ_i − θ_(i−1)."""
    return np.eye(n) - np.eye(n, k=-1)


def write_states(path: Path, n: int, nu: int, count: int, seed: int) -> None:
    """`count` random states of `n` coordinates and `nu` inputs (the header `count n nu`)."""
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
    joint_name: Callable[[str], str],
    states: int,
    change: np.ndarray | None = None,
) -> dict[str, Any]:
    """Derives ``mdl``, writes its IR, Pinocchio description, parameters and states; its
    manifest entry. Pinocchio's coordinates are ``change · P`` times twbr's (P the
    permutation of :func:`coordinate_map`; ``change`` the identity unless given)."""
    t0 = time.perf_counter()
    d = pipeline.derive(mdl, rel, source)
    seconds = time.perf_counter() - t0
    ir = d.ir
    name = ir["model"]["name"]
    (out / "ir" / f"{name}.json").write_text(dumps(ir) + "\n", encoding="utf-8")
    coords = [c["name"] for c in ir["coordinates"]]
    inputs = [i["name"] for i in ir["inputs"]]
    n, nu = len(coords), len(inputs)
    if pm.nv != n or pm.nq != n:
        raise ValueError(f"{name}: Pinocchio has nq = {pm.nq}, nv = {pm.nv}; twbr {n}")
    t = coordinate_map(pm, coords, joint_name)
    if change is not None:
        t = change @ t
    # twbr's input matrix: input tau_J is the torque of joint J, the chains' one torque
    # ("tau") the one at the pivot (coordinate 1); Pinocchio's torques τ = T⁻ᵀ E u, since
    # both do the same work (τ · T q̇ = (E u) · q̇).
    e = np.zeros((n, nu))
    for k, u in enumerate(inputs):
        joint = coords[0] if u == "tau" else re.sub(r"^(tau|f)_", "", u)
        if joint not in coords:
            raise ValueError(f"{name}: input {u} names no coordinate")
        e[coords.index(joint), k] = 1.0
    e_pin = np.linalg.solve(t.T, e)
    params = ir["parameters"]
    zeroed = [p["name"] for p in params if re.fullmatch(r"c_\w+", p["name"])]
    values = [0.0 if p["name"] in zeroed else float(p["default"]) for p in params]
    text = describe(pm)
    text += "map " + " ".join(_nums(t)) + "\n"
    text += f"inputs {nu} " + " ".join(_nums(e_pin)) + "\n"
    (out / f"{name}.pin").write_text(text, encoding="utf-8")
    (out / f"{name}.params").write_text("\n".join(repr(v) for v in values) + "\n", encoding="utf-8")
    write_states(out / f"{name}.states", n, nu, states, SEED + n)
    return {
        "name": name,
        "label": label,
        "nq": n,
        "nu": nu,
        "params": values,
        "zeroed": zeroed,
        "map": t.tolist(),
        "derive_seconds": round(seconds, 2),
        "operations": d.operations,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twbr_compare.pinocchio_bench", description=__doc__)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--chain", type=int, nargs="*", default=DEFAULT_CHAIN, metavar="N")
    ap.add_argument(
        "--angles", nargs="+", choices=chain.ANGLES, default=list(chain.ANGLES), metavar="A"
    )
    ap.add_argument("--states", type=int, default=1000)
    ap.add_argument("--no-urdf", action="store_true", help="only the chains")
    a = ap.parse_args(argv)
    (a.out / "ir").mkdir(parents=True, exist_ok=True)
    for old in (a.out / "ir").glob("*.json"):
        old.unlink()
    models = []
    src = Path(chain.__file__)
    for angles in a.angles:
        for n in a.chain:
            print(
                f"pinocchio_bench: deriving the chain of {n} rods, {angles} angles",
                file=sys.stderr,
                flush=True,
            )
            absolute = angles == "absolute"
            models.append(
                emit(
                    a.out,
                    chain.build_chain(n, angles),
                    src.relative_to(ROOT).as_posix(),
                    src.read_bytes(),
                    chain_pinocchio(n),
                    f"chain of {n} rods, {angles} angles",
                    # Pinocchio's joint q_i is rod i's relative angle; θ_i in absolute angles.
                    (lambda s: s.replace("q_", "theta_")) if absolute else (lambda s: s),
                    a.states,
                    relative_from_absolute(n) if absolute else None,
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
