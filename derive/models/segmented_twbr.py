"""Hominid 1 with a segmented trunk: the finite segment approach (the paper's reference [8]).

The trunk (body2 of flexible_twbr.py) is cut into N rigid segments stacked along its axis,
joined by N elastic waist-type joints, each with its own torsional spring and damper about
the axle direction (the Y axis of the yawed frame):

* segment i (i = 1 … N) is body ``b{i+1}`` with pitch ``theta_b{i+1}``, mass ``m_b{i+1}``,
  height ``h_b{i+1}`` and principal inertias ``j_b{i+1}xx/yy/zz``;
* joint i sits at the foot of segment i, between segment i−1 and segment i, where
  segment 0 is body1, the chassis. Joint 1 is the paper's waist: spring ``k`` and damper
  ``c`` (the names of (11) and (15)); joints 2 … N have ``k_2`` … ``k_N`` and
  ``c_2`` … ``c_N``. Its potential is k_i/2 (θ_b{i+1} − θ_b{i})² and its dissipation
  c_i/2 (θ̇_b{i+1} − θ̇_b{i})², as (11) and (15) for the waist;
* wheels, constraints (17) (as printed, first row read as in flexible_twbr.py), inputs
  (16) and the quasi-velocities r0_dot, alpha_dot, theta_b1_dot … theta_b{N+1}_dot (22) are
  those of the paper's model.

The member N = 1, ``segmented_twbr_n1``, is the paper's model: the same coordinates,
quasi-velocities, parameters (names, order and defaults) as ``flexible_twbr``, and the
same equations (tested to 1e-12).

Defaults for N segments (the trunk of Table 1, split consistently):

* each segment has mass M_b2/N and height H_b2/N, and the inertias of a solid cuboid
  0.1 m × L_b1 × H_b2/N, so the segments together are the trunk of flexible_twbr;
* every joint has stiffness N·k and damping N·c (k = 25 N·m/rad, c = 1 N·m·s/rad of
  Table 1): the N joints act in series, so a moment at the trunk's top bends it by the same
  total angle M/k, and a steady bending rate needs the same moment c·θ̇, as the single
  waist. This is the finite segment approach's discretisation of a uniform beam
  (k_i = EI/(H_b2/N)), with the paper's k standing for EI/H_b2.

The joints stiffen as N·k and the segments lighten as 1/N (their pitch inertia as 1/N³),
so the natural frequencies of the trunk grow about as N²: the model becomes stiff.
"""

from __future__ import annotations

import casadi as ca

from twbr_derive.model import Model
from twbr_derive.shapes import solid_cuboid, solid_disc

# Table 1 values and the geometry of the inertia defaults: those of flexible_twbr.py.
M_B1, M_B2, M_W = 10.0, 10.0, 1.5
H_B1, H_B2, L_B1, R_W = 0.4, 0.25, 0.4, 0.15
K_WAIST, C_WAIST = 25.0, 1.0
DEPTH = 0.1  # front-to-back depth of the chassis and the trunk, m (an assumption)

SEGMENT_COUNTS = (1, 2, 4, 8, 16, 32)
"""The members of the family that ``build()`` returns."""

OPT_IN = {32: "segments-32"}
"""Members whose generated Rust (N = 32: about 14 MB) is compiled only with a non-default
Cargo feature of twbr-model (``Model.cargo_feature``)."""


def segment_defaults(n: int) -> dict[str, float]:
    """Default mass, height, stiffness and damping of each segment and joint of N = n."""
    return {"mass": M_B2 / n, "height": H_B2 / n, "k": K_WAIST * n, "c": C_WAIST * n}


def _joint_names(i: int) -> tuple[str, str, str, str]:
    """Names and LaTeX of joint i's spring and damper: the waist (i = 1) is k, c."""
    if i == 1:
        return "k", "c", "k", "c"
    return f"k_{i}", f"c_{i}", f"k_{{{i}}}", f"c_{{{i}}}"


ANGLES = ("absolute", "relative")
"""The conventions of the segments' pitch coordinates (``build_segmented(n, angles=…)``)."""


