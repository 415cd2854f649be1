"""The committed IR's tapes rebuilt as CasADi SX functions (nothing derived again).

Each IR function is a straight-line tape (``derive/twbr_derive/tape.py``): running it on SX
symbols instead of numbers gives the same shortened expressions, one SX node per tape
instruction. From them:

- ``mass_matrix(q, p) -> m``, ``forces(q, qr_dot, p) -> f``, ``input_matrix(q, p) -> se``,
  ``velocity_map(q, p) -> s_t``: the IR's functions as they are;
- ``state_derivative(x, u, p) -> x_dot`` with x = [q, q̇r], ẋ = [Sᵀ(q) q̇r, q̈r] and
  q̈r = m⁻¹ (f + SE u), the solve an LDLᵀ factorisation of m unrolled in SX over m's
  structural zeros, or, where the IR has it and it takes fewer operations (the rule codegen
  uses), the IR's articulated-body recursion ``forward_dynamics``.

The symbols carry the model's names (coordinates, quasi-velocities, inputs, parameters);
``default_parameters() -> p`` holds the model's documented parameter values (CasADi's
``default_in`` is one scalar per input, so ``p`` cannot default to a vector).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca

SX = Any  # casadi.SX (casadi ships no type information)

UNARY: dict[str, Callable[[SX], SX]] = {
    "neg": lambda a: -a,
    "sq": lambda a: a * a,
    "twice": lambda a: 2 * a,
    "inv": lambda a: 1 / a,
    "sqrt": ca.sqrt,
    "sin": ca.sin,
    "cos": ca.cos,
    "tan": ca.tan,
    "atan": ca.atan,
    "tanh": ca.tanh,
    "exp": ca.exp,
    "log": ca.log,
    "abs": ca.fabs,
}
BINARY: dict[str, Callable[[SX, SX], SX]] = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "div": lambda a, b: a / b,
    "pow": ca.power,
    "atan2": ca.atan2,
}

# The functions the export writes, in the order `--function all` writes them.
FUNCTIONS = (
    "state_derivative",
    "mass_matrix",
    "forces",
    "input_matrix",
    "velocity_map",
    "default_parameters",
)
# The IR functions the four matrix functions are, with their CasADi output name.
MATRICES = {
    "mass_matrix": ("m", ("q", "p")),
    "forces": ("f", ("q", "qr_dot", "p")),
    "input_matrix": ("se", ("q", "p")),
    "velocity_map": ("s_t", ("q", "p")),
}


class ExportError(Exception):
    """A user's mistake or an IR the export cannot read: one line, names what and where."""


def repository_ir_dir() -> Path:
    """The committed IR of this repository, ``crates/twbr-model/ir``."""
    return Path(__file__).resolve().parents[2] / "crates" / "twbr-model" / "ir"


def load_ir(model: str, ir_dir: Path | None = None) -> dict[str, Any]:
    """The IR document of ``model`` from ``ir_dir`` (default: the repository's)."""
    folder = ir_dir if ir_dir is not None else repository_ir_dir()
    path = folder / f"{model}.json"
    if not path.is_file():
        known = sorted(p.stem for p in folder.glob("*.json")) if folder.is_dir() else []
        if known:
            raise ExportError(f"unknown model {model!r} (no {path}); known: {', '.join(known)}")
        raise ExportError(f"no IR for model {model!r}: {path} does not exist")
    try:
        with path.open(encoding="utf-8") as fh:
            doc: dict[str, Any] = json.load(fh)
    except (OSError, ValueError) as e:
        raise ExportError(f"{path}: cannot read the IR: {e}") from e
    if doc.get("ir_version") != 1 or not isinstance(doc.get("functions"), list):
        raise ExportError(f"{path}: not an IR version 1 document")
    return doc


def operation_count_ir(fn: dict[str, Any]) -> int:
    """Operations of an IR tape (inputs and constants not counted, as tape.py counts)."""
    return sum(1 for ins in fn["tape"] if ins[0] not in ("input", "const"))


_NOT_OPERATIONS = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}


def operation_count(f: ca.Function) -> int:
    """Operations of an SX function (inputs, outputs and constants not counted)."""
    return sum(1 for k in range(f.n_instructions()) if f.instruction_id(k) not in _NOT_OPERATIONS)


def ldl_operations(k: int, zeros: set[tuple[int, int]]) -> int:
    """Operations of :func:`solve_ldl` for a k×k matrix with structural zeros ``zeros``
    (the reference the operation-count test compares the saved function with)."""
    counter = _Counter()
    m: list[list[Any]] = [[None if (i, j) in zeros else 0.0 for j in range(k)] for i in range(k)]
    solve_ldl(m, [0.0] * k, counter)
    return counter.ops


class ScalarOps:
    """The scalar operations :func:`solve_ldl` performs, on SX (or on floats)."""

    def mul(self, a: Any, b: Any) -> Any:
        return a * b

    def sub(self, a: Any, b: Any) -> Any:
        return a - b

    def div(self, a: Any, b: Any) -> Any:
        return a / b

    def neg(self, a: Any) -> Any:
        return -a


