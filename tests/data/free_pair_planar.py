"""free_pair_planar: imported from tests/data/free_pair.urdf by `twbr import-urdf`.

Robot 'free_pair', planar base (below). One body per moving
link, named after it, its fixed children merged into it; the comment above each body
names its URDF link and joint. Edit freely: this file, not the URDF, is what derives.

Base (--base planar): the root link 'base_link' and the links fixed to it move in the
world's x-y plane at a constant height and turn about z: base_x, base_y of its origin and
base_yaw.
"""

from __future__ import annotations

import casadi as ca

from twbr_derive.model import Model, chain_rotation


def frame(rotations: list[tuple[str, ca.SX | float]], offset: list[float]) -> ca.SX:
    """A vector fixed in the frame of ``rotations`` (its components ``offset``), in {OXYZ}."""
    return chain_rotation(rotations) @ ca.SX(offset)


def build() -> Model:
    mdl = Model("free_pair_planar", "free_pair (URDF)", source="tests/data/free_pair.urdf")
    g = mdl.parameter("g", "m/s^2", 9.81, "gravitational acceleration", "g", positive=True)

    # The base (--base planar): link 'base_link'.
    q_base_x = mdl.coordinate("base_x", "m", "x of the root link's origin", r"x")
    q_base_y = mdl.coordinate("base_y", "m", "y of the root link's origin", r"y")
    q_base_yaw = mdl.coordinate("base_yaw", "rad", "yaw of the root link about z", r"\psi")
    rot_base_link = [("z", q_base_yaw)]
    r_base_link = ca.vertcat(q_base_x, q_base_y, 0)
    mdl.quasi_velocity("base_x_dot", "m/s", "rate of base_x", r"\dot{x}", mdl.dot(q_base_x))
    mdl.quasi_velocity("base_y_dot", "m/s", "rate of base_y", r"\dot{y}", mdl.dot(q_base_y))
    mdl.quasi_velocity("base_yaw_dot", "rad/s", "rate of base_yaw", r"\dot{\psi}", mdl.dot(q_base_yaw))
    m_base_link = mdl.parameter("m_base_link", "kg", 3.0, "mass of link base_link", r"m_{0}", positive=True)
    j_base_linkxx = mdl.parameter("j_base_linkxx", "kg*m^2", 0.03949366212487847, "principal inertia of link base_link about its centroid, body x axis", r"J_{0,xx}")
    j_base_linkyy = mdl.parameter("j_base_linkyy", "kg*m^2", 0.04966634082669681, "principal inertia of link base_link about its centroid, body y axis", r"J_{0,yy}")
    j_base_linkzz = mdl.parameter("j_base_linkzz", "kg*m^2", 0.060839997048424736, "principal inertia of link base_link about its centroid, body z axis", r"J_{0,zz}")
    #   principal axes of the inertia: [("z", -0.12114933494789497), ("y", -0.03511480201034823), ("x", -0.05999954245199864)] after the link's rotations
    mdl.body("base_link", m_base_link, r_base_link + frame(rot_base_link, [0.05000000000000001, -0.02, 0.03]), rot_base_link + [("z", -0.12114933494789497), ("y", -0.03511480201034823), ("x", -0.05999954245199864)], (j_base_linkxx, j_base_linkyy, j_base_linkzz))
    # visual: box at origin xyz="0 0 0" rpy="0 0 0": its centre is 6.164e-2 m from the centroid (mdl.shape centres a shape on it), so drawn as the box of its inertia

    # link 'arm': joint 'shoulder' (revolute) from link 'base_link', origin xyz="0.1 0.05 -0.05" rpy="0.3 0 0", axis "1 0 0"
    #   limits (not enforced): -2 to 2 rad, effort 5 N*m, velocity 10 rad/s
    q_shoulder = mdl.coordinate("shoulder", "rad", "angle of joint shoulder (arm relative to base_link)", r"q_{1}")
    mdl.quasi_velocity("shoulder_dot", "rad/s", "rate of joint shoulder", r"\dot q_{1}", mdl.dot(q_shoulder))
    rot_arm = [("z", q_base_yaw), ("x", q_shoulder)]
    r_arm = r_base_link + frame(rot_base_link, [0.1, 0.05, -0.05])
    m_arm = mdl.parameter("m_arm", "kg", 1.0, "mass of link arm", r"m_{1}", positive=True)
    j_armxx = mdl.parameter("j_armxx", "kg*m^2", 0.014, "principal inertia of link arm about its centroid, body x axis", r"J_{1,xx}")
    j_armyy = mdl.parameter("j_armyy", "kg*m^2", 0.014, "principal inertia of link arm about its centroid, body y axis", r"J_{1,yy}")
    j_armzz = mdl.parameter("j_armzz", "kg*m^2", 0.001, "principal inertia of link arm about its centroid, body z axis", r"J_{1,zz}")
    #   principal axes of the inertia: [("x", 0.29999999999999993)] after the link's rotations
    mdl.body("arm", m_arm, r_arm + frame(rot_arm, [0.0, 0.05910404133226791, -0.19106729782512122]), rot_arm + [("x", 0.29999999999999993)], (j_armxx, j_armyy, j_armzz), parent="base_link")

    mdl.gravity(g)
    c_shoulder = mdl.parameter("c_shoulder", "N*m*s/rad", 0.2, "viscous damping of joint shoulder (URDF dynamics damping)", r"c_{1}")
    mdl.dissipation(0.5 * (c_shoulder * mdl.dot(q_shoulder) ** 2))  # D = ½ Σ c q̇²
    e = ca.SX.zeros(4, 1)
    mdl.input("tau_shoulder", "N*m", "torque of joint shoulder", r"u_{1}")
    e[3, 0] = 1  # torque of joint shoulder acts on q_shoulder
    mdl.input_map(e)
    return mdl
