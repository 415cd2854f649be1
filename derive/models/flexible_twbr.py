"""Hominid 1: the flexible two-wheeled balancing robot of the paper, Section 3.

Body1 (the chassis, segment P0B of Fig. 2) stands on the wheel axle; body2 (the trunk, AB)
sits on it at the elastic waist joint B. Read this file next to Section 3 of
../shared/paper/flexible-twbr-paper.md; the equation numbers are the paper's.

Readings of the paper (each is recorded in the IR's notes as well):

* (1) r0 = [x y z]: z is the constant height of the axle point P0. (4)–(5) put the wheel
  centres at height 0 and (10) has no z term, so z = 0 is taken; a constant z would not
  change the dynamics.
* (4) is printed as r_wi with L_bi: read as the left wheel r_wl with L_b1, the mirror of (5).
* (6): the orientation of every part is "θ about Y, then α about Z", R = Rz(α)·Ry(θ); the
  wheels' own angle is φ about their axle (the body-frame Y axis). ω is computed from R;
  it equals (6) up to the sign of its x component, which does not change T because J (7)
  is diagonal.
* Table 1 calls the waist damping "d" with unit N s²/rad²; (15) calls it c. It is taken as c,
  a viscous torque coefficient in N·m·s/rad, default 1.
* (17) prints the first row of A one entry short (six entries for seven coordinates). It is
  read as [−sα, cα, 0, 0, 0, 0, 0]: no lateral slip of the axle point.
* (18) prints Aᵀ q̇ = 0 with A 3×7; read as A q̇ = 0.
* The wheels are also declared as discs rolling without slip (``mdl.rolling_disc``). A is
  still (17) as printed; the regen compares it with the rows rolling derives from (4)–(5)
  and records the difference in the IR's notes (rows 2–3 of (17) have the opposite sign of
  the yaw term).

``build()`` returns two models: ``flexible_twbr`` (A as printed (17)) and
``flexible_twbr_rolling``, the same robot with A derived from the rolling of its wheels
instead. Both come from this one file, so the regen's content hash of this file covers both.
Both give the paper's equation numbers of the derived functions (``mdl.equations``): for
the rolling variant they name the same equations, (20)–(30), formed with the derived A.
"""

from __future__ import annotations

import dataclasses

import casadi as ca

from twbr_derive.model import Model
from twbr_derive.shapes import solid_cuboid, solid_disc

# Table 1 values, and the geometry the inertia defaults are computed from.
M_B1, M_B2, M_W = 10.0, 10.0, 1.5
H_B1, H_B2, L_B1, R_W = 0.4, 0.25, 0.4, 0.15
DEPTH = 0.1  # front-to-back depth of both bodies, m (not in the paper; an assumption)
J_B1 = solid_cuboid(M_B1, DEPTH, L_B1, H_B1)
J_B2 = solid_cuboid(M_B2, DEPTH, L_B1, H_B2)
J_W = solid_disc(M_W, R_W)


def build() -> list[Model]:
    """The paper's robot with A (17) as printed, and with A derived from rolling."""
    return [hominid(), with_rolling_constraints(hominid())]


def with_rolling_constraints(base: Model) -> Model:
    """Hominid 1 without the typed A (17): the constraint rows come from ``mdl.rolling_disc``,
    each wheel's material point at the contact having zero velocity. For these wheels that is

        cα ẋ + sα ẏ − (L_b1/2) α̇ − R_w φ̇l = 0     (left wheel, at +L_b1/2 along the axle (4))
        cα ẋ + sα ẏ + (L_b1/2) α̇ − R_w φ̇r = 0     (right wheel (5))
        −sα ẋ + cα ẏ = 0                           (no side slip, shared by both wheels)

    — rank 3, so no separate no-side-slip row of the axle is needed. (17) prints rows 2–3 with
    the opposite sign of the α̇ term; with the rows above, τr > τl spins the right wheel
    faster, the robot turns to its left and α increases, as the paper's Fig. 5 text says.
    """
    notes = [n for n in base.notes if not n.startswith(("(17)", "(18)"))]
    notes.append(
        "constraints: derived from rolling without slip of the wheels of (4)-(5) "
        "(mdl.rolling_disc), not (17) as printed; rows 2-3 of (17) have the opposite sign "
        "of the yaw term"
    )
    return dataclasses.replace(
        base,
        name="flexible_twbr_rolling",
        title="Hominid 1 with rolling constraints derived from its wheels (4)-(5)",
        description="flexible_twbr with A derived from rolling without slip instead of (17)",
        constraint_matrix=None,
        notes=notes,
    )