class _Counter(ScalarOps):
    """Counts the operations instead of performing them."""

    def __init__(self) -> None:
        self.ops = 0

    def mul(self, a: Any, b: Any) -> Any:
        self.ops += 1
        return 0.0

    def sub(self, a: Any, b: Any) -> Any:
        self.ops += 1
        return 0.0

    def div(self, a: Any, b: Any) -> Any:
        self.ops += 1
        return 0.0

    def neg(self, a: Any) -> Any:
        self.ops += 1
        return 0.0


def solve_ldl(m: list[list[Any]], b: list[Any], ops: ScalarOps) -> list[Any]:
    """x = m⁻¹ b by m = L D Lᵀ (L unit lower triangular, no square roots), unrolled.

    ``None`` in ``m`` is a structural zero; fill-in of L is tracked, so no operation is
    spent on a zero. Only the lower triangle of ``m`` is read."""
    k = len(b)
    low: list[list[Any]] = [[None] * k for _ in range(k)]
    d: list[Any] = [None] * k
    for j in range(k):
        # v_i = L_ji d_i (i < j), shared by the pivot and the column below it.
        v = [None if low[j][i] is None else ops.mul(low[j][i], d[i]) for i in range(j)]
        acc = m[j][j]
        for i in range(j):
            if v[i] is not None:
                acc = ops.sub(acc, ops.mul(low[j][i], v[i]))
        d[j] = acc
        for r in range(j + 1, k):
            s = m[r][j]
            for i in range(j):
                if v[i] is not None and low[r][i] is not None:
                    t = ops.mul(low[r][i], v[i])
                    s = ops.neg(t) if s is None else ops.sub(s, t)
            low[r][j] = None if s is None else ops.div(s, d[j])
    z = list(b)
    for r in range(k):
        for i in range(r):
            if low[r][i] is not None:
                z[r] = ops.sub(z[r], ops.mul(low[r][i], z[i]))
    x: list[Any] = [ops.div(z[r], d[r]) for r in range(k)]
    for r in reversed(range(k)):
        for i in range(r + 1, k):
            if low[i][r] is not None:
                x[r] = ops.sub(x[r], ops.mul(low[i][r], x[i]))
    return x


def run_tape(fn: dict[str, Any], args: dict[str, list[SX]]) -> dict[str, SX]:
    """The outputs of IR function ``fn`` as dense SX matrices, its tape run on ``args``."""
    values: list[SX] = []
    name = fn["name"]
    for n, ins in enumerate(fn["tape"]):
        op = ins[0]
        if op == "input":
            values.append(args[ins[1]][ins[2]])
        elif op == "const":
            values.append(ca.SX(float(ins[1])))
        elif op in UNARY and len(ins) == 2:
            values.append(UNARY[op](values[ins[1]]))
        elif op in BINARY and len(ins) == 3:
            values.append(BINARY[op](values[ins[1]], values[ins[2]]))
        else:
            raise ExportError(f"function {name}: instruction {n}: unknown operation {ins!r}")
    out: dict[str, SX] = {}
    for o in fn["outputs"]:
        mat = ca.SX(o["rows"], o["cols"])
        for row, col, ref in o["entries"]:
            mat[row, col] = values[ref]
        out[o["name"]] = mat
    return out


@dataclass
class Export:
    """The CasADi functions of one model and what went into them."""

    model: str
    functions: dict[str, ca.Function]
    # "cholesky" (the unrolled LDLᵀ of m) or "recursion" (the IR's forward_dynamics).
    solve: str
    # The operation count of the IR's own tapes each function was built from (for
    # state_derivative: the tapes it reads plus the unrolled solve).
    ir_operations: dict[str, int] = field(default_factory=dict)


def _names(ir: dict[str, Any], key: str) -> list[str]:
    return [str(v["name"]) for v in ir[key]]


