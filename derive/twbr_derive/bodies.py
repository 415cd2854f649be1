"""Body poses for drawing: the IR function ``body_poses(q, p)`` and the IR's ``bodies``.

For every declared body (in declaration order) the tape gives its centroid r(q) in
{OXYZ}, its orientation R(q) (the product of its chain of elementary rotations (6), body
frame → {OXYZ}), its mass and principal inertias (7) and the dims of its declared shape;
for every rolling disc (in body order) its contact point P = r_c + ρ d
(:func:`twbr_derive.contact.contact_point`). Outputs, column-major like every output:

* ``positions`` 3×nb: column j is r of body j;
* ``rotations`` 3×3nb: columns 3j…3j+2 are R of body j;
* ``contacts`` 3×nd: column i is P of the i-th rolling disc;
* ``inertias`` 4×nb: column j is (m, Jxx, Jyy, Jzz) of body j;
* ``dims`` 3×nb: column j is the radius of a disc, the dims of a declared shape
  (:data:`twbr_derive.model.SHAPE_DIMS`, zero-padded), zero otherwise.

The IR's ``bodies`` lists, per body, its name, how it is drawn (``disc``, ``box``,
``cylinder``, ``sphere`` or ``inertia``: the box of its mass and inertias), the axis of a
disc's axle or a cylinder (else null) and its colour (or null). Drawing only: nothing here
enters the equations.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from .contact import contact_point
from .model import Body, Model, chain_rotation
from .tape import build_tape


def rotation(body: Body) -> ca.SX:
    """R = R_1(a_1)·R_2(a_2)·… of a body's chain of elementary rotations (6)."""
    return chain_rotation(body.rotations)


def _dims(model: Model, body: Body) -> ca.SX:
    out = ca.SX.zeros(3, 1)
    disc = next((d for d in model.rolling_discs if d.body == body.name), None)
    shape = next((s for s in model.shapes if s.body == body.name), None)
    if disc is not None:
        out[0] = disc.radius
    elif shape is not None:
        for i, d in enumerate(shape.dims):
            out[i] = d
    return out


def body_poses_tape(model: Model) -> dict[str, Any]:
    """The IR function ``body_poses(q, p)`` (see the module docstring)."""
    bodies = model.bodies
    discs = [d for b in bodies for d in model.rolling_discs if d.body == b.name]

    def row(columns: list[ca.SX], rows: int) -> ca.SX:
        return ca.horzcat(*columns) if columns else ca.SX(rows, 0)

    positions = row([b.position for b in bodies], 3)
    rotations = row([rotation(b) for b in bodies], 3)
    contacts = row([contact_point(model, d) for d in discs], 3)
    inertias = row([ca.vertcat(b.mass, *b.inertia) for b in bodies], 4)
    dims = row([_dims(model, b) for b in bodies], 3)
    return build_tape(
        "body_poses",
        [("q", model.q()), ("p", model.p())],
        [
            ("positions", positions),
            ("rotations", rotations),
            ("contacts", contacts),
            ("inertias", inertias),
            ("dims", dims),
        ],
    )


def bodies_ir(model: Model) -> list[dict[str, Any]]:
    """The IR's ``bodies``: name, how each body is drawn, its axis and colour."""
    out: list[dict[str, Any]] = []
    for b in model.bodies:
        disc = next((d for d in model.rolling_discs if d.body == b.name), None)
        shape = next((s for s in model.shapes if s.body == b.name), None)
        if disc is not None:
            entry = {"name": b.name, "drawn_as": "disc", "axis": disc.axle, "colour": None}
        elif shape is not None:
            axis = shape.axis if shape.kind == "cylinder" else None
            entry = {"name": b.name, "drawn_as": shape.kind, "axis": axis, "colour": shape.colour}
        else:
            entry = {"name": b.name, "drawn_as": "inertia", "axis": None, "colour": None}
        out.append(entry)
    return out
