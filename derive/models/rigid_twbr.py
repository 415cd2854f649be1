"""The classic rigid two-wheeled balancing robot: one body on the wheel axle, no waist.

The same vocabulary as the flexible robot (flexible_twbr.py), with body1 and body2 merged
into one rigid body "body" of height H_b whose centroid sits at H_b/2 above the axle. With
the waist locked (θb1 = θb2) and equivalent mass and inertia, Hominid 1 reduces to this
model; the test suite checks that.
"""

from __future__ import annotations

import casadi as ca

from twbr_derive.model import Model
from twbr_derive.shapes import solid_cuboid, solid_disc

M_B, M_W, H_B, L_B, R_W, DEPTH = 20.0, 1.5, 0.65, 0.4, 0.15, 0.1


def build() -> Model:
    mdl = Model(
        "rigid_twbr",
        "Classic rigid two-wheeled balancing robot (one body on the axle)",
        description="Hominid 1 without its waist: one rigid body on two wheels",
    )
    m_b = mdl.parameter("m_b", "kg", M_B, "mass of the body", "M_{b}", True)
    m_w = mdl.parameter("m_w", "kg", M_W, "mass of one wheel", "M_{w}", True)
    h_b = mdl.parameter("h_b", "m", H_B, "height of the body (centroid at h_b/2)", "H_{b}", True)
    l_b = mdl.parameter("l_b", "m", L_B, "length of the chassis = wheel track", "L_{b}", True)
    r_w = mdl.parameter("r_w", "m", R_W, "wheel radius", "R_{w}", True)
    g = mdl.parameter("g", "m/s^2", 9.8, "acceleration of gravity", "g")
    f_roll = mdl.parameter("f_roll", "N", 5.0, "roll friction force between wheel and ground", "F")
    # Defaults: the body is a solid cuboid DEPTH × L_b × H_b, the wheels solid discs.
    jb = mdl.inertias(
        "b", "the body", "b", solid_cuboid(M_B, DEPTH, L_B, H_B), "solid cuboid 0.1 m × L_b × H_b"
    )
    jw = mdl.inertias("w", "a wheel", "w", solid_disc(M_W, R_W), "solid disc of radius R_w")

    x = mdl.coordinate("x", "m", "X position of the axle centre", "x")
    y = mdl.coordinate("y", "m", "Y position of the axle centre", "y")
    alpha = mdl.coordinate("alpha", "rad", "yaw angle about Z", r"\alpha")
    th = mdl.coordinate("theta_b", "rad", "pitch of the body from upright", r"\theta_{b}")
    ph_l = mdl.coordinate("phi_l", "rad", "rotation angle of the left wheel", r"\varphi_{l}")
    ph_r = mdl.coordinate("phi_r", "rad", "rotation angle of the right wheel", r"\varphi_{r}")
    ca_, sa, s, c = ca.cos(alpha), ca.sin(alpha), ca.sin(th), ca.cos(th)

    mdl.body(
        "body",
        m_b,
        [x + h_b / 2 * s * ca_, y + h_b / 2 * s * sa, h_b / 2 * c],
        [("z", alpha), ("y", th)],
        jb,
    )
    mdl.body(
        "wheel_l",
        m_w,
        [x - l_b / 2 * sa, y + l_b / 2 * ca_, 0],
        [("z", alpha), ("y", ph_l)],
        jw,
    )
    mdl.body(
        "wheel_r",
        m_w,
        [x + l_b / 2 * sa, y - l_b / 2 * ca_, 0],
        [("z", alpha), ("y", ph_r)],
        jw,
    )
    # Drawing only (twbr animate): the wheels as cylinders along their axles, a fifth of
    # their radius wide; the other bodies are drawn as the boxes of their inertias.
    for wheel in ("wheel_l", "wheel_r"):
        mdl.shape(wheel, "cylinder", [r_w, r_w / 5], colour="#404040", axis="y")
    mdl.gravity(g)
    mdl.dissipation(f_roll * r_w * (mdl.dot(ph_l) + mdl.dot(ph_r)))

    mdl.input("tau_l", "N*m", "motor torque on the left wheel (reaction on the body)", r"\tau_{l}")
    mdl.input("tau_r", "N*m", "motor torque on the right wheel (reaction on the body)", r"\tau_{r}")
    mdl.input_map(ca.SX(ca.DM([[0, 0, 0, -1, 1, 0], [0, 0, 0, -1, 0, 1]]).T))

    mdl.constraints(
        ca.vertcat(
            ca.horzcat(-sa, ca_, 0, 0, 0, 0),
            ca.horzcat(ca_, sa, l_b / 2, 0, -r_w, 0),
            ca.horzcat(ca_, sa, -l_b / 2, 0, 0, -r_w),
        )
    )
    mdl.quasi_velocity(
        "r0_dot",
        "m/s",
        "forward speed of the axle centre",
        r"\dot{r}_0",
        ca_ * mdl.dot(x) + sa * mdl.dot(y),
    )
    mdl.quasi_velocity("alpha_dot", "rad/s", "yaw rate", r"\dot{\alpha}", mdl.dot(alpha))
    mdl.quasi_velocity(
        "theta_b_dot", "rad/s", "pitch rate of the body", r"\dot{\theta}_{b}", mdl.dot(th)
    )
    mdl.note("same conventions as flexible_twbr (A as printed in (17), wheel axle along Y)")
    return mdl
