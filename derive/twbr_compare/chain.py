"""A planar chain of N uniform rods, in absolute or in relative angles (a measurement model).

Rod 1 hangs from a fixed pivot at the origin, rod i from the lower end of rod i − 1; all
swing in the X–Z plane about the Y axis, under gravity, with a damper in every joint and a
motor torque τ at the fixed pivot. The same mechanism is written in two conventions:

* ``angles="absolute"``: coordinate θ_i is rod i's angle from the downward vertical;
* ``angles="relative"`` (the robotics convention): coordinate q_1 = θ_1 and q_i is rod i's
  angle relative to rod i − 1, so θ_i = q_1 + … + q_i.

In either, the quasi-velocities are the rates of the coordinates, so the change of
coordinates between the two, θ = L q with L lower triangular of ones, is also the one of
the velocities and accelerations: θ̈ = L q̈. Not a committed model (nothing generated):
``python -m twbr_compare.scale --family chain`` derives it to measure the derivation's cost
in both conventions.
"""

from __future__ import annotations

import casadi as ca

from twbr_derive.model import Model

ANGLES = ("absolute", "relative")


def build_chain(n: int, angles: str = "absolute") -> Model:
    """The chain of ``n`` rods with coordinates in the convention ``angles``."""
    if n < 1:
        raise ValueError(f"a chain needs at least one rod, got {n}")
    if angles not in ANGLES:
        raise ValueError(f"angles must be one of {', '.join(ANGLES)}, got {angles!r}")
    relative = angles == "relative"
    mdl = Model(
        f"chain_{angles}_n{n}",
        f"Planar chain of {n} rod{'s' if n > 1 else ''}, {angles} angles",
    )
    masses, lengths, dampers = [], [], []
    for i in range(1, n + 1):
        masses.append(
            mdl.parameter(f"m_{i}", "kg", 1.0 / n, f"mass of rod {i}", f"m_{{{i}}}", True)
        )
    for i in range(1, n + 1):
        lengths.append(
            mdl.parameter(f"l_{i}", "m", 1.0 / n, f"length of rod {i}", f"l_{{{i}}}", True)
        )
    for i in range(1, n + 1):
        dampers.append(
            mdl.parameter(f"c_{i}", "N*m*s/rad", 0.1, f"damping of joint {i}", f"c_{{{i}}}")
        )
    g = mdl.parameter("g", "m/s^2", 9.81, "acceleration of gravity", "g")

    coords = []
    for i in range(1, n + 1):
        if relative and i > 1:
            meaning, name, tex = f"angle of rod {i} relative to rod {i - 1}", f"q_{i}", f"q_{{{i}}}"
        else:
            meaning = f"angle of rod {i} from the downward vertical"
            name, tex = (f"q_{i}", f"q_{{{i}}}") if relative else (f"theta_{i}", rf"\theta_{{{i}}}")
        coords.append(mdl.coordinate(name, "rad", meaning, tex))
    # Absolute angles θ_i (θ_i = q_1 + … + q_i in relative angles).
    theta: list[ca.SX] = []
    for i, c in enumerate(coords):
        theta.append(theta[-1] + c if relative and i else c)

    joint = ca.SX.zeros(3, 1)  # the top of rod i
    parent = None
    for i in range(n):
        s, c = ca.sin(theta[i]), ca.cos(theta[i])
        down = ca.vertcat(-s, 0, -c)  # rod i's axis, top to bottom
        mdl.body(
            f"rod_{i + 1}",
            masses[i],
            joint + lengths[i] / 2 * down,
            [("y", theta[i])],
            (masses[i] * lengths[i] ** 2 / 12, masses[i] * lengths[i] ** 2 / 12, 0),
            parent=parent,
        )
        parent = f"rod_{i + 1}"
        joint = joint + lengths[i] * down

    mdl.gravity(g)
    rates = [mdl.dot(c) for c in coords]
    abs_rates: list[ca.SX] = []
    for i, r in enumerate(rates):
        abs_rates.append(abs_rates[-1] + r if relative and i else r)
    # Joint i's damper acts on rod i's rate relative to rod i − 1 (the pivot for i = 1).
    d = dampers[0] / 2 * abs_rates[0] ** 2
    for i in range(1, n):
        d = d + dampers[i] / 2 * (abs_rates[i] - abs_rates[i - 1]) ** 2
    mdl.dissipation(d)
    mdl.input("tau", "N*m", "motor torque at the fixed pivot on rod 1", r"\tau")
    e = ca.DM.zeros(n, 1)
    e[0] = 1  # the torque does the work τ·θ̇_1 = τ·q̇_1 in either convention
    mdl.input_map(ca.SX(e))
    for i, c in enumerate(coords):
        name = mdl.coordinates[i].name
        mdl.quasi_velocity(f"{name}_dot", "rad/s", f"rate of {name}", rf"\dot{{{name}}}", rates[i])
    return mdl
