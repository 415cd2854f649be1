"""planar_chain: imported from docs/examples/planar_chain.urdf by `twbr import-urdf`.

Robot 'planar_chain', fixed base (the root link 'base' is the world frame). One body per moving
link, named after it, its fixed children merged into it; the comment above each body
names its URDF link and joint. Edit freely: this file, not the URDF, is what derives.
"""

from __future__ import annotations

import casadi as ca

from twbr_derive.model import Model, chain_rotation


def frame(rotations: list[tuple[str, ca.SX | float]], offset: list[float]) -> ca.SX:
    """A vector fixed in the frame of ``rotations`` (its components ``offset``), in {OXYZ}."""
    return chain_rotation(rotations) @ ca.SX(offset)


def build() -> Model:
    mdl = Model("planar_chain", "planar_chain (URDF)", source="docs/examples/planar_chain.urdf")
    g = mdl.parameter("g", "m/s^2", 9.81, "gravitational acceleration", "g", positive=True)
    origin = ca.SX.zeros(3, 1)

    # link 'rod_1': joint 'joint_1' (revolute) from link 'base', origin xyz="0 0 0" rpy="0 0 0", axis "0 1 0"
    #   limits (not enforced): -3.1 to 3.1 rad, effort 20 N*m, velocity 10 rad/s
    q_joint_1 = mdl.coordinate("joint_1", "rad", "angle of joint joint_1 (rod_1 relative to base)", r"q_{1}")
    mdl.quasi_velocity("joint_1_dot", "rad/s", "rate of joint joint_1", r"\dot q_{1}", mdl.dot(q_joint_1))
    rot_rod_1 = [("y", q_joint_1)]
    r_rod_1 = origin
    m_rod_1 = mdl.parameter("m_rod_1", "kg", 1.2, "mass of link rod_1", r"m_{1}", positive=True)
    j_rod_1xx = mdl.parameter("j_rod_1xx", "kg*m^2", 0.02548, "principal inertia of link rod_1 about its centroid, body x axis", r"J_{1,xx}")
    j_rod_1yy = mdl.parameter("j_rod_1yy", "kg*m^2", 0.02548, "principal inertia of link rod_1 about its centroid, body y axis", r"J_{1,yy}")
    j_rod_1zz = mdl.parameter("j_rod_1zz", "kg*m^2", 0.00096, "principal inertia of link rod_1 about its centroid, body z axis", r"J_{1,zz}")
    mdl.body("rod_1", m_rod_1, r_rod_1 + frame(rot_rod_1, [0.0, 0.0, -0.25]), rot_rod_1, (j_rod_1xx, j_rod_1yy, j_rod_1zz))
    mdl.shape("rod_1", "box", [0.04, 0.04, 0.5])  # URDF visual box, origin xyz="0 0 -0.25" rpy="0 0 0"

    # link 'rod_2': joint 'joint_2' (revolute) from link 'rod_1', origin xyz="0 0 -0.5" rpy="0 0 0", axis "0 1 0"
    #   limits (not enforced): -3.1 to 3.1 rad, effort 16 N*m, velocity 10 rad/s
    q_joint_2 = mdl.coordinate("joint_2", "rad", "angle of joint joint_2 (rod_2 relative to rod_1)", r"q_{2}")
    mdl.quasi_velocity("joint_2_dot", "rad/s", "rate of joint joint_2", r"\dot q_{2}", mdl.dot(q_joint_2))
    rot_rod_2 = [("y", q_joint_1 + q_joint_2)]
    r_rod_2 = r_rod_1 + frame(rot_rod_1, [0.0, 0.0, -0.5])
    m_rod_2 = mdl.parameter("m_rod_2", "kg", 1.0, "mass of link rod_2", r"m_{2}", positive=True)
    j_rod_2xx = mdl.parameter("j_rod_2xx", "kg*m^2", 0.0137333, "principal inertia of link rod_2 about its centroid, body x axis", r"J_{2,xx}")
    j_rod_2yy = mdl.parameter("j_rod_2yy", "kg*m^2", 0.0137333, "principal inertia of link rod_2 about its centroid, body y axis", r"J_{2,yy}")
    j_rod_2zz = mdl.parameter("j_rod_2zz", "kg*m^2", 0.0008, "principal inertia of link rod_2 about its centroid, body z axis", r"J_{2,zz}")
    mdl.body("rod_2", m_rod_2, r_rod_2 + frame(rot_rod_2, [0.0, 0.0, -0.2]), rot_rod_2, (j_rod_2xx, j_rod_2yy, j_rod_2zz), parent="rod_1")
    mdl.shape("rod_2", "cylinder", [0.02, 0.4], axis="z")  # URDF visual cylinder, origin xyz="0 0 -0.2" rpy="0 0 0"

    # link 'rod_3': joint 'joint_3' (revolute) from link 'rod_2', origin xyz="0 0 -0.4" rpy="0 0 0", axis "0 1 0"
    #   limits (not enforced): -3.1 to 3.1 rad, effort 12 N*m, velocity 10 rad/s
    q_joint_3 = mdl.coordinate("joint_3", "rad", "angle of joint joint_3 (rod_3 relative to rod_2)", r"q_{3}")
    mdl.quasi_velocity("joint_3_dot", "rad/s", "rate of joint joint_3", r"\dot q_{3}", mdl.dot(q_joint_3))
    rot_rod_3 = [("y", q_joint_1 + q_joint_2 + q_joint_3)]
    r_rod_3 = r_rod_2 + frame(rot_rod_2, [0.0, 0.0, -0.4])
    m_rod_3 = mdl.parameter("m_rod_3", "kg", 0.8, "mass of link rod_3", r"m_{3}", positive=True)
    j_rod_3xx = mdl.parameter("j_rod_3xx", "kg*m^2", 0.0109867, "principal inertia of link rod_3 about its centroid, body x axis", r"J_{3,xx}")
    j_rod_3yy = mdl.parameter("j_rod_3yy", "kg*m^2", 0.0109867, "principal inertia of link rod_3 about its centroid, body y axis", r"J_{3,yy}")
    j_rod_3zz = mdl.parameter("j_rod_3zz", "kg*m^2", 0.00064, "principal inertia of link rod_3 about its centroid, body z axis", r"J_{3,zz}")
    mdl.body("rod_3", m_rod_3, r_rod_3 + frame(rot_rod_3, [0.0, 0.0, -0.20000000000000004]), rot_rod_3, (j_rod_3xx, j_rod_3yy, j_rod_3zz), parent="rod_2")
    mdl.shape("rod_3", "box", [0.04, 0.04, 0.4])  # URDF visual box, origin xyz="0 0 -0.2" rpy="0 0 0"

    # link 'rod_4': joint 'joint_4' (revolute) from link 'rod_3', origin xyz="0 0 -0.4" rpy="0 0 0", axis "0 1 0"
    #   limits (not enforced): -3.1 to 3.1 rad, effort 8 N*m, velocity 10 rad/s
    #   merged: link 'tip' (fixed joint 'tip_joint')
    q_joint_4 = mdl.coordinate("joint_4", "rad", "angle of joint joint_4 (rod_4 relative to rod_3)", r"q_{4}")
    mdl.quasi_velocity("joint_4_dot", "rad/s", "rate of joint joint_4", r"\dot q_{4}", mdl.dot(q_joint_4))
    rot_rod_4 = [("y", q_joint_1 + q_joint_2 + q_joint_3 + q_joint_4)]
    r_rod_4 = r_rod_3 + frame(rot_rod_3, [0.0, 0.0, -0.4])
    m_rod_4 = mdl.parameter("m_rod_4", "kg", 0.7, "mass of link rod_4", r"m_{4}", positive=True)
    j_rod_4xx = mdl.parameter("j_rod_4xx", "kg*m^2", 0.007184285714285714, "principal inertia of link rod_4 about its centroid, body x axis", r"J_{4,xx}")
    j_rod_4yy = mdl.parameter("j_rod_4yy", "kg*m^2", 0.007184285714285714, "principal inertia of link rod_4 about its centroid, body y axis", r"J_{4,yy}")
    j_rod_4zz = mdl.parameter("j_rod_4zz", "kg*m^2", 0.00042, "principal inertia of link rod_4 about its centroid, body z axis", r"J_{4,zz}")
    mdl.body("rod_4", m_rod_4, r_rod_4 + frame(rot_rod_4, [0.0, 0.0, -0.1928571428571429]), rot_rod_4, (j_rod_4xx, j_rod_4yy, j_rod_4zz), parent="rod_3")
    # visual: cylinder at origin xyz="0 0 -0.15" rpy="0 0 0": its centre is 4.286e-2 m from the centroid (mdl.shape centres a shape on it), so drawn as the box of its inertia

    mdl.gravity(g)
    c_joint_1 = mdl.parameter("c_joint_1", "N*m*s/rad", 0.1, "viscous damping of joint joint_1 (URDF dynamics damping)", r"c_{1}")
    c_joint_2 = mdl.parameter("c_joint_2", "N*m*s/rad", 0.2, "viscous damping of joint joint_2 (URDF dynamics damping)", r"c_{2}")
    c_joint_3 = mdl.parameter("c_joint_3", "N*m*s/rad", 0.3, "viscous damping of joint joint_3 (URDF dynamics damping)", r"c_{3}")
    c_joint_4 = mdl.parameter("c_joint_4", "N*m*s/rad", 0.4, "viscous damping of joint joint_4 (URDF dynamics damping)", r"c_{4}")
    mdl.dissipation(0.5 * (c_joint_1 * mdl.dot(q_joint_1) ** 2 + c_joint_2 * mdl.dot(q_joint_2) ** 2 + c_joint_3 * mdl.dot(q_joint_3) ** 2 + c_joint_4 * mdl.dot(q_joint_4) ** 2))  # D = ½ Σ c q̇²
    e = ca.SX.zeros(4, 1)
    mdl.input("tau_joint_1", "N*m", "torque of joint joint_1", r"u_{1}")
    e[0, 0] = 1  # torque of joint joint_1 acts on q_joint_1
    mdl.input_map(e)
    return mdl
