"""A receding-horizon (MPC) loop for Hominid 1 (``flexible_twbr``) on the CasADi export.

Each sample (every h = 0.05 s) an optimal-control problem over the next H = 20 samples
(1 s) is solved by IPOPT: RK4 multiple shooting of the loaded ``state_derivative``, the
torques within ±5 N·m, a quadratic cost on the distance from the goal (1 m ahead, upright,
at rest) and on the torques. Its first torque is applied for one sample to the plant, the
same equations integrated by RK4 with 10 substeps; the next problem starts from where the
plant is, warm-started with the previous solution shifted by one sample. The robot starts
at rest with both trunk bodies tilted by 0.05 rad.

    python -m twbr_export.receding_horizon --out DIR [--samples 60]

writes ``DIR/mpc.json`` (the plant's states and the applied torques at every sample) and
prints one summary line. Checked by
``tests/tests/casadi_export.rs`` (docs/optimal-control.md).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from twbr_export.casadi_export import build, load_ir
from twbr_export.fastest_move import DISTANCE, LIMIT, MODEL, rk4_step

SAMPLE = 0.05  # s
HORIZON = 20  # samples
SUBSTEPS = 10  # RK4 substeps of the plant per sample
TILT = 0.05  # rad, initial tilt of both trunk bodies


def controller(f: ca.Function, p: list[float], nq: int) -> ca.Function:
    """The MPC problem as a function (x0, x guess, u guess) -> (u, x)."""
    nx, nu = f.size1_in(0), f.size1_in(1)
    opti = ca.Opti()
    x = opti.variable(nx, HORIZON + 1)
    u = opti.variable(nu, HORIZON)
    x0 = opti.parameter(nx)
    goal = np.zeros(nx)
    goal[0] = DISTANCE
    # Weights: position and tilt errors in m and rad, rates in m/s and rad/s, torques in N·m.
    weight = np.ones(nx)
    weight[0], weight[3], weight[4] = 100.0, 10.0, 10.0
    weight[5:nq] = 0.0  # the wheel angles are free
    xs, us = ca.SX.sym("x", nx), ca.SX.sym("u", nu)
    step = ca.Function("step", [xs, us], [rk4_step(f, xs, us, p, SAMPLE)])
    cost = 0
    for k in range(HORIZON):
        opti.subject_to(x[:, k + 1] == step(x[:, k], u[:, k]))
        e = x[:, k + 1] - goal
        cost += ca.sumsqr(np.sqrt(weight) * e) + 0.01 * ca.sumsqr(u[:, k])
    opti.minimize(cost)
    opti.subject_to(x[:, 0] == x0)
    opti.subject_to(opti.bounded(-LIMIT, u, LIMIT))
    opti.solver(
        "ipopt",
        {"print_time": False},
        {"print_level": 0, "sb": "yes", "tol": 1e-8, "bound_relax_factor": 0.0},
    )
    # A decision variable among the inputs is its initial guess.
    return opti.to_function("mpc", [x0, x, u], [u, x], ["x0", "x_guess", "u_guess"], ["u", "x"])


def plant_step(f: ca.Function, p: list[float]) -> ca.Function:
    """One sample of the plant: RK4 with SUBSTEPS substeps, the torque held."""
    nx, nu = f.size1_in(0), f.size1_in(1)
    xs, us = ca.SX.sym("x", nx), ca.SX.sym("u", nu)
    y = xs
    for _ in range(SUBSTEPS):
        y = rk4_step(f, y, us, p, SAMPLE / SUBSTEPS)
    return ca.Function("plant", [xs, us], [y])


def run(samples: int) -> dict[str, Any]:
    """The closed loop over ``samples`` samples."""
    ir = load_ir(MODEL)
    f = build(ir).functions["state_derivative"]
    nq = len(ir["coordinates"])
    p = [float(v["default"]) for v in ir["parameters"]]
    mpc, plant = controller(f, p, nq), plant_step(f, p)
    nx, nu = f.size1_in(0), f.size1_in(1)
    x = np.zeros(nx)
    x[3] = x[4] = TILT
    xg = np.tile(x[:, None], (1, HORIZON + 1))
    ug = np.zeros((nu, HORIZON))
    states, torques = [x.tolist()], []
    for _ in range(samples):
        u_opt, x_opt = (np.array(v) for v in mpc(x, xg, ug))
        u0 = u_opt[:, 0]
        x = np.array(plant(x, u0)).ravel()
        states.append(x.tolist())
        torques.append(u0.tolist())
        # Warm start: the plan shifted by one sample, its last sample repeated.
        xg = np.hstack([x_opt[:, 1:], x_opt[:, -1:]])
        xg[:, 0] = x
        ug = np.hstack([u_opt[:, 1:], u_opt[:, -1:]])
    return {"model": MODEL, "sample": SAMPLE, "horizon": HORIZON, "states": states, "u": torques}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m twbr_export.receding_horizon")
    parser.add_argument("--out", type=Path, required=True, help="output folder (created)")
    parser.add_argument("--samples", type=int, default=60, help="closed-loop samples")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    r = run(args.samples)
    seconds = time.perf_counter() - start
    args.out.mkdir(parents=True, exist_ok=True)
    r["seconds"] = seconds
    (args.out / "mpc.json").write_text(json.dumps(r), encoding="utf-8")
    end = r["states"][-1]
    peak = max(abs(v) for u in r["u"] for v in u)
    print(
        f"{MODEL}: MPC, {args.samples} samples of {SAMPLE} s, horizon {HORIZON}: at "
        f"t = {args.samples * SAMPLE:.2f} s x = {end[0]:.4f} m, theta_b1 = {end[3]:.2e} rad, "
        f"largest torque {peak:.3f} N·m; {seconds:.1f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