def build(ir: dict[str, Any], *, solve: str = "auto") -> Export:
    """Every function of :data:`FUNCTIONS` for the IR document ``ir``.

    ``solve``: ``"auto"`` (the recursion where the IR has it and it takes fewer operations
    than m, f, SE and the factorisation, as codegen decides), ``"cholesky"`` or
    ``"recursion"``."""
    model = str(ir["model"]["name"])
    fns = {f["name"]: f for f in ir["functions"]}
    for needed in MATRICES:
        if needed not in fns:
            raise ExportError(f"model {model}: the IR has no function {needed!r}")
    coords, qrs = _names(ir, "coordinates"), _names(ir, "quasi_velocities")
    inputs, params = _names(ir, "inputs"), _names(ir, "parameters")
    nk = len(qrs)
    sym = {
        "q": [ca.SX.sym(n) for n in coords],
        "qr_dot": [ca.SX.sym(n) for n in qrs],
        "u": [ca.SX.sym(n) for n in inputs],
        "p": [ca.SX.sym(n) for n in params],
    }
    vec = {k: ca.vertcat(*v) if v else ca.SX(0, 1) for k, v in sym.items()}
    defaults = [float(p["default"]) for p in ir["parameters"]]
    x = ca.vertcat(vec["q"], vec["qr_dot"])
    vec["x"] = x

    def function(name: str, ins: tuple[str, ...], oname: str, expr: SX) -> ca.Function:
        return ca.Function(name, [vec[i] for i in ins], [expr], list(ins), [oname])

    out: dict[str, ca.Function] = {}
    ir_ops: dict[str, int] = {}
    tapes: dict[str, SX] = {}
    for fname, (oname, ins) in MATRICES.items():
        tapes[oname] = run_tape(fns[fname], sym)[oname]
        out[fname] = function(fname, ins, oname, tapes[oname])
        ir_ops[fname] = operation_count_ir(fns[fname])

    m_zero = {(i, j) for i in range(nk) for j in range(nk)} - {
        (r, c) for r, c, _ in fns["mass_matrix"]["outputs"][0]["entries"]
    }
    cholesky_ops = sum(ir_ops[n] for n in ("mass_matrix", "forces", "input_matrix"))
    cholesky_ops += ldl_operations(nk, m_zero)
    recursion_ops = (
        operation_count_ir(fns["forward_dynamics"]) if "forward_dynamics" in fns else None
    )
    if solve not in ("auto", "cholesky", "recursion"):
        raise ExportError(f"unknown solve {solve!r}: expected auto, cholesky or recursion")
    if solve == "recursion" and recursion_ops is None:
        raise ExportError(f"model {model}: the IR has no function forward_dynamics")
    use = solve
    if solve == "auto":
        cheaper = recursion_ops is not None and recursion_ops < cholesky_ops
        use = "recursion" if cheaper else "cholesky"

    qr_ddot = run_tape(fns["forward_dynamics"], sym)["qr_ddot"] if use == "recursion" else None
    x_dot = _state_derivative(tapes, qr_ddot, vec["qr_dot"], vec["u"], m_zero)
    # What the IR's tapes and the glue around them (products, the solve) take, counted on
    # placeholders with the tapes' sparsity: the reference of the saved function's count.
    holders = {
        k: ca.SX(v.sparsity()) if v.nnz() == 0 else _placeholder(k, v) for k, v in tapes.items()
    }
    fd_holder = None if qr_ddot is None else ca.SX.sym("qr_ddot", nk)
    glue = ca.Function(
        "glue",
        [ca.vertcat(*[ca.vec(h) for h in holders.values()]), vec["qr_dot"], vec["u"]]
        + ([] if fd_holder is None else [fd_holder]),
        [_state_derivative(holders, fd_holder, vec["qr_dot"], vec["u"], m_zero)],
    )
    read = ["velocity_map"] + (
        ["forward_dynamics"] if use == "recursion" else ["mass_matrix", "forces", "input_matrix"]
    )
    ir_ops["state_derivative"] = sum(operation_count_ir(fns[n]) for n in read)
    ir_ops["state_derivative"] += operation_count(glue)
    # The tapes of m, f, SE and Sᵀ each compute their own sines and parameter terms: one
    # graph with the common subexpressions shared (CasADi's cse).
    x_dot = ca.cse(x_dot)
    out["state_derivative"] = function("state_derivative", ("x", "u", "p"), "x_dot", x_dot)
    # The parameter defaults travel with the functions (CasADi's default_in is one scalar
    # per input, not a vector): default_parameters() -> p.
    out["default_parameters"] = ca.Function("default_parameters", [], [ca.DM(defaults)], [], ["p"])
    ordered = {name: out[name] for name in FUNCTIONS}
    return Export(model=model, functions=ordered, solve=use, ir_operations=ir_ops)


def _placeholder(name: str, like: SX) -> SX:
    """Symbols with the sparsity of ``like`` (the structural zeros stay zeros)."""
    sp = like.sparsity()
    holder = ca.SX(sp)
    nz = ca.SX.sym(name, sp.nnz())
    for n, (r, c) in enumerate(zip(*sp.get_triplet(), strict=True)):
        holder[r, c] = nz[n]
    return holder


def _state_derivative(
    t: dict[str, SX], qr_ddot: SX | None, qr_dot: SX, u: SX, m_zero: set[tuple[int, int]]
) -> SX:
    """ẋ = [Sᵀ q̇r, q̈r]: q̈r given (the recursion) or m⁻¹ (f + SE u) by :func:`solve_ldl`."""
    q_dot = ca.mtimes(t["s_t"], qr_dot)
    if qr_ddot is None:
        nk = qr_dot.numel()
        rhs = t["f"] + ca.mtimes(t["se"], u) if u.numel() else t["f"]
        m = t["m"]
        dense = [[None if (i, j) in m_zero else m[i, j] for j in range(nk)] for i in range(nk)]
        qr_ddot = ca.vertcat(*solve_ldl(dense, [rhs[i] for i in range(nk)], ScalarOps()))
    return ca.vertcat(q_dot, qr_ddot)
