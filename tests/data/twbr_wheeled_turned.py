"""twbr_wheeled_turned: imported from tests/data/twbr_wheeled_turned.urdf by `twbr import-urdf`.

Robot 'hominid_1_turned', balancing base (below). One body per moving
link, named after it, its fixed children merged into it; the comment above each body
names its URDF link and joint. Edit freely: this file, not the URDF, is what derives.

Base (--base balancing): the root link 'base_link' and the links fixed to it stand on the
common axle of the rolling discs: base_x, base_y of the axle point P0, which stays at the
discs' radius above the ground, base_yaw the heading about z (0: the axle along y) and
base_pitch the root link's pitch about the axle (0: as in the URDF), with base_pitch_dot its
quasi-velocity. The rolling discs wheel_left, wheel_right roll without slip on the ground:
the rows of A are derived (mdl.rolling_disc), their joints have no quasi-velocity of their
own, and the base moves with base_s_dot, the forward speed of the axle point P0 (the
midpoint of the discs' centres) along the heading, and base_yaw_dot.
"""

from __future__ import annotations

import casadi as ca

from twbr_derive.model import Model, chain_rotation


def frame(rotations: list[tuple[str, ca.SX | float]], offset: list[float]) -> ca.SX:
    """A vector fixed in the frame of ``rotations`` (its components ``offset``), in {OXYZ}."""
    return chain_rotation(rotations) @ ca.SX(offset)


