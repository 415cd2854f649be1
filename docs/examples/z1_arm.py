"""z1_arm: imported from derive/.venv/lib/python3.11/site-packages/cmeel.prefix/share/example-robot-data/robots/z1_description/urdf/z1.urdf by `twbr import-urdf`.

Robot 'z1_description', fixed base (the root link 'world' is the world frame). One body per moving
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
    mdl = Model("z1_arm", "z1_description (URDF)", source="derive/.venv/lib/python3.11/site-packages/cmeel.prefix/share/example-robot-data/robots/z1_description/urdf/z1.urdf")
    g = mdl.parameter("g", "m/s^2", 9.81, "gravitational acceleration", "g", positive=True)
    # Fixed to the world, so not bodies: link 'world', link 'link00' (fixed joint 'base_static_joint').
    origin = ca.SX.zeros(3, 1)

    # link 'link01': joint 'joint1' (revolute) from link 'link00', origin xyz="0 0 0.0585" rpy="0 0 0", axis "0 0 1"
    #   limits (not enforced): -2.6179938779914944 to 2.6179938779914944 rad, effort 30 N*m, velocity 3.1415 rad/s
    q_joint1 = mdl.coordinate("joint1", "rad", "angle of joint joint1 (link01 relative to link00)", r"q_{1}")
    mdl.quasi_velocity("joint1_dot", "rad/s", "rate of joint joint1", r"\dot q_{1}", mdl.dot(q_joint1))
    rot_link01 = [("z", q_joint1)]
    r_link01 = origin + frame([], [0.0, 0.0, 0.0585])
    m_link01 = mdl.parameter("m_link01", "kg", 0.67332551, "mass of link link01", r"m_{1}", positive=True)
    j_link01xx = mdl.parameter("j_link01xx", "kg*m^2", 0.0012832803669045468, "principal inertia of link link01 about its centroid, body x axis", r"J_{1,xx}")
    j_link01yy = mdl.parameter("j_link01yy", "kg*m^2", 0.0007193079115368317, "principal inertia of link link01 about its centroid, body y axis", r"J_{1,yy}")
    j_link01zz = mdl.parameter("j_link01zz", "kg*m^2", 0.0008393617215586213, "principal inertia of link link01 about its centroid, body z axis", r"J_{1,zz}")
    #   principal axes of the inertia: [("z", -0.00010718753135808022), ("y", 0.0009011829890993622), ("x", -0.004164491785730141)] after the link's rotations
    mdl.body("link01", m_link01, r_link01 + frame(rot_link01, [2.47e-6, -0.00025198, 0.02317169]), rot_link01 + [("z", -0.00010718753135808022), ("y", 0.0009011829890993622), ("x", -0.004164491785730141)], (j_link01xx, j_link01yy, j_link01zz))
    # visual: mesh package://example-robot-data/robots/z1_description/meshes/visual/z1_Link01.dae, drawn as the box of its inertia

    # link 'link02': joint 'joint2' (revolute) from link 'link01', origin xyz="0 0 0.045" rpy="0 0 0", axis "0 1 0"
    #   limits (not enforced): 0 to 2.9670597283903604 rad, effort 60 N*m, velocity 3.1415 rad/s
    q_joint2 = mdl.coordinate("joint2", "rad", "angle of joint joint2 (link02 relative to link01)", r"q_{2}")
    mdl.quasi_velocity("joint2_dot", "rad/s", "rate of joint joint2", r"\dot q_{2}", mdl.dot(q_joint2))
    rot_link02 = [("z", q_joint1), ("y", q_joint2)]
    r_link02 = r_link01 + frame(rot_link01, [0.0, 0.0, 0.045])
    m_link02 = mdl.parameter("m_link02", "kg", 1.19132258, "mass of link link02", r"m_{2}", positive=True)
    j_link02xx = mdl.parameter("j_link02xx", "kg*m^2", 0.0010046826887863411, "principal inertia of link link02 about its centroid, body x axis", r"J_{2,xx}")
    j_link02yy = mdl.parameter("j_link02yy", "kg*m^2", 0.024311255173694923, "principal inertia of link link02 about its centroid, body y axis", r"J_{2,yy}")
    j_link02zz = mdl.parameter("j_link02zz", "kg*m^2", 0.024661152137518745, "principal inertia of link link02 about its centroid, body z axis", r"J_{2,zz}")
    #   principal axes of the inertia: [("z", -0.02676833528819124), ("y", 0.00021915237834933417), ("x", 0.005607318406150997)] after the link's rotations
    mdl.body("link02", m_link02, r_link02 + frame(rot_link02, [-0.11012601, 0.00240029, 0.00158266]), rot_link02 + [("z", -0.02676833528819124), ("y", 0.00021915237834933417), ("x", 0.005607318406150997)], (j_link02xx, j_link02yy, j_link02zz), parent="link01")
    # visual: mesh package://example-robot-data/robots/z1_description/meshes/visual/z1_Link02.dae, drawn as the box of its inertia

    # link 'link03': joint 'joint3' (revolute) from link 'link02', origin xyz="-0.35 0 0" rpy="0 0 0", axis "0 1 0"
    #   limits (not enforced): -2.8797932657906435 to 0 rad, effort 30 N*m, velocity 3.1415 rad/s
    q_joint3 = mdl.coordinate("joint3", "rad", "angle of joint joint3 (link03 relative to link02)", r"q_{3}")
    mdl.quasi_velocity("joint3_dot", "rad/s", "rate of joint joint3", r"\dot q_{3}", mdl.dot(q_joint3))
    rot_link03 = [("z", q_joint1), ("y", q_joint2 + q_joint3)]
    r_link03 = r_link02 + frame(rot_link02, [-0.35, 0.0, 0.0])
    m_link03 = mdl.parameter("m_link03", "kg", 0.83940874, "mass of link link03", r"m_{3}", positive=True)
    j_link03xx = mdl.parameter("j_link03xx", "kg*m^2", 0.0005584319847385681, "principal inertia of link link03 about its centroid, body x axis", r"J_{3,xx}")
    j_link03yy = mdl.parameter("j_link03yy", "kg*m^2", 0.009543653838978145, "principal inertia of link link03 about its centroid, body y axis", r"J_{3,yy}")
    j_link03zz = mdl.parameter("j_link03zz", "kg*m^2", 0.009387114176283292, "principal inertia of link link03 about its centroid, body z axis", r"J_{3,zz}")
    #   principal axes of the inertia: [("z", 0.010020509349768347), ("y", -0.24544360091034143), ("x", 0.04969186263421719)] after the link's rotations
    mdl.body("link03", m_link03, r_link03 + frame(rot_link03, [0.10609208, -0.00541815, 0.03476383]), rot_link03 + [("z", 0.010020509349768347), ("y", -0.24544360091034143), ("x", 0.04969186263421719)], (j_link03xx, j_link03yy, j_link03zz), parent="link02")
    # visual: mesh package://example-robot-data/robots/z1_description/meshes/visual/z1_Link03.dae, drawn as the box of its inertia

    # link 'link04': joint 'joint4' (revolute) from link 'link03', origin xyz="0.218 0 0.057" rpy="0 0 0", axis "0 1 0"
    #   limits (not enforced): -1.5184364492350666 to 1.5184364492350666 rad, effort 30 N*m, velocity 3.1415 rad/s
    q_joint4 = mdl.coordinate("joint4", "rad", "angle of joint joint4 (link04 relative to link03)", r"q_{4}")
    mdl.quasi_velocity("joint4_dot", "rad/s", "rate of joint joint4", r"\dot q_{4}", mdl.dot(q_joint4))
    rot_link04 = [("z", q_joint1), ("y", q_joint2 + q_joint3 + q_joint4)]
    r_link04 = r_link03 + frame(rot_link03, [0.218, 0.0, 0.057])
    m_link04 = mdl.parameter("m_link04", "kg", 0.56404563, "mass of link link04", r"m_{4}", positive=True)
    j_link04xx = mdl.parameter("j_link04xx", "kg*m^2", 0.0003026547568481661, "principal inertia of link link04 about its centroid, body x axis", r"J_{4,xx}")
    j_link04yy = mdl.parameter("j_link04yy", "kg*m^2", 0.0009405295884601543, "principal inertia of link link04 about its centroid, body y axis", r"J_{4,yy}")
    j_link04zz = mdl.parameter("j_link04zz", "kg*m^2", 0.0009816556546916795, "principal inertia of link link04 about its centroid, body z axis", r"J_{4,zz}")
    #   principal axes of the inertia: [("z", -0.12945934060995426), ("y", 0.06103158362800834), ("x", 0.015318674279315391)] after the link's rotations
    mdl.body("link04", m_link04, r_link04 + frame(rot_link04, [0.04366681, 0.00364738, -0.00170192]), rot_link04 + [("z", -0.12945934060995426), ("y", 0.06103158362800834), ("x", 0.015318674279315391)], (j_link04xx, j_link04yy, j_link04zz), parent="link03")
    # visual: mesh package://example-robot-data/robots/z1_description/meshes/visual/z1_Link04.dae, drawn as the box of its inertia

    # link 'link05': joint 'joint5' (revolute) from link 'link04', origin xyz="0.07 0 0" rpy="0 0 0", axis "0 0 1"
    #   limits (not enforced): -1.3439035240356338 to 1.3439035240356338 rad, effort 30 N*m, velocity 3.1415 rad/s
    q_joint5 = mdl.coordinate("joint5", "rad", "angle of joint joint5 (link05 relative to link04)", r"q_{5}")
    mdl.quasi_velocity("joint5_dot", "rad/s", "rate of joint joint5", r"\dot q_{5}", mdl.dot(q_joint5))
    rot_link05 = [("z", q_joint1), ("y", q_joint2 + q_joint3 + q_joint4), ("z", q_joint5)]
    r_link05 = r_link04 + frame(rot_link04, [0.07, 0.0, 0.0])
    m_link05 = mdl.parameter("m_link05", "kg", 0.38938492, "mass of link link05", r"m_{5}", positive=True)
    j_link05xx = mdl.parameter("j_link05xx", "kg*m^2", 0.0001673321977923664, "principal inertia of link link05 about its centroid, body x axis", r"J_{5,xx}")
    j_link05yy = mdl.parameter("j_link05yy", "kg*m^2", 0.0005589608360613862, "principal inertia of link link05 about its centroid, body y axis", r"J_{5,yy}")
    j_link05zz = mdl.parameter("j_link05zz", "kg*m^2", 0.0005473169661462474, "principal inertia of link link05 about its centroid, body z axis", r"J_{5,zz}")
    #   principal axes of the inertia: [("z", -0.001072242592949122), ("y", 0.15204931622425277), ("x", -0.005995179538100589)] after the link's rotations
    mdl.body("link05", m_link05, r_link05 + frame(rot_link05, [0.03121533, 0.0, 0.00646316]), rot_link05 + [("z", -0.001072242592949122), ("y", 0.15204931622425277), ("x", -0.005995179538100589)], (j_link05xx, j_link05yy, j_link05zz), parent="link04")
    # visual: mesh package://example-robot-data/robots/z1_description/meshes/visual/z1_Link05.dae, drawn as the box of its inertia

    # link 'link06': joint 'joint6' (revolute) from link 'link05', origin xyz="0.0492 0 0" rpy="0 0 0", axis "1 0 0"
    #   limits (not enforced): -2.792526803190927 to 2.792526803190927 rad, effort 30 N*m, velocity 3.1415 rad/s
    #   merged: link 'gripperStator' (fixed joint 'gripperStator')
    #   merged: link 'gripperMover' (revolute joint 'jointGripper' locked at 0)
    q_joint6 = mdl.coordinate("joint6", "rad", "angle of joint joint6 (link06 relative to link05)", r"q_{6}")
    mdl.quasi_velocity("joint6_dot", "rad/s", "rate of joint joint6", r"\dot q_{6}", mdl.dot(q_joint6))
    rot_link06 = [("z", q_joint1), ("y", q_joint2 + q_joint3 + q_joint4), ("z", q_joint5), ("x", q_joint6)]
    r_link06 = r_link05 + frame(rot_link05, [0.0492, 0.0, 0.0])
    m_link06 = mdl.parameter("m_link06", "kg", 1.09100764, "mass of link link06", r"m_{6}", positive=True)
    j_link06xx = mdl.parameter("j_link06xx", "kg*m^2", 0.0007593034369988412, "principal inertia of link link06 about its centroid, body x axis", r"J_{6,xx}")
    j_link06yy = mdl.parameter("j_link06yy", "kg*m^2", 0.0024897219692006, "principal inertia of link link06 about its centroid, body y axis", r"J_{6,yy}")
    j_link06zz = mdl.parameter("j_link06zz", "kg*m^2", 0.0025530989018834826, "principal inertia of link link06 about its centroid, body z axis", r"J_{6,zz}")
    #   principal axes of the inertia: [("z", 0.014859079366705092), ("y", 0.013294325801297429), ("x", 0.02816302282152704)] after the link's rotations
    mdl.body("link06", m_link06, r_link06 + frame(rot_link06, [0.0826163358321378, 0.0009882557453846975, -0.0006187420428856027]), rot_link06 + [("z", 0.014859079366705092), ("y", 0.013294325801297429), ("x", 0.02816302282152704)], (j_link06xx, j_link06yy, j_link06zz), parent="link05")
    # visual: mesh package://example-robot-data/robots/z1_description/meshes/visual/z1_Link06.dae, drawn as the box of its inertia

    mdl.gravity(g)
    c_joint1 = mdl.parameter("c_joint1", "N*m*s/rad", 1.0, "viscous damping of joint joint1 (URDF dynamics damping)", r"c_{1}")
    c_joint2 = mdl.parameter("c_joint2", "N*m*s/rad", 2.0, "viscous damping of joint joint2 (URDF dynamics damping)", r"c_{2}")
    c_joint3 = mdl.parameter("c_joint3", "N*m*s/rad", 1.0, "viscous damping of joint joint3 (URDF dynamics damping)", r"c_{3}")
    c_joint4 = mdl.parameter("c_joint4", "N*m*s/rad", 1.0, "viscous damping of joint joint4 (URDF dynamics damping)", r"c_{4}")
    c_joint5 = mdl.parameter("c_joint5", "N*m*s/rad", 1.0, "viscous damping of joint joint5 (URDF dynamics damping)", r"c_{5}")
    c_joint6 = mdl.parameter("c_joint6", "N*m*s/rad", 1.0, "viscous damping of joint joint6 (URDF dynamics damping)", r"c_{6}")
    mdl.dissipation(0.5 * (c_joint1 * mdl.dot(q_joint1) ** 2 + c_joint2 * mdl.dot(q_joint2) ** 2 + c_joint3 * mdl.dot(q_joint3) ** 2 + c_joint4 * mdl.dot(q_joint4) ** 2 + c_joint5 * mdl.dot(q_joint5) ** 2 + c_joint6 * mdl.dot(q_joint6) ** 2))  # D = ½ Σ c q̇²
    # joint 'joint1': Coulomb friction 1 (URDF dynamics friction) is not modelled
    # joint 'joint2': Coulomb friction 2 (URDF dynamics friction) is not modelled
    # joint 'joint3': Coulomb friction 1 (URDF dynamics friction) is not modelled
    # joint 'joint4': Coulomb friction 1 (URDF dynamics friction) is not modelled
    # joint 'joint5': Coulomb friction 1 (URDF dynamics friction) is not modelled
    # joint 'joint6': Coulomb friction 1 (URDF dynamics friction) is not modelled
    e = ca.SX.zeros(6, 6)
    mdl.input("tau_joint1", "N*m", "torque of joint joint1", r"u_{1}")
    e[0, 0] = 1  # torque of joint joint1 acts on q_joint1
    mdl.input("tau_joint2", "N*m", "torque of joint joint2", r"u_{2}")
    e[1, 1] = 1  # torque of joint joint2 acts on q_joint2
    mdl.input("tau_joint3", "N*m", "torque of joint joint3", r"u_{3}")
    e[2, 2] = 1  # torque of joint joint3 acts on q_joint3
    mdl.input("tau_joint4", "N*m", "torque of joint joint4", r"u_{4}")
    e[3, 3] = 1  # torque of joint joint4 acts on q_joint4
    mdl.input("tau_joint5", "N*m", "torque of joint joint5", r"u_{5}")
    e[4, 4] = 1  # torque of joint joint5 acts on q_joint5
    mdl.input("tau_joint6", "N*m", "torque of joint joint6", r"u_{6}")
    e[5, 5] = 1  # torque of joint joint6 acts on q_joint6
    mdl.input_map(e)
    return mdl
