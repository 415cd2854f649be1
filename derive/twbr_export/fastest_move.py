"""The fastest move of 1 m with Hominid 1 (``flexible_twbr``) under the 5 N·m torque limit.

A trajectory optimisation with CasADi's Opti and IPOPT on the exported
``state_derivative`` (loaded back with ``casadi.Function.load``, as a user would): minimise
the final time T over N intervals of piecewise-constant torques, multiple shooting with one
RK4 step per interval (h = T/N), from rest upright at the origin to rest upright 1 m ahead.
It writes the optimal torques as the input schedule ``twbr simulate --inputs`` reads, so the
run can be replayed open loop in the Rust simulator with ``--method rk4 --dt h``.

    python -m twbr_export.fastest_move --out DIR

writes ``DIR/state_derivative.casadi`` (the export), ``DIR/inputs.csv`` (t, tau_l, tau_r),
``DIR/optimal.json`` (T, N, h, the states at the knots, IPOPT's iterations and status) and
prints one summary line. Used and checked by ``tests/tests/casadi_export.rs``
(docs/optimal-control.md).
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

MODEL = "flexible_twbr"
DISTANCE = 1.0  # m, along x
LIMIT = 5.0  # N·m, each motor


def rk4_step(f: ca.Function, x: Any, u: Any, p: Any, h: Any) -> Any:
    """One classical RK4 step of ẋ = f(x, u, p), u held over the step (twbr's rk4)."""
    k1 = f(x, u, p)
    k2 = f(x + h / 2 * k1, u, p)
    k3 = f(x + h / 2 * k2, u, p)
    k4 = f(x + h * k3, u, p)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def solve(f: ca.Function, p: list[float], intervals: int, nq: int) -> dict[str, Any]:
    """The minimum-time move; ``f`` the loaded state_derivative, ``p`` the parameters."""
    nx, nu = f.size1_in(0), f.size1_in(1)
    opti = ca.Opti()
    x = opti.variable(nx, intervals + 1)
    u = opti.variable(nu, intervals)
    t_final = opti.variable()
    opti.minimize(t_final)
    # One RK4 step as an SX function of (x, u, T): the model's SX graph inlined.
    xs, us, ts = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("T")
    step = ca.Function("step", [xs, us, ts], [rk4_step(f, xs, us, p, ts / intervals)])
    for k in range(intervals):
        opti.subject_to(x[:, k + 1] == step(x[:, k], u[:, k], t_final))
    x_start = np.zeros(nx)
    x_goal = np.zeros(nx)
    x_goal[0] = DISTANCE
    opti.subject_to(x[:, 0] == x_start)
    # At rest 1 m ahead (x = 1, y = 0, α = 0), both trunk bodies upright (θ_b1 = θ_b2 = 0);
    # the wheel angles free.
    opti.subject_to(x[:5, intervals] == x_goal[:5])
    opti.subject_to(x[nq:, intervals] == 0)
    opti.subject_to(opti.bounded(-LIMIT, u, LIMIT))
    opti.subject_to(opti.bounded(0.2, t_final, 10.0))
    # Initial guess: a straight line at constant speed over 2 s.
    guess = np.zeros((nx, intervals + 1))
    guess[0, :] = np.linspace(0.0, DISTANCE, intervals + 1)
    opti.set_initial(x, guess)
    opti.set_initial(t_final, 2.0)
    opti.solver(
        "ipopt", {"print_time": False}, {"print_level": 0, "tol": 1e-10, "bound_relax_factor": 0.0}
    )
    sol = opti.solve()
    stats = sol.stats()
    return {
        "t_final": float(sol.value(t_final)),
        "intervals": intervals,
        "u": np.atleast_2d(sol.value(u)).reshape(nu, intervals),
        "x": np.atleast_2d(sol.value(x)).reshape(nx, intervals + 1),
        "iterations": int(stats["iter_count"]),
        "status": str(stats["return_status"]),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m twbr_export.fastest_move")
    parser.add_argument("--out", type=Path, required=True, help="output folder (created)")
    parser.add_argument("--intervals", type=int, default=40, help="shooting intervals N")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    args.out.mkdir(parents=True, exist_ok=True)
    export = build(load_ir(MODEL))
    saved = args.out / "state_derivative.casadi"
    export.functions["state_derivative"].save(str(saved))
    f = ca.Function.load(str(saved))  # what a user does with the exported file
    ir = load_ir(MODEL)
    nq = len(ir["coordinates"])
    inputs = [i["name"] for i in ir["inputs"]]
    p = [float(v["default"]) for v in ir["parameters"]]
    r = solve(f, p, args.intervals, nq)
    h = r["t_final"] / r["intervals"]
    with (args.out / "inputs.csv").open("w", encoding="utf-8") as fh:
        fh.write(",".join(["t", *inputs]) + "\n")
        for k in range(r["intervals"]):
            fh.write(",".join(repr(v) for v in [k * h, *r["u"][:, k].tolist()]) + "\n")
    seconds = time.perf_counter() - start
    doc = {
        "model": MODEL,
        "t_final": r["t_final"],
        "intervals": r["intervals"],
        "h": h,
        "iterations": r["iterations"],
        "status": r["status"],
        "seconds": seconds,
        "x": r["x"].T.tolist(),
        "u": r["u"].T.tolist(),
    }
    (args.out / "optimal.json").write_text(json.dumps(doc), encoding="utf-8")
    print(
        f"{MODEL}: 1 m in T = {r['t_final']:.6f} s ({r['intervals']} RK4 intervals, "
        f"h = {h!r} s); IPOPT {r['status']} after {r['iterations']} iterations, "
        f"{seconds:.1f} s; wrote {args.out / 'inputs.csv'}"
    )
    return 0 if r["status"] == "Solve_Succeeded" else 1


if __name__ == "__main__":
    sys.exit(main())
