"""spatial_mix: imported from tests/data/spatial_mix.urdf by `twbr import-urdf`.

Robot 'spatial_mix', fixed base (the root link 'world' is the world frame). One body per moving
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
    mdl = Model("spatial_mix", "spatial_mix (URDF)", source="tests/data/spatial_mix.urdf")
    g = mdl.parameter("g", "m/s^2", 9.81, "gravitational acceleration", "g", positive=True)
    origin = ca.SX.zeros(3, 1)

    # link 'turret': joint 'yaw' (revolute) from link 'world', origin xyz="0.01 0.02 0.1" rpy="0.1 -0.2 0.3", axis "0.6 0 0.8"
    #   limits (not enforced): -2 to 2 rad, effort 10 N*m, velocity 5 rad/s
    q_yaw = mdl.coordinate("yaw", "rad", "angle of joint yaw (turret relative to world)", r"q_{1}")
    mdl.quasi_velocity("yaw_dot", "rad/s", "rate of joint yaw", r"\dot q_{1}", mdl.dot(q_yaw))
    rot_turret = [("z", 0.11631372291754546), ("y", 0.4525434903943297), ("z", q_yaw)]
    r_turret = origin + frame([], [0.01, 0.02, 0.1])
    m_turret = mdl.parameter("m_turret", "kg", 2.0, "mass of link turret", r"m_{1}", positive=True)
    j_turretxx = mdl.parameter("j_turretxx", "kg*m^2", 0.019324971598570433, "principal inertia of link turret about its centroid, body x axis", r"J_{1,xx}")
    j_turretyy = mdl.parameter("j_turretyy", "kg*m^2", 0.030682780353858595, "principal inertia of link turret about its centroid, body y axis", r"J_{1,yy}")
    j_turretzz = mdl.parameter("j_turretzz", "kg*m^2", 0.024992248047570963, "principal inertia of link turret about its centroid, body z axis", r"J_{1,zz}")
    #   principal axes of the inertia: [("z", -0.21291742257251897), ("y", -0.5541857298836261), ("x", 0.7342637982554641)] after the link's rotations
    mdl.body("turret", m_turret, r_turret + frame(rot_turret, [-0.011407318615211787, -0.012879172411729044, 0.052000000000000005]), rot_turret + [("z", -0.21291742257251897), ("y", -0.5541857298836261), ("x", 0.7342637982554641)], (j_turretxx, j_turretyy, j_turretzz))
    # visual: box at origin xyz="0 0 0" rpy="0 0 0": its centre is 5.477e-2 m from the centroid (mdl.shape centres a shape on it), so drawn as the box of its inertia

    # link 'carriage': joint 'slide' (prismatic) from link 'turret', origin xyz="0 0.05 0.12" rpy="0 0.4 0", axis "0.8944271909999159 0.4472135954999579 0"
    #   limits (not enforced): -0.3 to 0.3 m, effort 50 N, velocity 1 m/s
    #   merged: link 'bracket' (fixed joint 'bracket_joint')
    q_slide = mdl.coordinate("slide", "m", "position of joint slide (carriage relative to turret)", r"q_{2}")
    mdl.quasi_velocity("slide_dot", "m/s", "rate of joint slide", r"\dot q_{2}", mdl.dot(q_slide))
    rot_carriage = [("z", 0.11631372291754546), ("y", 0.4525434903943297), ("z", q_yaw)]
    r_carriage = r_turret + frame(rot_turret, [-0.08136264419318524, 0.032620854217710785, 0.09600000000000002]) + frame(rot_turret, [0.745958124144297, 0.6301129798499796, 0.21564811533537837]) * q_slide
    m_carriage = mdl.parameter("m_carriage", "kg", 1.2, "mass of link carriage", r"m_{2}", positive=True)
    j_carriagexx = mdl.parameter("j_carriagexx", "kg*m^2", 0.0046006083346122086, "principal inertia of link carriage about its centroid, body x axis", r"J_{2,xx}")
    j_carriageyy = mdl.parameter("j_carriageyy", "kg*m^2", 0.007273068800924676, "principal inertia of link carriage about its centroid, body y axis", r"J_{2,yy}")
    j_carriagezz = mdl.parameter("j_carriagezz", "kg*m^2", 0.006107648672171428, "principal inertia of link carriage about its centroid, body z axis", r"J_{2,zz}")
    #   principal axes of the inertia: [("z", 0.48934751782484087), ("y", -0.19870381348750554), ("x", -0.15330288452797305)] after the link's rotations
    mdl.body("carriage", m_carriage, r_carriage + frame(rot_carriage, [0.03296258557143912, 0.010283624177177963, 0.01493992256556256]), rot_carriage + [("z", 0.48934751782484087), ("y", -0.19870381348750554), ("x", -0.15330288452797305)], (j_carriagexx, j_carriageyy, j_carriagezz), parent="turret")

    # link 'rotor': joint 'spin' (continuous) from link 'bracket', origin xyz="0.04 0 0.03" rpy="-0.2 0.1 0.6", axis "0.5773502691896258 0.5773502691896258 0.5773502691896258"
    q_spin = mdl.coordinate("spin", "rad", "angle of joint spin (rotor relative to bracket)", r"q_{3}")
    mdl.quasi_velocity("spin_dot", "rad/s", "rate of joint spin", r"\dot q_{3}", mdl.dot(q_spin))
    rot_rotor = [("z", 0.11631372291754546), ("y", 0.4525434903943297), ("z", 2.0846492339704423), ("z", q_yaw), ("y", 0.7105482642907843), ("z", q_spin)]
    r_rotor = r_carriage + frame(rot_carriage, [0.07756834438614679, 0.011499592536719918, 0.06715666876101462])
    m_rotor = mdl.parameter("m_rotor", "kg", 0.5, "mass of link rotor", r"m_{3}", positive=True)
    j_rotorxx = mdl.parameter("j_rotorxx", "kg*m^2", 0.002023145518339525, "principal inertia of link rotor about its centroid, body x axis", r"J_{3,xx}")
    j_rotoryy = mdl.parameter("j_rotoryy", "kg*m^2", 0.0009147930723916245, "principal inertia of link rotor about its centroid, body y axis", r"J_{3,yy}")
    j_rotorzz = mdl.parameter("j_rotorzz", "kg*m^2", 0.0015620614092688538, "principal inertia of link rotor about its centroid, body z axis", r"J_{3,zz}")
    #   principal axes of the inertia: [("z", 0.06262165956280767), ("y", 0.43015401399514624), ("x", -0.2092558807049337)] after the link's rotations
    mdl.body("rotor", m_rotor, r_rotor + frame(rot_rotor, [-0.0091035614636523, 0.010822438203912496, 0.01732050807568878]), rot_rotor + [("z", 0.06262165956280767), ("y", 0.43015401399514624), ("x", -0.2092558807049337)], (j_rotorxx, j_rotoryy, j_rotorzz), parent="carriage")
    # visual: cylinder at origin xyz="0 0 0" rpy="0 0 0": its centre is 2.236e-2 m from the centroid (mdl.shape centres a shape on it), so drawn as the box of its inertia

    mdl.gravity(g)
    c_yaw = mdl.parameter("c_yaw", "N*m*s/rad", 0.05, "viscous damping of joint yaw (URDF dynamics damping)", r"c_{1}")
    c_slide = mdl.parameter("c_slide", "N*s/m", 0.8, "viscous damping of joint slide (URDF dynamics damping)", r"c_{2}")
    c_spin = mdl.parameter("c_spin", "N*m*s/rad", 0.01, "viscous damping of joint spin (URDF dynamics damping)", r"c_{3}")
    mdl.dissipation(0.5 * (c_yaw * mdl.dot(q_yaw) ** 2 + c_slide * mdl.dot(q_slide) ** 2 + c_spin * mdl.dot(q_spin) ** 2))  # D = ½ Σ c q̇²
    # joint 'slide': Coulomb friction 0.2 (URDF dynamics friction) is not modelled
    e = ca.SX.zeros(3, 3)
    mdl.input("tau_yaw", "N*m", "torque of joint yaw", r"u_{1}")
    e[0, 0] = 1  # torque of joint yaw acts on q_yaw
    mdl.input("f_slide", "N", "force of joint slide", r"u_{2}")
    e[1, 1] = 1  # force of joint slide acts on q_slide
    mdl.input("tau_spin", "N*m", "torque of joint spin", r"u_{3}")
    e[2, 2] = 1  # torque of joint spin acts on q_spin
    mdl.input_map(e)
    return mdl
