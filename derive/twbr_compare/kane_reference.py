"""The independent reference: the two-wheeled robots derived again with Kane's method.

Nothing of twbr_derive is used here. Each robot is built from the physical description of
the paper's Section 3 with sympy.physics.mechanics: bodies stacked on the wheel axle, each
turned by its pitch about the yawed axle, centroid half its height up its own axis
((1)–(5), R = Rz(α)·Ry(θ)), principal inertias (7), the wheels at ±L/2 on the axle; gravity
along −Z; each joint between consecutive bodies as a torque pair k·(θ_upper − θ_lower) +
c·ω_rel on the lower body, its reaction on the upper (the waist spring and damper (11),
(15)); the roll friction −F·R_w and the motor torques on the wheels, the motors' reaction
on the lowest body (16); and the constraints A(q) q̇ = 0 (17) as printed, first row read as
[−sα, cα, 0, …] — or, for a rolling robot, the constraints of rolling without slip formed
here from each wheel's contact point (v_G + ω × (−R_w Z) = 0 along and across the heading).

Kane's equations are formed with the lateral speed and the wheel rates as dependent
speeds, so that with the independent speeds u = q̇r = [cα ẋ + sα ẏ, α̇, θ̇…] the reduced
Kane system (mass matrix)·u̇ = forcing is m(q)·q̇r' = f(q, q̇r) + SE(q)·u of twbr, and the
kinematic relations give Sᵀ. The tests (derive/tests/test_independent_kane.py,
test_segmented.py) compare them with the IR; ``twbr_compare.kane_compare`` times them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import sympy as sp  # type: ignore[import-untyped]
import sympy.physics.mechanics as me  # type: ignore[import-untyped]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Robot:
    """The physical description: bodies from the axle up, the wheel track, the joints."""

    name: str  # the twbr model it is compared with
    bodies: tuple[str, ...]  # suffixes: m_<s>, h_<s>, j_<s>xx…, theta_<s>
    track: str  # the wheel track L (a parameter name)
    joints: tuple[tuple[str, str], ...]  # (spring, damper) between bodies i and i + 1
    rolling: bool = False  # constraints from the wheels' contact points instead of (17)

    def __post_init__(self) -> None:
        assert len(self.joints) == len(self.bodies) - 1, self


FLEXIBLE = Robot("flexible_twbr", ("b1", "b2"), "l_b1", (("k", "c"),))
RIGID = Robot("rigid_twbr", ("b",), "l_b", ())
ROLLING = Robot("flexible_twbr_rolling", ("b1", "b2"), "l_b1", (("k", "c"),), rolling=True)


def joint_names(i: int) -> tuple[str, str]:
    """Spring and damper of joint i of the segmented trunk (joint 1, the waist: k, c)."""
    return ("k", "c") if i == 1 else (f"k_{i}", f"c_{i}")


def segmented(n: int) -> Robot:
    """The N-segment robot of derive/models/segmented_twbr.py: body1 b1, segments b2 …
    b{N+1}, joint i between b{i} and b{i+1}."""
    return Robot(
        f"segmented_twbr_n{n}",
        tuple(f"b{i}" for i in range(1, n + 2)),
        "l_b1",
        tuple(joint_names(i) for i in range(1, n + 1)),
    )


def parameter_names(robot: Robot) -> list[str]:
    """The robot's parameters, in the order of Kane's side."""
    names = ["m_w", "r_w", robot.track, "g", "f_roll", "j_wxx", "j_wyy", "j_wzz"]
    for b in robot.bodies:
        names += [f"m_{b}", f"h_{b}", f"j_{b}xx", f"j_{b}yy", f"j_{b}zz"]
    for spring, damper in robot.joints:
        names += [spring, damper]
    return names


@dataclass
class KaneModel:
    """Kane's equations of a robot (sympy expressions in plain symbols).

    ``mass_matrix`` and ``forcing`` are sympy's KanesMethod ``mass_matrix`` and ``forcing``
    over all speeds [u_ind, u_dep] (the dynamic equations of the independent speeds, then
    the differentiated velocity constraints); ``qdot_jacobian`` is ∂q̇/∂u of Kane's
    kinematic relations."""

    robot: Robot
    coordinates: list[sp.Symbol]  # x, y, alpha, theta_<body>…, phi_l, phi_r
    speeds: list[sp.Symbol]  # independent, then dependent
    parameters: list[sp.Symbol]  # in parameter_names(robot) order
    inputs: list[sp.Symbol]  # tau_l, tau_r
    n_ind: int
    mass_matrix: sp.Matrix
    forcing: sp.Matrix
    qdot_jacobian: sp.Matrix
    seconds: float  # building the system and forming Kane's equations

    @property
    def speed_names(self) -> list[str]:
        """The independent speeds, named as twbr's quasi-velocities."""
        return ["r0_dot", "alpha_dot", *[f"theta_{b}_dot" for b in self.robot.bodies]]


