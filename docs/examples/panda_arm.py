"""panda_arm: imported from derive/.venv/lib/python3.11/site-packages/cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf by `twbr import-urdf`.

Robot 'panda', fixed base (the root link 'panda_link0' is the world frame). One body per moving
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
    mdl = Model("panda_arm", "panda (URDF)", source="derive/.venv/lib/python3.11/site-packages/cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf")
    g = mdl.parameter("g", "m/s^2", 9.81, "gravitational acceleration", "g", positive=True)
    # Fixed to the world, so not bodies: link 'panda_link0'.
    origin = ca.SX.zeros(3, 1)

    # link 'panda_link1': joint 'panda_joint1' (revolute) from link 'panda_link0', origin xyz="0 0 0.333" rpy="0 0 0", axis "0 0 1"
    #   limits (not enforced): -2.8973 to 2.8973 rad, effort 87 N*m, velocity 2.175 rad/s
    q_panda_joint1 = mdl.coordinate("panda_joint1", "rad", "angle of joint panda_joint1 (panda_link1 relative to panda_link0)", r"q_{1}")
    mdl.quasi_velocity("panda_joint1_dot", "rad/s", "rate of joint panda_joint1", r"\dot q_{1}", mdl.dot(q_panda_joint1))
    rot_panda_link1 = [("z", q_panda_joint1)]
    r_panda_link1 = origin + frame([], [0.0, 0.0, 0.333])
    m_panda_link1 = mdl.parameter("m_panda_link1", "kg", 4.970684, "mass of link panda_link1", r"m_{1}", positive=True)
    j_panda_link1xx = mdl.parameter("j_panda_link1xx", "kg*m^2", 0.7034354292338562, "principal inertia of link panda_link1 about its centroid, body x axis", r"J_{1,xx}")
    j_panda_link1yy = mdl.parameter("j_panda_link1yy", "kg*m^2", 0.7071370144886006, "principal inertia of link panda_link1 about its centroid, body y axis", r"J_{1,yy}")
    j_panda_link1zz = mdl.parameter("j_panda_link1zz", "kg*m^2", 0.008524556277543094, "principal inertia of link panda_link1 about its centroid, body z axis", r"J_{1,zz}")
    #   principal axes of the inertia: [("z", -0.012949202627609858), ("y", -0.0093948593511462), ("x", 0.027577089643858882)] after the link's rotations
    mdl.body("panda_link1", m_panda_link1, r_panda_link1 + frame(rot_panda_link1, [0.003875, 0.002081, -0.04762]), rot_panda_link1 + [("z", -0.012949202627609858), ("y", -0.0093948593511462), ("x", 0.027577089643858882)], (j_panda_link1xx, j_panda_link1yy, j_panda_link1zz))
    # visual: mesh package://example-robot-data/robots/panda_description/meshes/visual/link1.dae, drawn as the box of its inertia

    # link 'panda_link2': joint 'panda_joint2' (revolute) from link 'panda_link1', origin xyz="0 0 0" rpy="-1.5707963267948966 0 0", axis "0 0 1"
    #   limits (not enforced): -1.7628 to 1.7628 rad, effort 87 N*m, velocity 2.175 rad/s
    q_panda_joint2 = mdl.coordinate("panda_joint2", "rad", "angle of joint panda_joint2 (panda_link2 relative to panda_link1)", r"q_{2}")
    mdl.quasi_velocity("panda_joint2_dot", "rad/s", "rate of joint panda_joint2", r"\dot q_{2}", mdl.dot(q_panda_joint2))
    rot_panda_link2 = [("z", q_panda_joint1), ("y", q_panda_joint2)]
    r_panda_link2 = r_panda_link1
    m_panda_link2 = mdl.parameter("m_panda_link2", "kg", 0.646926, "mass of link panda_link2", r"m_{2}", positive=True)
    j_panda_link2xx = mdl.parameter("j_panda_link2xx", "kg*m^2", 0.002734250497989517, "principal inertia of link panda_link2 about its centroid, body x axis", r"J_{2,xx}")
    j_panda_link2yy = mdl.parameter("j_panda_link2yy", "kg*m^2", 0.031032642565176648, "principal inertia of link panda_link2 about its centroid, body y axis", r"J_{2,yy}")
    j_panda_link2zz = mdl.parameter("j_panda_link2zz", "kg*m^2", 0.028300106936833852, "principal inertia of link panda_link2 about its centroid, body z axis", r"J_{2,zz}")
    #   principal axes of the inertia: [("z", -0.4194259313774347), ("y", 0.15139891734441063), ("x", 0.3928963445645107)] after the link's rotations
    mdl.body("panda_link2", m_panda_link2, r_panda_link2 + frame(rot_panda_link2, [-0.003141, 0.0034949999999999977, 0.028719999999999996]), rot_panda_link2 + [("z", -0.4194259313774347), ("y", 0.15139891734441063), ("x", 0.3928963445645107)], (j_panda_link2xx, j_panda_link2yy, j_panda_link2zz), parent="panda_link1")
    # visual: mesh package://example-robot-data/robots/panda_description/meshes/visual/link2.dae, drawn as the box of its inertia

    # link 'panda_link3': joint 'panda_joint3' (revolute) from link 'panda_link2', origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0", axis "0 0 1"
    #   limits (not enforced): -2.8973 to 2.8973 rad, effort 87 N*m, velocity 2.175 rad/s
    q_panda_joint3 = mdl.coordinate("panda_joint3", "rad", "angle of joint panda_joint3 (panda_link3 relative to panda_link2)", r"q_{3}")
    mdl.quasi_velocity("panda_joint3_dot", "rad/s", "rate of joint panda_joint3", r"\dot q_{3}", mdl.dot(q_panda_joint3))
    rot_panda_link3 = [("z", q_panda_joint1), ("y", q_panda_joint2), ("z", q_panda_joint3)]
    r_panda_link3 = r_panda_link2 + frame(rot_panda_link2, [0.0, 0.0, 0.316])
    m_panda_link3 = mdl.parameter("m_panda_link3", "kg", 3.228604, "mass of link panda_link3", r"m_{3}", positive=True)
    j_panda_link3xx = mdl.parameter("j_panda_link3xx", "kg*m^2", 0.0414792572706656, "principal inertia of link panda_link3 about its centroid, body x axis", r"J_{3,xx}")
    j_panda_link3yy = mdl.parameter("j_panda_link3yy", "kg*m^2", 0.0415013882886106, "principal inertia of link panda_link3 about its centroid, body y axis", r"J_{3,yy}")
    j_panda_link3zz = mdl.parameter("j_panda_link3zz", "kg*m^2", 0.0012463544407238256, "principal inertia of link panda_link3 about its centroid, body z axis", r"J_{3,zz}")
    #   principal axes of the inertia: [("z", -0.005955474304073998), ("y", 0.35378611395367643), ("x", -0.37509545839160857)] after the link's rotations
    mdl.body("panda_link3", m_panda_link3, r_panda_link3 + frame(rot_panda_link3, [0.027518, 0.03925200000000001, -0.066502]), rot_panda_link3 + [("z", -0.005955474304073998), ("y", 0.35378611395367643), ("x", -0.37509545839160857)], (j_panda_link3xx, j_panda_link3yy, j_panda_link3zz), parent="panda_link2")
    # visual: mesh package://example-robot-data/robots/panda_description/meshes/visual/link3.dae, drawn as the box of its inertia

    # link 'panda_link4': joint 'panda_joint4' (revolute) from link 'panda_link3', origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0", axis "0 0 1"
    #   limits (not enforced): -3.0718 to -0.0698 rad, effort 87 N*m, velocity 2.175 rad/s
    q_panda_joint4 = mdl.coordinate("panda_joint4", "rad", "angle of joint panda_joint4 (panda_link4 relative to panda_link3)", r"q_{4}")
    mdl.quasi_velocity("panda_joint4_dot", "rad/s", "rate of joint panda_joint4", r"\dot q_{4}", mdl.dot(q_panda_joint4))
    rot_panda_link4 = [("z", q_panda_joint1), ("y", q_panda_joint2), ("z", q_panda_joint3), ("y", -q_panda_joint4)]
    r_panda_link4 = r_panda_link3 + frame(rot_panda_link3, [0.0825, 0.0, 0.0])
    m_panda_link4 = mdl.parameter("m_panda_link4", "kg", 3.587895, "mass of link panda_link4", r"m_{4}", positive=True)
    j_panda_link4xx = mdl.parameter("j_panda_link4xx", "kg*m^2", 0.02814827624203977, "principal inertia of link panda_link4 about its centroid, body x axis", r"J_{4,xx}")
    j_panda_link4yy = mdl.parameter("j_panda_link4yy", "kg*m^2", 0.03495964042412703, "principal inertia of link panda_link4 about its centroid, body y axis", r"J_{4,yy}")
    j_panda_link4zz = mdl.parameter("j_panda_link4zz", "kg*m^2", 0.010620083333833186, "principal inertia of link panda_link4 about its centroid, body z axis", r"J_{4,zz}")
    #   principal axes of the inertia: [("z", 0.6332424286109212), ("y", -0.13539355025072308), ("x", -0.6439353701083053)] after the link's rotations
    mdl.body("panda_link4", m_panda_link4, r_panda_link4 + frame(rot_panda_link4, [-0.05317, -0.027453999999999992, 0.104419]), rot_panda_link4 + [("z", 0.6332424286109212), ("y", -0.13539355025072308), ("x", -0.6439353701083053)], (j_panda_link4xx, j_panda_link4yy, j_panda_link4zz), parent="panda_link3")
    # visual: mesh package://example-robot-data/robots/panda_description/meshes/visual/link4.dae, drawn as the box of its inertia

    # link 'panda_link5': joint 'panda_joint5' (revolute) from link 'panda_link4', origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0", axis "0 0 1"
    #   limits (not enforced): -2.8973 to 2.8973 rad, effort 12 N*m, velocity 2.61 rad/s
    q_panda_joint5 = mdl.coordinate("panda_joint5", "rad", "angle of joint panda_joint5 (panda_link5 relative to panda_link4)", r"q_{5}")
    mdl.quasi_velocity("panda_joint5_dot", "rad/s", "rate of joint panda_joint5", r"\dot q_{5}", mdl.dot(q_panda_joint5))
    rot_panda_link5 = [("z", q_panda_joint1), ("y", q_panda_joint2), ("z", q_panda_joint3), ("y", -q_panda_joint4), ("z", q_panda_joint5)]
    r_panda_link5 = r_panda_link4 + frame(rot_panda_link4, [-0.0825, 0.0, 0.384])
    m_panda_link5 = mdl.parameter("m_panda_link5", "kg", 1.225946, "mass of link panda_link5", r"m_{5}", positive=True)
    j_panda_link5xx = mdl.parameter("j_panda_link5xx", "kg*m^2", 0.036762538266730455, "principal inertia of link panda_link5 about its centroid, body x axis", r"J_{5,xx}")
    j_panda_link5yy = mdl.parameter("j_panda_link5yy", "kg*m^2", 0.028853091260661573, "principal inertia of link panda_link5 about its centroid, body y axis", r"J_{5,yy}")
    j_panda_link5zz = mdl.parameter("j_panda_link5zz", "kg*m^2", 0.008034370472607995, "principal inertia of link panda_link5 about its centroid, body z axis", r"J_{5,zz}")
    #   principal axes of the inertia: [("z", -0.28689982179630463), ("y", 0.1390198725436076), ("x", -0.04481489707637227)] after the link's rotations
    mdl.body("panda_link5", m_panda_link5, r_panda_link5 + frame(rot_panda_link5, [-0.011953, 0.041065, -0.038437]), rot_panda_link5 + [("z", -0.28689982179630463), ("y", 0.1390198725436076), ("x", -0.04481489707637227)], (j_panda_link5xx, j_panda_link5yy, j_panda_link5zz), parent="panda_link4")
    # visual: mesh package://example-robot-data/robots/panda_description/meshes/visual/link5.dae, drawn as the box of its inertia

    # link 'panda_link6': joint 'panda_joint6' (revolute) from link 'panda_link5', origin xyz="0 0 0" rpy="1.5707963267948966 0 0", axis "0 0 1"
    #   limits (not enforced): -0.0175 to 3.7525 rad, effort 12 N*m, velocity 2.61 rad/s
    q_panda_joint6 = mdl.coordinate("panda_joint6", "rad", "angle of joint panda_joint6 (panda_link6 relative to panda_link5)", r"q_{6}")
    mdl.quasi_velocity("panda_joint6_dot", "rad/s", "rate of joint panda_joint6", r"\dot q_{6}", mdl.dot(q_panda_joint6))
    rot_panda_link6 = [("z", q_panda_joint1), ("y", q_panda_joint2), ("z", q_panda_joint3), ("y", -q_panda_joint4), ("z", q_panda_joint5), ("y", -q_panda_joint6)]
    r_panda_link6 = r_panda_link5
    m_panda_link6 = mdl.parameter("m_panda_link6", "kg", 1.666555, "mass of link panda_link6", r"m_{6}", positive=True)
    j_panda_link6xx = mdl.parameter("j_panda_link6xx", "kg*m^2", 0.0015978650692349981, "principal inertia of link panda_link6 about its centroid, body x axis", r"J_{6,xx}")
    j_panda_link6yy = mdl.parameter("j_panda_link6yy", "kg*m^2", 0.005842761226567758, "principal inertia of link panda_link6 about its centroid, body y axis", r"J_{6,yy}")
    j_panda_link6zz = mdl.parameter("j_panda_link6zz", "kg*m^2", 0.004310373704197245, "principal inertia of link panda_link6 about its centroid, body z axis", r"J_{6,zz}")
    #   principal axes of the inertia: [("z", -0.29956453917722065), ("y", 0.07416206350057133), ("x", -0.19723065088844366)] after the link's rotations
    mdl.body("panda_link6", m_panda_link6, r_panda_link6 + frame(rot_panda_link6, [0.060149, 0.010517000000000002, -0.014117]), rot_panda_link6 + [("z", -0.29956453917722065), ("y", 0.07416206350057133), ("x", -0.19723065088844366)], (j_panda_link6xx, j_panda_link6yy, j_panda_link6zz), parent="panda_link5")
    # visual: mesh package://example-robot-data/robots/panda_description/meshes/visual/link6.dae, drawn as the box of its inertia

    # link 'panda_link7': joint 'panda_joint7' (revolute) from link 'panda_link6', origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0", axis "0 0 1"
    #   limits (not enforced): -2.8973 to 2.8973 rad, effort 12 N*m, velocity 2.61 rad/s
    #   merged: link 'panda_link8' (fixed joint 'panda_joint8')
    #   merged: link 'panda_hand' (fixed joint 'panda_hand_joint')
    #   merged: link 'panda_hand_tcp' (fixed joint 'panda_hand_tcp_joint')
    #   merged: link 'panda_leftfinger' (prismatic joint 'panda_finger_joint1' locked at 0)
    #   merged: link 'panda_rightfinger' (prismatic joint 'panda_finger_joint2' locked at 0)
    q_panda_joint7 = mdl.coordinate("panda_joint7", "rad", "angle of joint panda_joint7 (panda_link7 relative to panda_link6)", r"q_{7}")
    mdl.quasi_velocity("panda_joint7_dot", "rad/s", "rate of joint panda_joint7", r"\dot q_{7}", mdl.dot(q_panda_joint7))
    rot_panda_link7 = [("z", q_panda_joint1), ("y", q_panda_joint2), ("z", q_panda_joint3), ("y", -q_panda_joint4), ("z", q_panda_joint5), ("y", -q_panda_joint6), ("z", -q_panda_joint7)]
    r_panda_link7 = r_panda_link6 + frame(rot_panda_link6, [0.088, 0.0, 0.0])
    m_panda_link7 = mdl.parameter("m_panda_link7", "kg", 1.4955219999999998, "mass of link panda_link7", r"m_{7}", positive=True)
    j_panda_link7xx = mdl.parameter("j_panda_link7xx", "kg*m^2", 0.01666963272482823, "principal inertia of link panda_link7 about its centroid, body x axis", r"J_{7,xx}")
    j_panda_link7yy = mdl.parameter("j_panda_link7yy", "kg*m^2", 0.014154954759128039, "principal inertia of link panda_link7 about its centroid, body y axis", r"J_{7,yy}")
    j_panda_link7zz = mdl.parameter("j_panda_link7zz", "kg*m^2", 0.006489470427481145, "principal inertia of link panda_link7 about its centroid, body z axis", r"J_{7,zz}")
    #   principal axes of the inertia: [("z", -0.18909290280459118), ("y", -0.08899694868520165), ("x", -0.1189331745042844)] after the link's rotations
    mdl.body("panda_link7", m_panda_link7, r_panda_link7 + frame(rot_panda_link7, [0.0017208742976286557, -0.0013603544171612422, -0.1004852811486558]), rot_panda_link7 + [("z", -0.18909290280459118), ("y", -0.08899694868520165), ("x", -0.1189331745042844)], (j_panda_link7xx, j_panda_link7yy, j_panda_link7zz), parent="panda_link6")
    # visual: mesh package://example-robot-data/robots/panda_description/meshes/visual/link7.dae, drawn as the box of its inertia

    mdl.gravity(g)
    c_panda_joint1 = mdl.parameter("c_panda_joint1", "N*m*s/rad", 0.003, "viscous damping of joint panda_joint1 (URDF dynamics damping)", r"c_{1}")
    c_panda_joint2 = mdl.parameter("c_panda_joint2", "N*m*s/rad", 0.003, "viscous damping of joint panda_joint2 (URDF dynamics damping)", r"c_{2}")
    c_panda_joint3 = mdl.parameter("c_panda_joint3", "N*m*s/rad", 0.003, "viscous damping of joint panda_joint3 (URDF dynamics damping)", r"c_{3}")
    c_panda_joint4 = mdl.parameter("c_panda_joint4", "N*m*s/rad", 0.003, "viscous damping of joint panda_joint4 (URDF dynamics damping)", r"c_{4}")
    c_panda_joint5 = mdl.parameter("c_panda_joint5", "N*m*s/rad", 0.003, "viscous damping of joint panda_joint5 (URDF dynamics damping)", r"c_{5}")
    c_panda_joint6 = mdl.parameter("c_panda_joint6", "N*m*s/rad", 0.003, "viscous damping of joint panda_joint6 (URDF dynamics damping)", r"c_{6}")
    c_panda_joint7 = mdl.parameter("c_panda_joint7", "N*m*s/rad", 0.003, "viscous damping of joint panda_joint7 (URDF dynamics damping)", r"c_{7}")
    mdl.dissipation(0.5 * (c_panda_joint1 * mdl.dot(q_panda_joint1) ** 2 + c_panda_joint2 * mdl.dot(q_panda_joint2) ** 2 + c_panda_joint3 * mdl.dot(q_panda_joint3) ** 2 + c_panda_joint4 * mdl.dot(q_panda_joint4) ** 2 + c_panda_joint5 * mdl.dot(q_panda_joint5) ** 2 + c_panda_joint6 * mdl.dot(q_panda_joint6) ** 2 + c_panda_joint7 * mdl.dot(q_panda_joint7) ** 2))  # D = ½ Σ c q̇²
    e = ca.SX.zeros(7, 7)
    mdl.input("tau_panda_joint1", "N*m", "torque of joint panda_joint1", r"u_{1}")
    e[0, 0] = 1  # torque of joint panda_joint1 acts on q_panda_joint1
    mdl.input("tau_panda_joint2", "N*m", "torque of joint panda_joint2", r"u_{2}")
    e[1, 1] = 1  # torque of joint panda_joint2 acts on q_panda_joint2
    mdl.input("tau_panda_joint3", "N*m", "torque of joint panda_joint3", r"u_{3}")
    e[2, 2] = 1  # torque of joint panda_joint3 acts on q_panda_joint3
    mdl.input("tau_panda_joint4", "N*m", "torque of joint panda_joint4", r"u_{4}")
    e[3, 3] = 1  # torque of joint panda_joint4 acts on q_panda_joint4
    mdl.input("tau_panda_joint5", "N*m", "torque of joint panda_joint5", r"u_{5}")
    e[4, 4] = 1  # torque of joint panda_joint5 acts on q_panda_joint5
    mdl.input("tau_panda_joint6", "N*m", "torque of joint panda_joint6", r"u_{6}")
    e[5, 5] = 1  # torque of joint panda_joint6 acts on q_panda_joint6
    mdl.input("tau_panda_joint7", "N*m", "torque of joint panda_joint7", r"u_{7}")
    e[6, 6] = 1  # torque of joint panda_joint7 acts on q_panda_joint7
    mdl.input_map(e)
    return mdl
