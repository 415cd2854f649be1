"""CasADi functions → the IR's straight-line program (SSA tape with shared subexpressions)."""

from __future__ import annotations

from typing import Any

import casadi as ca

OPS: dict[int, tuple[str, int]] = {
    ca.OP_ADD: ("add", 2),
    ca.OP_SUB: ("sub", 2),
    ca.OP_MUL: ("mul", 2),
    ca.OP_DIV: ("div", 2),
    ca.OP_POW: ("pow", 2),
    ca.OP_CONSTPOW: ("pow", 2),
    ca.OP_ATAN2: ("atan2", 2),
    ca.OP_NEG: ("neg", 1),
    ca.OP_SQ: ("sq", 1),
    ca.OP_TWICE: ("twice", 1),
    ca.OP_INV: ("inv", 1),
    ca.OP_SQRT: ("sqrt", 1),
    ca.OP_SIN: ("sin", 1),
    ca.OP_COS: ("cos", 1),
    ca.OP_TAN: ("tan", 1),
    ca.OP_ATAN: ("atan", 1),
    ca.OP_TANH: ("tanh", 1),
    ca.OP_EXP: ("exp", 1),
    ca.OP_LOG: ("log", 1),
    ca.OP_FABS: ("abs", 1),
}


def build_tape(
    name: str, args: list[tuple[str, ca.SX]], outputs: list[tuple[str, ca.SX]]
) -> dict[str, Any]:
    """One IR function: ``tape`` holds instructions, each output lists its nonzeros.

    Instructions are ``["input", ARG, INDEX]``, ``["const", VALUE]`` or ``[OP, A]`` /
    ``[OP, A, B]`` where A, B index earlier instructions. An output entry is
    ``[ROW, COL, REF]``; entries not listed are structural zeros.
    """
    exprs = ca.cse([ca.SX(e) for _, e in outputs])
    fn = ca.Function(name, [a for _, a in args], exprs)
    tape: list[list[Any]] = []
    work: dict[int, int] = {}
    consts: dict[float, int] = {}
    inputs: dict[tuple[int, int], int] = {}
    entries: list[list[list[int]]] = [[] for _ in outputs]
    zero_refs: set[int] = set()

    def emit(instr: list[Any]) -> int:
        tape.append(instr)
        return len(tape) - 1

    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        i, o = fn.instruction_input(k), fn.instruction_output(k)
        if op == ca.OP_INPUT:
            key = (i[0], i[1])
            if key not in inputs:
                inputs[key] = emit(["input", args[i[0]][0], i[1]])
            work[o[0]] = inputs[key]
        elif op == ca.OP_CONST:
            v = float(fn.instruction_constant(k))
            if v not in consts:
                consts[v] = emit(["const", v])
            work[o[0]] = consts[v]
            if v == 0.0:
                zero_refs.add(consts[v])
        elif op == ca.OP_OUTPUT:
            ref = work[i[0]]
            if ref in zero_refs:
                continue
            sp = fn.sparsity_out(o[0])
            rows, cols = sp.get_triplet()
            entries[o[0]].append([rows[o[1]], cols[o[1]], ref])
        elif op in OPS:
            opname, arity = OPS[op]
            work[o[0]] = emit([opname] + [work[j] for j in i[:arity]])
        else:
            raise ValueError(f"function {name}: CasADi operation {op} is not in the IR")
    return {
        "name": name,
        "arguments": [a for a, _ in args],
        "tape": tape,
        "outputs": [
            {"name": oname, "rows": e.shape[0], "cols": e.shape[1], "entries": entries[j]}
            for j, (oname, e) in enumerate(outputs)
        ],
    }


def operation_count(fn: dict[str, Any]) -> int:
    """Arithmetic and function operations of a tape (inputs and constants not counted)."""
    return sum(1 for ins in fn["tape"] if ins[0] not in ("input", "const"))