def _rolling_constraints(parts: list[me.RigidBody], n_fr: Any, a_fr: Any, r_w: Any) -> list[Any]:
    """Rolling without slip: each wheel's material point at its contact, R_w below its
    centre, has zero velocity, v_G + ω × (−R_w N.z) = 0, along the axle's heading A.x and
    across it A.y. The two across-rows are the same (one rigid axle): one is kept."""
    rows = []
    for part in parts:
        v = part.masscenter.vel(n_fr) + part.frame.ang_vel_in(n_fr).cross(-r_w * n_fr.z)
        rows.append((sp.expand(v.dot(a_fr.x)), sp.expand(v.dot(a_fr.y))))
    assert sp.simplify(rows[0][1] - rows[1][1]) == 0
    return [rows[0][0], rows[0][1], rows[1][0]]


def kane_model(robot: Robot) -> KaneModel:
    """Builds the robot with sympy.physics.mechanics and forms Kane's equations."""
    t0 = time.perf_counter()
    t = me.dynamicsymbols._t
    names = parameter_names(robot)
    phys = {s: sp.Symbol(s, positive=True) for s in names}

    x, y, alpha, phi_l, phi_r = me.dynamicsymbols("x y alpha phi_l phi_r")
    thetas = [me.dynamicsymbols(f"theta_{b}") for b in robot.bodies]
    q = [x, y, alpha, *thetas, phi_l, phi_r]
    coord_names = ["x", "y", "alpha", *[f"theta_{b}" for b in robot.bodies], "phi_l", "phi_r"]
    u_ind = list(me.dynamicsymbols(f"u_1:{3 + len(thetas)}"))
    u_dep = list(me.dynamicsymbols("u_lat u_wl u_wr"))  # lateral speed, wheel rates
    ca, sa = sp.cos(alpha), sp.sin(alpha)
    xd, yd, ad = x.diff(t), y.diff(t), alpha.diff(t)
    kd_eqs = [
        u_ind[0] - (ca * xd + sa * yd),  # r0_dot: forward speed of P0
        u_ind[1] - ad,
        *[ui - th.diff(t) for ui, th in zip(u_ind[2:], thetas)],
        u_dep[0] - (-sa * xd + ca * yd),
        u_dep[1] - phi_l.diff(t),
        u_dep[2] - phi_r.diff(t),
    ]
    half_l, r_w = phys[robot.track] / 2, phys["r_w"]
    constraints = [  # (17) as printed, A(q) q̇ = 0
        -sa * xd + ca * yd,
        ca * xd + sa * yd + half_l * ad - r_w * phi_l.diff(t),
        ca * xd + sa * yd - half_l * ad - r_w * phi_r.diff(t),
    ]

    # Frames: yaw α about N.z, then each part turns about the yawed Y axis (the axle).
    n_fr = me.ReferenceFrame("N")
    a_fr = n_fr.orientnew("A", "Axis", (alpha, n_fr.z))
    b_frs = [a_fr.orientnew(f"B_{b}", "Axis", (th, a_fr.y)) for b, th in zip(robot.bodies, thetas)]
    wl_fr = a_fr.orientnew("W_l", "Axis", (phi_l, a_fr.y))
    wr_fr = a_fr.orientnew("W_r", "Axis", (phi_r, a_fr.y))

    # Points: the axle centre P0 at height 0, centroids along the bodies' own Z axes (2)–(3),
    # wheels at ±L/2 along the axle (4)–(5). Velocities by differentiating the positions.
    origin = me.Point("O")
    origin.set_vel(n_fr, 0)
    p0 = origin.locatenew("P0", x * n_fr.x + y * n_fr.y)
    parts: list[me.RigidBody] = []
    foot = p0
    for b, fr in zip(robot.bodies, b_frs):
        h = phys[f"h_{b}"]
        centre = foot.locatenew(f"G_{b}", h / 2 * fr.z)
        foot = foot.locatenew(f"T_{b}", h * fr.z)
        inertia = me.inertia(fr, phys[f"j_{b}xx"], phys[f"j_{b}yy"], phys[f"j_{b}zz"])
        parts.append(me.RigidBody(f"body_{b}", centre, fr, phys[f"m_{b}"], (inertia, centre)))
    for side, fr, sign in (("l", wl_fr, 1), ("r", wr_fr, -1)):
        centre = p0.locatenew(f"G_w{side}", sign * half_l * a_fr.y)
        inertia = me.inertia(fr, phys["j_wxx"], phys["j_wyy"], phys["j_wzz"])
        parts.append(me.RigidBody(f"wheel_{side}", centre, fr, phys["m_w"], (inertia, centre)))
    for part in parts:
        part.masscenter.set_vel(n_fr, part.masscenter.pos_from(origin).dt(n_fr))
    if robot.rolling:
        constraints = _rolling_constraints(parts[-2:], n_fr, a_fr, r_w)

    # Loads.
    tau_l, tau_r = sp.symbols("tau_l tau_r", real=True)
    axle = a_fr.y
    roll = phys["f_roll"] * r_w
    loads: list[tuple[Any, me.Vector]] = [
        (part.masscenter, -part.mass * phys["g"] * n_fr.z) for part in parts
    ]
    loads += [
        (wl_fr, (tau_l - roll) * axle),  # motor torque and roll friction on the left wheel
        (wr_fr, (tau_r - roll) * axle),
        (b_frs[0], -(tau_l + tau_r) * axle),  # the motors' reaction on the lowest body (16)
    ]
    for i, (spring, damper) in enumerate(robot.joints):
        # Spring k(θ_upper − θ_lower) and damper c·ω_rel act on the lower body, their
        # reaction on the upper one.
        lower, upper = b_frs[i], b_frs[i + 1]
        torque = phys[spring] * (thetas[i + 1] - thetas[i]) * axle + phys[
            damper
        ] * upper.ang_vel_in(lower)
        loads += [(lower, torque), (upper, -torque)]

    kane = me.KanesMethod(
        n_fr,
        q_ind=q,
        u_ind=u_ind,
        kd_eqs=kd_eqs,
        u_dependent=u_dep,
        velocity_constraints=constraints,
    )
    kane.kanes_equations(parts, loads)
    seconds = time.perf_counter() - t0

    qs = list(sp.symbols(coord_names, real=True))
    us = list(sp.symbols([f"s_{i}" for i in range(len(u_ind) + len(u_dep))], real=True))
    plain = dict(zip(q, qs)) | dict(zip(u_ind + u_dep, us))

    def to_plain(expr: sp.Matrix) -> sp.Matrix:
        out = me.msubs(expr, plain)
        assert not me.find_dynamicsymbols(out), me.find_dynamicsymbols(out)
        return out

    qdot_of_u = sp.Matrix([kane.kindiffdict()[qi.diff(t)] for qi in q])
    return KaneModel(
        robot,
        qs,
        us,
        [phys[s] for s in names],
        [tau_l, tau_r],
        len(u_ind),
        to_plain(kane.mass_matrix),
        to_plain(kane.forcing),
        to_plain(qdot_of_u.jacobian(u_ind + u_dep)),
        seconds,
    )


