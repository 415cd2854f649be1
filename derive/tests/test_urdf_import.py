"""The URDF importer (``twbr import-urdf``, issue 27) against Pinocchio on the same URDF.

The model files are the importer's output, committed next to their URDF (docs/examples/;
``cargo test -p twbr-cli`` checks that the importer still writes them byte for byte).
Each is derived by the pipeline and run through twbr_export's CasADi functions; at random
states its state derivative equals Pinocchio's ``aba`` and its mass matrix ``crba`` to
1e-10 relative (``twbr_compare.urdf_pinocchio``).

* the planar chain (docs/examples/planar_chain.urdf: four rods about y, relative angles,
  damped joints, a fixed tip merged into the last rod): always, about a second of CPU;
* tests/data/spatial_mix.urdf (a revolute joint about a skewed axis, a prismatic one, a
  continuous one about (1 1 1)/√3, rpy origins, non-principal inertias, a fixed link
  merged): always, about 2.5 s;
* the two real arms of example-robot-data, only with ``TWBR_URDF_ARM=1`` (their
  derivations take seconds to tens of seconds; docs/testing.md): the Unitree Z1 (six
  joints about z, y, y, y, z, x, non-principal inertias, the gripper locked) and the
  Franka Emika Panda (seven joints, each about z of a frame turned by ±90° about x from
  the one before, non-principal inertias, joint damping, zero-mass links, the two fingers
  locked: the second mimics the first, which the importer refuses unless both are locked);
* the moving bases (``--base planar``, ``--base floating``) of tests/data/free_pair.urdf (a
  root with mass, an offset centroid and a turned non-principal inertia, one arm), against
  Pinocchio with the base as a composite root joint and as Pinocchio's own planar and
  free-flyer joints: about 3 s together.

A two-wheeled robot's URDF written by hand, tests/data/twbr_wheeled.urdf (Hominid 1 of
Table 1, the URDF way), imported with ``--base balancing --rolling-disc
wheel_left,wheel_right``: its state derivative equals the committed ``flexible_twbr_rolling``
(k = F = 0, which URDF cannot say) after the change of coordinates
(``twbr_compare.urdf_wheeled``), about 2 s; and so does tests/data/twbr_wheeled_turned.urdf,
the same robot turned by −90° about z in every frame (its axle along the root link's x),
which the importer must turn back onto the heading frame.
"""

from __future__ import annotations

import os
import sysconfig
from pathlib import Path

import pytest

from twbr_compare import urdf_wheeled
from twbr_compare.urdf_pinocchio import compare

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "docs" / "examples"
ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
Z1 = ROBOTS / "z1_description/urdf/z1.urdf"
PANDA = ROBOTS / "panda_description/urdf/panda.urdf"
ARM = pytest.mark.skipif(os.environ.get("TWBR_URDF_ARM") != "1", reason="slow: TWBR_URDF_ARM=1")


def installed(urdf: Path) -> None:
    if not urdf.is_file():
        pytest.fail(
            f"{urdf} is missing: install example-robot-data with "
            "derive/.venv/bin/python -m pip install -r derive/requirements-urdf-arm.txt"
        )


def test_planar_chain_matches_pinocchio() -> None:
    r = compare(EXAMPLES / "planar_chain.urdf", EXAMPLES / "planar_chain.py")
    print(r)
    assert r["n"] == 4
    assert r["aba_rel"] <= 1e-10, r
    assert r["crba_rel"] <= 1e-10, r


def test_skewed_axes_prismatic_continuous_match_pinocchio() -> None:
    r = compare(
        ROOT / "tests/data/spatial_mix.urdf", ROOT / "tests/data/spatial_mix.py", samples=10
    )
    print(r)
    assert r["n"] == 3
    assert r["aba_rel"] <= 1e-10, r
    assert r["crba_rel"] <= 1e-10, r
    # Decimal constants (rpy, skewed axes) leave no constant beyond f32's range (3.4e38).
    assert r["largest_constant"] < 1e12, r


@ARM
def test_spatial_arm_matches_pinocchio() -> None:
    installed(Z1)
    r = compare(Z1, EXAMPLES / "z1_arm.py", lock=("jointGripper",), samples=10)
    print(r)
    assert r["n"] == 6
    assert r["aba_rel"] <= 1e-10, r
    assert r["crba_rel"] <= 1e-10, r
    assert r["largest_constant"] < 1e12, r  # the f32 code compiles (below 3.4e38)


@ARM
def test_seven_joint_arm_matches_pinocchio() -> None:
    installed(PANDA)
    r = compare(
        PANDA,
        EXAMPLES / "panda_arm.py",
        lock=("panda_finger_joint1", "panda_finger_joint2"),
        samples=10,
    )
    print(r)
    assert r["n"] == 7
    assert r["aba_rel"] <= 1e-10, r
    assert r["crba_rel"] <= 1e-10, r
    assert r["largest_constant"] < 1e12, r  # the f32 code compiles (below 3.4e38)


@pytest.mark.parametrize("base", ["planar", "floating"])
def test_moving_bases_match_pinocchio(base: str) -> None:
    r = compare(
        ROOT / "tests/data/free_pair.urdf",
        ROOT / f"tests/data/free_pair_{base}.py",
        samples=10,
        base=base,
    )
    print(r)
    assert r["n"] == {"planar": 4, "floating": 7}[base]
    assert r["aba_rel"] <= 1e-10, r
    assert r["crba_rel"] <= 1e-10, r
    # And against Pinocchio's own JointModelPlanar / JointModelFreeFlyer (cos/sin and
    # quaternion q, the twist in the root frame as v), through v = G(q) q̇.
    assert (
        r["native_root"] == {"planar": "JointModelPlanar", "floating": "JointModelFreeFlyer"}[base]
    )
    assert r["native_aba_rel"] <= 1e-10, r
    assert r["native_crba_rel"] <= 1e-10, r


@pytest.mark.parametrize("model", ["twbr_wheeled", "twbr_wheeled_turned"])
def test_wheeled_urdf_is_the_papers_robot(model: str) -> None:
    r = urdf_wheeled.compare(samples=20, model=ROOT / f"tests/data/{model}.py")
    assert r["model"] == model
    print(r)
    assert r["quasi_velocities"] == ["base_s_dot", "base_yaw_dot", "base_pitch_dot", "waist_dot"]
    assert r["state_derivative_rel"] <= 1e-10, r
    # The wheels' rows are derived from the contact, the track 0.4 m from the joint origins.
    (rows,) = r["constraints"]
    assert "rolling(wheel_left)" in rows and "base_yaw_dot/5" in rows, rows