def hominid() -> Model:
    """Hominid 1 as the paper prints it: A (17), and the wheels declared as rolling discs."""
    mdl = Model(
        "flexible_twbr",
        "Hominid 1: two-wheeled balancing robot with an elastic waist joint",
        description="Section 3 of 'Dynamic Modeling and Simulation of a Flexible "
        "Two-Wheeled Balancing Robot'",
    )

    # -- Table 1: physical parameters ---------------------------------------------------------
    m_b1 = mdl.parameter(
        "m_b1", "kg", M_B1, "mass of body1, the chassis (Table 1)", "M_{b_1}", True
    )
    m_b2 = mdl.parameter("m_b2", "kg", M_B2, "mass of body2, the trunk (Table 1)", "M_{b_2}", True)
    m_w = mdl.parameter("m_w", "kg", M_W, "mass of one wheel (Table 1)", "M_{w}", True)
    h_b1 = mdl.parameter("h_b1", "m", H_B1, "height of body1 (Table 1)", "H_{b_1}", True)
    h_b2 = mdl.parameter("h_b2", "m", H_B2, "height of body2 (Table 1)", "H_{b_2}", True)
    l_b1 = mdl.parameter(
        "l_b1", "m", L_B1, "length of the chassis = wheel track (Table 1)", "L_{b_1}", True
    )
    r_w = mdl.parameter("r_w", "m", R_W, "wheel radius (Table 1)", "R_{w}", True)
    k = mdl.parameter("k", "N*m/rad", 25.0, "bending stiffness of the waist spring (Table 1)", "k")
    c = mdl.parameter(
        "c", "N*m*s/rad", 1.0, "bending damping of the waist (Table 1 'd', (15) 'c')", "c"
    )
    g = mdl.parameter("g", "m/s^2", 9.8, "acceleration of gravity (Table 1)", "g")
    f_roll = mdl.parameter(
        "f_roll", "N", 5.0, "roll friction force between wheel and ground (Table 1 'F')", "F"
    )
    # (7): the paper gives no inertia values. Defaults: bodies are solid cuboids of height
    # H, width L_b1 and depth 0.1 m; wheels are solid discs of radius R_w.
    jb1 = mdl.inertias("b1", "body1", "b_1", J_B1, "solid cuboid 0.1 m × L_b1 × H_b1")
    jb2 = mdl.inertias("b2", "body2", "b_2", J_B2, "solid cuboid 0.1 m × L_b1 × H_b2")
    jw = mdl.inertias("w", "a wheel", "w", J_W, "solid disc of radius R_w")

    # -- (12): generalized coordinates ---------------------------------------------------------
    x = mdl.coordinate("x", "m", "X position of the axle centre P0", "x")
    y = mdl.coordinate("y", "m", "Y position of the axle centre P0", "y")
    alpha = mdl.coordinate("alpha", "rad", "yaw angle about Z", r"\alpha")
    th1 = mdl.coordinate("theta_b1", "rad", "pitch of body1 from upright", r"\theta_{b_1}")
    th2 = mdl.coordinate("theta_b2", "rad", "pitch of body2 from upright", r"\theta_{b_2}")
    ph_l = mdl.coordinate("phi_l", "rad", "rotation angle of the left wheel", r"\varphi_{l}")
    ph_r = mdl.coordinate("phi_r", "rad", "rotation angle of the right wheel", r"\varphi_{r}")
    z = 0  # (1): constant axle height, see the module docstring

    ca_, sa = ca.cos(alpha), ca.sin(alpha)
    s1, c1, s2, c2 = ca.sin(th1), ca.cos(th1), ca.sin(th2), ca.cos(th2)

    # -- (1)–(5): centroids; (6)–(7): orientations and inertias; (8)–(9): T --------------------
    mdl.body(  # (2)
        "body1",
        m_b1,
        [x + h_b1 / 2 * s1 * ca_, y + h_b1 / 2 * s1 * sa, z + h_b1 / 2 * c1],
        [("z", alpha), ("y", th1)],
        jb1,
    )
    mdl.body(  # (3)
        "body2",
        m_b2,
        [
            x + h_b1 * s1 * ca_ + h_b2 / 2 * s2 * ca_,
            y + h_b1 * s1 * sa + h_b2 / 2 * s2 * sa,
            z + h_b1 * c1 + h_b2 / 2 * c2,
        ],
        [("z", alpha), ("y", th2)],
        jb2,
    )
    mdl.body(  # (4), read as the left wheel
        "wheel_l",
        m_w,
        [x - l_b1 / 2 * sa, y + l_b1 / 2 * ca_, 0],
        [("z", alpha), ("y", ph_l)],
        jw,
    )
    mdl.body(  # (5)
        "wheel_r",
        m_w,
        [x + l_b1 / 2 * sa, y - l_b1 / 2 * ca_, 0],
        [("z", alpha), ("y", ph_r)],
        jw,
    )

    # -- (10)–(11): potential energy -----------------------------------------------------------
    mdl.gravity(g)  # U^G = Σ m g z over the bodies (10)
    mdl.potential("waist spring U^E", k / 2 * (th2 - th1) ** 2)  # (11)

    # -- (15): dissipation ---------------------------------------------------------------------
    d_th1, d_th2 = mdl.dot(th1), mdl.dot(th2)
    d_phl, d_phr = mdl.dot(ph_l), mdl.dot(ph_r)
    mdl.dissipation(c / 2 * (d_th2 - d_th1) ** 2 + f_roll * r_w * (d_phl + d_phr))

    # -- (16): inputs and input map E(q) -------------------------------------------------------
    mdl.input("tau_l", "N*m", "motor torque on the left wheel (reaction on body1)", r"\tau_{l}")
    mdl.input("tau_r", "N*m", "motor torque on the right wheel (reaction on body1)", r"\tau_{r}")
    mdl.input_map(
        ca.SX(
            ca.DM(
                [
                    [0, 0, 0, -1, 0, 1, 0],
                    [0, 0, 0, -1, 0, 0, 1],
                ]
            ).T
        )
    )

    # -- (17)–(18): nonholonomic constraints A(q) q̇ = 0 ----------------------------------------
    mdl.constraints(
        ca.vertcat(
            ca.horzcat(-sa, ca_, 0, 0, 0, 0, 0),  # first row restored, see the docstring
            ca.horzcat(ca_, sa, l_b1 / 2, 0, 0, -r_w, 0),
            ca.horzcat(ca_, sa, -l_b1 / 2, 0, 0, 0, -r_w),
        )
    )

    # The wheels of (4)–(5) as discs of radius R_w on their axle (body y axis), rolling
    # without slip: the regen compares (17) with the rows this implies (a note in the IR).
    mdl.rolling_disc("wheel_l", r_w, axle="y")
    mdl.rolling_disc("wheel_r", r_w, axle="y")

    # -- (22): independent quasi-velocities q̇r ------------------------------------------------
    mdl.quasi_velocity(
        "r0_dot",
        "m/s",
        "forward speed of the axle centre P0",
        r"\dot{r}_0",
        ca_ * mdl.dot(x) + sa * mdl.dot(y),
    )
    mdl.quasi_velocity("alpha_dot", "rad/s", "yaw rate", r"\dot{\alpha}", mdl.dot(alpha))
    mdl.quasi_velocity("theta_b1_dot", "rad/s", "pitch rate of body1", r"\dot{\theta}_{b_1}", d_th1)
    mdl.quasi_velocity("theta_b2_dot", "rad/s", "pitch rate of body2", r"\dot{\theta}_{b_2}", d_th2)

    # -- (20)–(30): the derived functions are the paper's S, m, f, SE; T, U and D -------------
    mdl.equations(
        mass_matrix="(26)–(27)",
        forces="(28)–(29)",
        input_matrix="(30)",
        velocity_map="(20)–(21)",
        energy="(8)–(11), (15)",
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
    return mdl
