"""The first bending frequency of the segmented trunk, from a member's IR.

The trunk is linearized about the upright equilibrium (q = 0, q̇r = 0, u = 0, default
parameters) with the chassis and the wheels held still (θ_b1, x, y, α, φ_l, φ_r fixed): a
cantilever of N segments clamped at the waist on the chassis. With t the trunk's pitches
θ_b2 … θ_b{N+1} (coordinates, and quasi-velocities θ̇_b2 … θ̇_b{N+1}, so q̇_t = q̇r_t at
q = 0), the residual r = f + SE·u − m·q̈r (24) gives

    m_tt δθ̈ = ∂r_t/∂q_t δθ + ∂r_t/∂q̇r_t δθ̇,

and the undamped natural frequencies are ω² = eig(m_tt⁻¹ K), K = −∂r_t/∂q_t (the joint
springs less gravity's destabilising moment). The first bending frequency is the lowest
√ω² / 2π (Hz); damping (∂r/∂q̇r) is left out, as a natural frequency is defined.

The tapes are evaluated by a plain interpreter (nothing of codegen): ``mass_matrix`` and
``residual_jacobian`` of the IR document.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

# The IR's operations (shared with derive/tests/ir_tape.py).
UNARY: dict[str, Callable[[float], float]] = {
    "neg": lambda a: -a,
    "sq": lambda a: a * a,
    "twice": lambda a: 2.0 * a,
    "inv": lambda a: 1.0 / a,
    "sqrt": math.sqrt,
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "atan": math.atan,
    "tanh": math.tanh,
    "exp": math.exp,
    "log": math.log,
    "abs": abs,
}
BINARY: dict[str, Callable[[float, float], float]] = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "div": lambda a, b: a / b,
    "pow": lambda a, b: a**b,
    "atan2": math.atan2,
}


def evaluate(ir: dict[str, Any], name: str, args: dict[str, Array]) -> dict[str, Array]:
    """The outputs of IR function ``name`` at the named argument vectors (dense)."""
    fn = next(f for f in ir["functions"] if f["name"] == name)
    values: list[float] = []
    for ins in fn["tape"]:
        op = ins[0]
        if op == "input":
            values.append(float(args[ins[1]][ins[2]]))
        elif op == "const":
            values.append(float(ins[1]))
        elif len(ins) == 2:
            values.append(UNARY[op](values[ins[1]]))
        else:
            values.append(BINARY[op](values[ins[1]], values[ins[2]]))
    out: dict[str, Array] = {}
    for o in fn["outputs"]:
        mat = np.zeros((o["rows"], o["cols"]))
        for row, col, ref in o["entries"]:
            mat[row, col] = values[ref]
        out[o["name"]] = mat
    return out


def trunk_frequencies(ir: dict[str, Any], n: int) -> Array:
    """Undamped natural frequencies (Hz, ascending) of the trunk of N = ``n`` segments,
    clamped at the waist on a fixed chassis, about upright at the default parameters."""
    sizes = ir["sizes"]
    coordinates = [c["name"] for c in ir["coordinates"]]
    rates = [c["name"] for c in ir["quasi_velocities"]]
    pitches = [f"theta_b{i + 1}" for i in range(1, n + 1)]
    qi = [coordinates.index(t) for t in pitches]
    ri = [rates.index(f"{t}_dot") for t in pitches]
    p = np.array([x["default"] for x in ir["parameters"]], float)
    q, qr = np.zeros(sizes["q"]), np.zeros(sizes["qr_dot"])
    m = evaluate(ir, "mass_matrix", {"q": q, "p": p})["m"]
    jac = evaluate(
        ir,
        "residual_jacobian",
        {
            "q": q,
            "qr_dot": qr,
            "qr_ddot": np.zeros(sizes["qr_dot"]),
            "u": np.zeros(sizes["u"]),
            "p": p,
        },
    )
    m_tt = m[np.ix_(ri, ri)]
    k_tt = -jac["dr_dq"][np.ix_(ri, qi)]
    omega2 = np.sort(np.linalg.eigvals(np.linalg.solve(m_tt, k_tt)).real)
    if omega2[0] <= 0:
        raise ValueError(f"N = {n}: the clamped trunk is not stable upright (ω² = {omega2[0]:.3g})")
    return np.sqrt(omega2) / (2 * math.pi)


def first_bending_frequency(ir: dict[str, Any], n: int) -> float:
    """The lowest of :func:`trunk_frequencies` (Hz)."""
    return float(trunk_frequencies(ir, n)[0])