def build() -> Model:
    mdl = Model("twbr_wheeled_turned", "hominid_1_turned (URDF)", source="tests/data/twbr_wheeled_turned.urdf")
    g = mdl.parameter("g", "m/s^2", 9.81, "gravitational acceleration", "g", positive=True)

    # The base (--base balancing): link 'base_link', on the axle of the rolling discs wheel_left, wheel_right.
    q_base_x = mdl.coordinate("base_x", "m", "x of the axle point P0 (midpoint of the discs' centres)", r"x")
    q_base_y = mdl.coordinate("base_y", "m", "y of the axle point P0 (midpoint of the discs' centres)", r"y")
    q_base_yaw = mdl.coordinate("base_yaw", "rad", "heading about z (0: the axle along y)", r"\psi")
    q_base_pitch = mdl.coordinate("base_pitch", "rad", "pitch of the root link about the axle (0: as in the URDF)", r"\theta")
    radius_wheel_left = mdl.parameter("radius_wheel_left", "m", 0.15, "radius of the rolling disc wheel_left (collision cylinder)", r"\rho_{2}", positive=True)
    radius_wheel_right = mdl.parameter("radius_wheel_right", "m", 0.15, "radius of the rolling disc wheel_right (collision cylinder)", r"\rho_{3}", positive=True)
    rot_base_link = [("z", q_base_yaw), ("y", q_base_pitch)]
    #   the root link's frame is rot_base_link then [("z", 1.5707963267948966)] (its axle along y)
    r_base_link = ca.vertcat(q_base_x, q_base_y, radius_wheel_left)  # P0 at the discs' radius above the ground; P0 is [0.0, 0.0, 0.0] in the root link's frame
    mdl.quasi_velocity("base_s_dot", "m/s", "forward speed of P0 along the heading", r"\dot s", ca.cos(q_base_yaw) * mdl.dot(q_base_x) + ca.sin(q_base_yaw) * mdl.dot(q_base_y))
    mdl.quasi_velocity("base_yaw_dot", "rad/s", "rate of base_yaw", r"\dot{\psi}", mdl.dot(q_base_yaw))
    mdl.quasi_velocity("base_pitch_dot", "rad/s", "rate of base_pitch", r"\dot{\theta}", mdl.dot(q_base_pitch))
    m_base_link = mdl.parameter("m_base_link", "kg", 10.0, "mass of link base_link", r"m_{0}", positive=True)
    j_base_linkxx = mdl.parameter("j_base_linkxx", "kg*m^2", 0.2666666666666667, "principal inertia of link base_link about its centroid, body x axis", r"J_{0,xx}")
    j_base_linkyy = mdl.parameter("j_base_linkyy", "kg*m^2", 0.1416666666666667, "principal inertia of link base_link about its centroid, body y axis", r"J_{0,yy}")
    j_base_linkzz = mdl.parameter("j_base_linkzz", "kg*m^2", 0.1416666666666667, "principal inertia of link base_link about its centroid, body z axis", r"J_{0,zz}")
    mdl.body("base_link", m_base_link, r_base_link + frame(rot_base_link, [0.0, 0.0, 0.2]), rot_base_link, (j_base_linkxx, j_base_linkyy, j_base_linkzz))
    mdl.shape("base_link", "box", [0.1, 0.4, 0.4])  # URDF visual box, origin xyz="0 0 0.2" rpy="0 0 0"

    # link 'trunk': joint 'waist' (revolute) from link 'base_link', origin xyz="0 0 0.4" rpy="0 0 0", axis "1 0 0"
    #   limits (not enforced): -1 to 1 rad, effort 0 N*m, velocity 10 rad/s
    q_waist = mdl.coordinate("waist", "rad", "angle of joint waist (trunk relative to base_link)", r"q_{1}")
    mdl.quasi_velocity("waist_dot", "rad/s", "rate of joint waist", r"\dot q_{1}", mdl.dot(q_waist))
    rot_trunk = [("z", q_base_yaw), ("y", q_base_pitch + q_waist)]
    r_trunk = r_base_link + frame(rot_base_link, [0.0, 0.0, 0.4])
    m_trunk = mdl.parameter("m_trunk", "kg", 10.0, "mass of link trunk", r"m_{1}", positive=True)
    j_trunkxx = mdl.parameter("j_trunkxx", "kg*m^2", 0.1854166666666667, "principal inertia of link trunk about its centroid, body x axis", r"J_{1,xx}")
    j_trunkyy = mdl.parameter("j_trunkyy", "kg*m^2", 0.060416666666666674, "principal inertia of link trunk about its centroid, body y axis", r"J_{1,yy}")
    j_trunkzz = mdl.parameter("j_trunkzz", "kg*m^2", 0.1416666666666667, "principal inertia of link trunk about its centroid, body z axis", r"J_{1,zz}")
    mdl.body("trunk", m_trunk, r_trunk + frame(rot_trunk, [0.0, 0.0, 0.125]), rot_trunk, (j_trunkxx, j_trunkyy, j_trunkzz), parent="base_link")
    mdl.shape("trunk", "box", [0.1, 0.4, 0.25])  # URDF visual box, origin xyz="0 0 0.125" rpy="0 0 0"

    # link 'wheel_left': joint 'wheel_left_joint' (continuous) from link 'base_link', origin xyz="0.2 0 0" rpy="0 0 0", axis "1 0 0"
    #   limits (not enforced): effort 20 N*m, velocity 40 rad/s
    #   rolling disc of radius radius_wheel_left (collision cylinder 0.15): no quasi-velocity of its own, its rate follows from the base's
    q_wheel_left_joint = mdl.coordinate("wheel_left_joint", "rad", "angle of joint wheel_left_joint (wheel_left relative to base_link)", r"q_{2}")
    rot_wheel_left = [("z", q_base_yaw), ("y", q_base_pitch + q_wheel_left_joint)]
    r_wheel_left = r_base_link + frame(rot_base_link, [0.0, 0.2, 0.0])
    m_wheel_left = mdl.parameter("m_wheel_left", "kg", 1.5, "mass of link wheel_left", r"m_{2}", positive=True)
    j_wheel_leftxx = mdl.parameter("j_wheel_leftxx", "kg*m^2", 0.0084375, "principal inertia of link wheel_left about its centroid, body x axis", r"J_{2,xx}")
    j_wheel_leftyy = mdl.parameter("j_wheel_leftyy", "kg*m^2", 0.016875, "principal inertia of link wheel_left about its centroid, body y axis", r"J_{2,yy}")
    j_wheel_leftzz = mdl.parameter("j_wheel_leftzz", "kg*m^2", 0.0084375, "principal inertia of link wheel_left about its centroid, body z axis", r"J_{2,zz}")
    mdl.body("wheel_left", m_wheel_left, r_wheel_left, rot_wheel_left, (j_wheel_leftxx, j_wheel_leftyy, j_wheel_leftzz))
    # drawn as a disc of its radius (a rolling disc has no mdl.shape)
    mdl.rolling_disc("wheel_left", radius_wheel_left, axle="y")

    # link 'wheel_right': joint 'wheel_right_joint' (continuous) from link 'base_link', origin xyz="-0.2 0 0" rpy="0 1.5707963267948966 0", axis "0 0 1"
    #   limits (not enforced): effort 20 N*m, velocity 40 rad/s
    #   rolling disc of radius radius_wheel_right (collision cylinder 0.15): no quasi-velocity of its own, its rate follows from the base's
    q_wheel_right_joint = mdl.coordinate("wheel_right_joint", "rad", "angle of joint wheel_right_joint (wheel_right relative to base_link)", r"q_{3}")
    rot_wheel_right = [("z", q_base_yaw), ("y", q_base_pitch + q_wheel_right_joint)]
    r_wheel_right = r_base_link + frame(rot_base_link, [0.0, -0.2, 0.0])
    m_wheel_right = mdl.parameter("m_wheel_right", "kg", 1.5, "mass of link wheel_right", r"m_{3}", positive=True)
    j_wheel_rightxx = mdl.parameter("j_wheel_rightxx", "kg*m^2", 0.0084375, "principal inertia of link wheel_right about its centroid, body x axis", r"J_{3,xx}")
    j_wheel_rightyy = mdl.parameter("j_wheel_rightyy", "kg*m^2", 0.016875, "principal inertia of link wheel_right about its centroid, body y axis", r"J_{3,yy}")
    j_wheel_rightzz = mdl.parameter("j_wheel_rightzz", "kg*m^2", 0.0084375, "principal inertia of link wheel_right about its centroid, body z axis", r"J_{3,zz}")
    mdl.body("wheel_right", m_wheel_right, r_wheel_right, rot_wheel_right, (j_wheel_rightxx, j_wheel_rightyy, j_wheel_rightzz))
    # drawn as a disc of its radius (a rolling disc has no mdl.shape)
    mdl.rolling_disc("wheel_right", radius_wheel_right, axle="y")

    mdl.gravity(g)
    c_waist = mdl.parameter("c_waist", "N*m*s/rad", 1.0, "viscous damping of joint waist (URDF dynamics damping)", r"c_{1}")
    mdl.dissipation(0.5 * (c_waist * mdl.dot(q_waist) ** 2))  # D = ½ Σ c q̇²
    e = ca.SX.zeros(7, 2)
    mdl.input("tau_wheel_left_joint", "N*m", "torque of joint wheel_left_joint", r"u_{1}")
    e[5, 0] = 1  # torque of joint wheel_left_joint acts on q_wheel_left_joint
    mdl.input("tau_wheel_right_joint", "N*m", "torque of joint wheel_right_joint", r"u_{2}")
    e[6, 1] = 1  # torque of joint wheel_right_joint acts on q_wheel_right_joint
    mdl.input_map(e)
    return mdl