def build_segmented(n: int, angles: str = "absolute") -> Model:
    """The robot with a trunk of ``n`` rigid segments and ``n`` elastic joints.

    ``angles="absolute"`` (the family's members): each segment's pitch from upright,
    ``theta_b{i+1}``. ``angles="relative"`` (the robotics convention; the model
    ``segmented_twbr_relative_n{n}``, not generated): each joint's bending angle
    ``psi_b{i+1}``, the pitch of segment i relative to the body below it (the waist angle
    relative to the chassis for i = 1), with the rates ``psi_b{i+1}_dot`` as its
    quasi-velocities; segment i's pitch is θ_b1 + ψ_b2 + … + ψ_b{i+1}. The two describe the
    same robot: θ_b{i+1} = θ_b1 + Σ ψ, and the same for the rates.
    """
    if n < 1:
        raise ValueError(f"a trunk needs at least one segment, got {n}")
    if angles not in ANGLES:
        raise ValueError(f"angles must be one of {', '.join(ANGLES)}, got {angles!r}")
    relative = angles == "relative"
    seg = segment_defaults(n)
    mdl = Model(
        f"segmented_twbr_relative_n{n}" if relative else f"segmented_twbr_n{n}",
        f"Hominid 1 with a trunk of {n} elastic segment{'s' if n > 1 else ''}"
        + (", relative pitch angles" if relative else ""),
        description="Section 3 of 'Dynamic Modeling and Simulation of a Flexible "
        "Two-Wheeled Balancing Robot', trunk by the finite segment approach (its ref. [8])",
    )
    bodies = [f"b{i + 1}" for i in range(1, n + 1)]  # the segments: b2 … b{n+1}

    # -- parameters: those of flexible_twbr.py in its order, segment by segment --------------
    m_b1 = mdl.parameter(
        "m_b1", "kg", M_B1, "mass of body1, the chassis (Table 1)", "M_{b_1}", True
    )
    m_seg = []
    for i, b in enumerate(bodies, 1):
        what = "body2, the trunk (Table 1)" if n == 1 else f"trunk segment {i} (Table 1 m_b2/{n})"
        m_seg.append(
            mdl.parameter(f"m_{b}", "kg", seg["mass"], f"mass of {what}", f"M_{{b_{i + 1}}}", True)
        )
    m_w = mdl.parameter("m_w", "kg", M_W, "mass of one wheel (Table 1)", "M_{w}", True)
    h_b1 = mdl.parameter("h_b1", "m", H_B1, "height of body1 (Table 1)", "H_{b_1}", True)
    h_seg = []
    for i, b in enumerate(bodies, 1):
        what = "body2 (Table 1)" if n == 1 else f"trunk segment {i} (Table 1 h_b2/{n})"
        h_seg.append(
            mdl.parameter(
                f"h_{b}", "m", seg["height"], f"height of {what}", f"H_{{b_{i + 1}}}", True
            )
        )
    l_b1 = mdl.parameter(
        "l_b1", "m", L_B1, "length of the chassis = wheel track (Table 1)", "L_{b_1}", True
    )
    r_w = mdl.parameter("r_w", "m", R_W, "wheel radius (Table 1)", "R_{w}", True)
    k_joint, c_joint = [], []
    for i in range(1, n + 1):
        kn, _, kt, _ = _joint_names(i)
        what = "the waist spring (Table 1)" if n == 1 else f"joint {i} (Table 1 k × {n})"
        k_joint.append(mdl.parameter(kn, "N*m/rad", seg["k"], f"bending stiffness of {what}", kt))
    for i in range(1, n + 1):
        _, cn, _, ct = _joint_names(i)
        what = "the waist (Table 1 'd', (15) 'c')" if n == 1 else f"joint {i} (Table 1 d × {n})"
        c_joint.append(mdl.parameter(cn, "N*m*s/rad", seg["c"], f"bending damping of {what}", ct))
    g = mdl.parameter("g", "m/s^2", 9.8, "acceleration of gravity (Table 1)", "g")
    f_roll = mdl.parameter(
        "f_roll", "N", 5.0, "roll friction force between wheel and ground (Table 1 'F')", "F"
    )
    jb1 = mdl.inertias(
        "b1",
        "body1",
        "b_1",
        solid_cuboid(M_B1, DEPTH, L_B1, H_B1),
        "solid cuboid 0.1 m × L_b1 × H_b1",
    )
    j_seg = []
    for i, b in enumerate(bodies, 1):
        what = "body2" if n == 1 else f"trunk segment {i}"
        j_seg.append(
            mdl.inertias(
                b,
                what,
                f"b_{i + 1}",
                solid_cuboid(seg["mass"], DEPTH, L_B1, seg["height"]),
                f"solid cuboid 0.1 m × L_b1 × H_{b}",
            )
        )
    jw = mdl.inertias("w", "a wheel", "w", solid_disc(M_W, R_W), "solid disc of radius R_w")

    # -- (12): generalized coordinates ---------------------------------------------------------
    x = mdl.coordinate("x", "m", "X position of the axle centre P0", "x")
    y = mdl.coordinate("y", "m", "Y position of the axle centre P0", "y")
    alpha = mdl.coordinate("alpha", "rad", "yaw angle about Z", r"\alpha")
    th1 = mdl.coordinate("theta_b1", "rad", "pitch of body1 from upright", r"\theta_{b_1}")
    th_seg: list[ca.SX] = []  # each segment's pitch from upright
    bends: list[ca.SX] = []  # relative angles: each joint's bending angle ψ (a coordinate)
    for i, b in enumerate(bodies, 1):
        what = "body2" if n == 1 else f"trunk segment {i}"
        if relative:
            below = "body1" if i == 1 else f"trunk segment {i - 1}"
            psi = mdl.coordinate(
                f"psi_{b}", "rad", f"pitch of {what} relative to {below}", rf"\psi_{{b_{i + 1}}}"
            )
            bends.append(psi)
            th_seg.append((th_seg[-1] if th_seg else th1) + psi)
        else:
            th_seg.append(
                mdl.coordinate(
                    f"theta_{b}", "rad", f"pitch of {what} from upright", rf"\theta_{{b_{i + 1}}}"
                )
            )
    ph_l = mdl.coordinate("phi_l", "rad", "rotation angle of the left wheel", r"\varphi_{l}")
    ph_r = mdl.coordinate("phi_r", "rad", "rotation angle of the right wheel", r"\varphi_{r}")
    z = 0  # (1): constant axle height, as in flexible_twbr.py

    ca_, sa = ca.cos(alpha), ca.sin(alpha)
    s1, c1 = ca.sin(th1), ca.cos(th1)

    # -- (1)–(3): centroids, orientations, inertias -------------------------------------------
    mdl.body(  # (2)
        "body1",
        m_b1,
        [x + h_b1 / 2 * s1 * ca_, y + h_b1 / 2 * s1 * sa, z + h_b1 / 2 * c1],
        [("z", alpha), ("y", th1)],
        jb1,
    )
    # The foot of segment 1 is the top of body1 (the waist B); each segment's foot is the
    # top of the one below. A segment's centroid is half its height up its own axis (3).
    foot = [h_b1 * s1 * ca_, h_b1 * s1 * sa, h_b1 * c1]
    parent = "body1"  # the chain for the articulated-body recursion: each on the one below
    for i, b in enumerate(bodies):
        si, ci = ca.sin(th_seg[i]), ca.cos(th_seg[i])
        half = h_seg[i] / 2
        mdl.body(
            "body2" if n == 1 else f"segment{i + 1}",
            m_seg[i],
            [
                x + foot[0] + half * si * ca_,
                y + foot[1] + half * si * sa,
                z + foot[2] + half * ci,
            ],
            [("z", alpha), ("y", th_seg[i])],
            j_seg[i],
            parent=parent,
        )
        parent = "body2" if n == 1 else f"segment{i + 1}"
        foot = [
            foot[0] + h_seg[i] * si * ca_,
            foot[1] + h_seg[i] * si * sa,
            foot[2] + h_seg[i] * ci,
        ]
    mdl.body(  # (4), read as the left wheel
        "wheel_l", m_w, [x - l_b1 / 2 * sa, y + l_b1 / 2 * ca_, 0], [("z", alpha), ("y", ph_l)], jw
    )
    mdl.body(  # (5)
        "wheel_r", m_w, [x + l_b1 / 2 * sa, y - l_b1 / 2 * ca_, 0], [("z", alpha), ("y", ph_r)], jw
    )

    # Drawing only (twbr animate): the wheels as cylinders along their axles, a fifth of
    # their radius wide; the other bodies are drawn as the boxes of their inertias.
    for wheel in ("wheel_l", "wheel_r"):
        mdl.shape(wheel, "cylinder", [r_w, r_w / 5], colour="#404040", axis="y")
    # -- (10)–(11): gravity and one spring per joint ------------------------------------------
    mdl.gravity(g)
    pitches = [th1, *th_seg]
    for i in range(n):
        name = "waist spring U^E" if i == 0 else f"joint {i + 1} spring"
        bend = bends[i] if relative else pitches[i + 1] - pitches[i]
        mdl.potential(name, k_joint[i] / 2 * bend**2)  # (11)

    # -- (15): one damper per joint, roll friction of the wheels -------------------------------
    # rates: the quasi-velocities of the pitches (θ̇_b1 and the segments' θ̇ or ψ̇)
    rates = [mdl.dot(t) for t in ([th1, *bends] if relative else pitches)]
    d_phl, d_phr = mdl.dot(ph_l), mdl.dot(ph_r)

    def bend_rate(i: int) -> ca.SX:
        return rates[i + 1] if relative else rates[i + 1] - rates[i]

    dissipation = c_joint[0] / 2 * bend_rate(0) ** 2
    for i in range(1, n):
        dissipation = dissipation + c_joint[i] / 2 * bend_rate(i) ** 2
    mdl.dissipation(dissipation + f_roll * r_w * (d_phl + d_phr))

    # -- (16): motor torques on the wheels, reaction on body1 ----------------------------------
    mdl.input("tau_l", "N*m", "motor torque on the left wheel (reaction on body1)", r"\tau_{l}")
    mdl.input("tau_r", "N*m", "motor torque on the right wheel (reaction on body1)", r"\tau_{r}")
    nq = 6 + n  # x, y, alpha, theta_b1, n segment pitches, phi_l, phi_r
    e = ca.DM.zeros(nq, 2)
    e[3, 0] = e[3, 1] = -1  # θb1 row
    e[nq - 2, 0] = e[nq - 1, 1] = 1  # φl, φr rows
    mdl.input_map(ca.SX(e))

    # -- (17)–(18): nonholonomic constraints A(q) q̇ = 0, as flexible_twbr.py ------------------
    zeros = [0] * n
    mdl.constraints(
        ca.vertcat(
            ca.horzcat(-sa, ca_, 0, 0, *zeros, 0, 0),
            ca.horzcat(ca_, sa, l_b1 / 2, 0, *zeros, -r_w, 0),
            ca.horzcat(ca_, sa, -l_b1 / 2, 0, *zeros, 0, -r_w),
        )
    )

    # -- (22): independent quasi-velocities q̇r ------------------------------------------------
    mdl.quasi_velocity(
        "r0_dot",
        "m/s",
        "forward speed of the axle centre P0",
        r"\dot{r}_0",
        ca_ * mdl.dot(x) + sa * mdl.dot(y),
    )
    mdl.quasi_velocity("alpha_dot", "rad/s", "yaw rate", r"\dot{\alpha}", mdl.dot(alpha))
    mdl.quasi_velocity(
        "theta_b1_dot", "rad/s", "pitch rate of body1", r"\dot{\theta}_{b_1}", rates[0]
    )
    for i, b in enumerate(bodies, 1):
        what = "body2" if n == 1 else f"trunk segment {i}"
        if relative:
            mdl.quasi_velocity(
                f"psi_{b}_dot",
                "rad/s",
                f"bending rate of {what} relative to the body below",
                rf"\dot{{\psi}}_{{b_{i + 1}}}",
                rates[i],
            )
        else:
            mdl.quasi_velocity(
                f"theta_{b}_dot",
                "rad/s",
                f"pitch rate of {what}",
                rf"\dot{{\theta}}_{{b_{i + 1}}}",
                rates[i],
            )

    for reading in (
        "(1): z is the constant axle height, taken 0 as in (4)-(5) and (10)",
        "(4): printed r_wi with L_bi, read as the left wheel r_wl with L_b1",
        (
            "(6): omega computed from R = Rz(alpha) Ry(theta); equals (6) up to the sign of "
            "its x component, which T does not see since J (7) is diagonal"
        ),
        "Table 1 'd' (N s^2/rad^2) is (15)'s c, read as N*m*s/rad",
        "(17): first row printed one entry short, read as [-s(alpha), c(alpha), 0, 0, 0, 0, 0]",
        "(18): printed A^T qdot = 0 with A 3x7, read as A qdot = 0",
        "inertias: not in the paper; bodies are solid cuboids 0.1 m deep, wheels solid discs",
    ):
        mdl.note(reading)
    if relative:
        mdl.note(
            "pitch coordinates relative: psi_b{i+1} is segment i's pitch relative to the body "
            "below it, theta_b{i+1} = theta_b1 + psi_b2 + ... + psi_b{i+1}"
        )
    if n > 1:
        mdl.note(
            f"trunk: {n} rigid segments of mass m_b2/{n} and height h_b2/{n} (Table 1) joined "
            f"by {n} joints of stiffness {n}*k and damping {n}*c (springs in series: the same "
            "static bending compliance 1/k under a moment at the top as the single waist)"
        )
    return mdl


def build() -> list[Model]:
    """The family segmented_twbr_n1, _n2, _n4, _n8, _n16, _n32 (SEGMENT_COUNTS)."""
    members = [build_segmented(n) for n in SEGMENT_COUNTS]
    for n, mdl in zip(SEGMENT_COUNTS, members, strict=True):
        if n in OPT_IN:
            mdl.cargo_feature(OPT_IN[n])
    return members