def kane_operation_count(km: KaneModel) -> int:
    """sympy count_ops of Kane's mass matrix and forcing, as sympy prints them."""
    return int(sp.count_ops(km.mass_matrix)) + int(sp.count_ops(km.forcing))


@dataclass(frozen=True)
class Reduced:
    """Kane's equations for the independent speeds at one point."""

    s_t: Array  # q̇ = Sᵀ u_ind
    mass: Array  # m
    forcing: Array  # f + SE·u


@dataclass(frozen=True)
class KaneNumeric:
    """Kane's equations lambdified (numpy), with the names of their arguments."""

    coordinates: list[str]
    speeds: list[str]  # the independent speeds, named as twbr's quasi-velocities
    parameters: list[str]  # the order ``reduced`` takes them in
    n_ind: int
    full_mass: Callable[..., Any]
    full_forcing: Callable[..., Any]
    qdot_jacobian: Callable[..., Any]

    @classmethod
    def of(cls, km: KaneModel) -> KaneNumeric:
        args_m = (km.coordinates, km.parameters)
        args_f = (km.coordinates, km.speeds, km.parameters, km.inputs)
        return cls(
            [str(s) for s in km.coordinates],
            km.speed_names,
            [str(s) for s in km.parameters],
            km.n_ind,
            sp.lambdify(args_m, km.mass_matrix, "numpy", cse=True),
            sp.lambdify(args_f, km.forcing, "numpy", cse=True),
            sp.lambdify(args_m, km.qdot_jacobian, "numpy", cse=True),
        )

    def reduced(self, q: Array, qr: Array, p: Array, tau: Array) -> Reduced:
        """Sᵀ, m and f + SE·u for the independent speeds at (q, q̇r, p, τ): the dependent
        speeds and their rates eliminated with Kane's constraint rows."""
        k = self.n_ind
        full_m = np.asarray(self.full_mass(q, p), float)
        dyn, nh = full_m[:k], full_m[k:]  # nh: the velocity constraints, differentiated
        ars = -np.linalg.solve(nh[:, k:], nh[:, :k])  # u_dep = Ars u_ind
        full_f = np.asarray(
            self.full_forcing(q, np.concatenate([qr, ars @ qr]), p, tau), float
        ).reshape(-1)
        c = np.linalg.solve(nh[:, k:], full_f[k:])  # u̇_dep = Ars u̇_ind + c
        jac = np.asarray(self.qdot_jacobian(q, p), float)
        return Reduced(
            jac[:, :k] + jac[:, k:] @ ars,
            dyn[:, :k] + dyn[:, k:] @ ars,
            full_f[:k] - dyn[:, k:] @ c,
        )
