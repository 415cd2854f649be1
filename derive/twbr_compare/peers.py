"""The peer code generators of ``cargo xtask bench-peers``: C for flexible_twbr as a user of
another tool would generate it.

``python -m twbr_compare.peers --out DIR`` (with ``PYTHONPATH=derive``) writes into DIR:

* ``peers_casadi_m_f_se.c``, ``peers_casadi_sd.c``: CasADi's own C code generation
  (``casadi.Function(...).generate()`` with default options, ``casadi_real`` double) of the
  pipeline's derived m, f, SE and Sᵀ *before* its sympy shortening (the expressions
  ``routh.reduce`` returns, which ``pipeline.derive(..., shorten=False)`` keeps). The state
  derivative is one CasADi function: q̇ = Sᵀ q̇r and q̈r = ``ca.solve(m, f + SE u)``,
  CasADi's symbolic linear solve of an SX matrix inside the graph (a permutation to
  block-triangular form, then QR without pivoting);
* ``peers_casadi_cse_m_f_se.c``, ``peers_casadi_cse_sd.c``: the same with the Function
  option ``cse`` on (CasADi's common-subexpression elimination of the graph);
* ``peers_sympy.c``: ``sympy.cse`` + ``sympy.printing.c.ccode`` (the way PyDy users generate
  C) of the independent Kane derivation (``twbr_compare.kane_reference``, KanesMethod)
  reduced to the independent speeds symbolically, unsimplified: m, f, SE; and the state
  derivative, m, f + SE u and Sᵀ q̇r from one ``cse``, then an unrolled dense Cholesky
  (every entry of m, no use of its zeros) and the two triangular solves, in C;
* ``peers.json``: what was generated (functions, argument layouts, parameter order).

Every function takes q, q̇r, (u,) p as arrays, p in the order of the IR's parameters;
matrices are written column-major (CasADi's layout). Nothing here is on the regen path, and
only ``cargo xtask bench-peers`` runs it.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import casadi as ca
import sympy as sp  # type: ignore[import-untyped]
from sympy.printing.c import C99CodePrinter  # type: ignore[import-untyped]

from twbr_compare.kane_reference import FLEXIBLE, kane_model

ROOT = Path(__file__).resolve().parents[2]
MODEL = "flexible_twbr"
MODEL_FILE = ROOT / "derive" / "models" / "flexible_twbr.py"
IR_FILE = ROOT / "crates" / "twbr-model" / "ir" / f"{MODEL}.json"

CASADI_SOLVE = (
    "ca.solve(m, f + SE u) on SX: CasADi's symbolic solve in the graph "
    "(block-triangular permutation, then QR without pivoting)"
)
SYMPY_SOLVE = "an unrolled dense Cholesky of every entry of m in C, then two triangular solves"


@dataclass(frozen=True)
class Unshortened:
    """The pipeline's m, f, SE, Sᵀ of a model before the shortening, and its symbols."""

    q: ca.SX
    qr: ca.SX
    u: ca.SX
    p: ca.SX
    parameters: list[str]
    m: ca.SX
    f: ca.SX
    se: ca.SX
    s_t: ca.SX


def unshortened() -> Unshortened:
    """flexible_twbr through the pipeline's first steps (validate, A, Lagrange, Routh): the
    expressions ``pipeline.derive(..., shorten=False)`` puts in the IR."""
    from twbr_derive.lagrange import lagrange
    from twbr_derive.loader import load_file
    from twbr_derive.pipeline import constrained
    from twbr_derive.routh import reduce

    (ms,) = [s for s in load_file(MODEL_FILE, ROOT) if s.model.name == MODEL]
    model = constrained(ms.model)
    red = reduce(model, lagrange(model))
    return Unshortened(
        model.q(),
        model.qr_dot(),
        model.u(),
        model.p(),
        [x.name for x in model.parameters],
        red.mass_matrix,
        red.forces,
        red.input_matrix,
        red.velocity_map,
    )


def casadi_sources(d: Unshortened, out: Path, cse: bool) -> dict[str, str]:
    """CasADi's C of m, f, SE and of the state derivative; returns function → file."""
    opts: dict[str, Any] = {"cse": True} if cse else {}
    tag = "peers_casadi_cse" if cse else "peers_casadi"
    m_f_se = ca.Function(
        f"{tag}_m_f_se",
        [d.q, d.qr, d.p],
        [ca.densify(d.m), ca.densify(d.f), ca.densify(d.se)],
        ["q", "qr_dot", "p"],
        ["m", "f", "se"],
        opts,
    )
    qr_ddot = ca.solve(d.m, d.f + ca.mtimes(d.se, d.u))
    sd = ca.Function(
        f"{tag}_sd",
        [d.q, d.qr, d.u, d.p],
        [ca.densify(ca.mtimes(d.s_t, d.qr)), ca.densify(qr_ddot)],
        ["q", "qr_dot", "u", "p"],
        ["q_dot", "qr_ddot"],
        opts,
    )
    files = {}
    for fn in (m_f_se, sd):
        # Function.generate(name) is CodeGenerator(name).add(fn).generate(): the same C,
        # written into ``out`` instead of the working directory.
        cg = ca.CodeGenerator(f"{fn.name()}.c")
        cg.add(fn)
        cg.generate(f"{out}/")
        files[fn.name()] = f"{fn.name()}.c"
    return files


@dataclass(frozen=True)
class KaneReduced:
    """Kane's equations of flexible_twbr reduced to the independent speeds (sympy)."""

    coordinates: list[sp.Symbol]
    speeds: list[sp.Symbol]  # the independent speeds (q̇r)
    inputs: list[sp.Symbol]
    parameters: list[sp.Symbol]  # in the IR's order
    m: sp.Matrix
    f: sp.Matrix
    se: sp.Matrix
    rhs: sp.Matrix  # f + SE u, as Kane's forcing gives it
    s_t: sp.Matrix


def kane_reduced(ir_parameters: list[str]) -> KaneReduced:
    """The dependent speeds and their rates eliminated symbolically with Kane's constraint
    rows (as ``KaneNumeric.reduced`` does numerically), nothing simplified."""
    km = kane_model(FLEXIBLE)
    k = km.n_ind
    full = km.mass_matrix
    dyn, nh = full[:k, :], full[k:, :]
    nh_dep = nh[:, k:]
    ars = -nh_dep.LUsolve(nh[:, :k])  # u_dep = Ars u_ind
    u_ind = sp.Matrix(km.speeds[:k])
    forcing = km.forcing.xreplace(dict(zip(km.speeds[k:], list(ars * u_ind))))
    c = nh_dep.LUsolve(forcing[k:, :])  # u̇_dep = Ars u̇_ind + c
    rhs = forcing[:k, :] - dyn[:, k:] * c
    tau = sp.Matrix(km.inputs)
    by_name = {str(s): s for s in km.parameters}
    if sorted(by_name) != sorted(ir_parameters):
        raise RuntimeError(f"Kane's parameters {sorted(by_name)} are not the IR's")
    jac = km.qdot_jacobian
    return KaneReduced(
        km.coordinates,
        km.speeds[:k],
        km.inputs,
        [by_name[n] for n in ir_parameters],
        dyn[:, :k] + dyn[:, k:] * ars,
        rhs.xreplace({t: 0 for t in km.inputs}),
        rhs.jacobian(tau),
        rhs,
        (jac[:, :k] + jac[:, k:] * ars) * u_ind,
    )


def _unpack(kr: KaneReduced, with_u: bool) -> list[str]:
    """C lines naming the entries of the argument arrays as sympy's symbols."""
    lines = [f"  const double {s} = q[{i}];" for i, s in enumerate(kr.coordinates)]
    lines += [f"  const double {s} = qr_dot[{i}];" for i, s in enumerate(kr.speeds)]
    if with_u:
        lines += [f"  const double {s} = u[{i}];" for i, s in enumerate(kr.inputs)]
    lines += [f"  const double {s} = p[{i}];" for i, s in enumerate(kr.parameters)]
    return lines


def _cse_lines(exprs: list[Any], targets: list[str]) -> list[str]:
    """``sympy.cse`` of the expressions, each subexpression and target by ``ccode``."""
    printer = C99CodePrinter()
    replacements, reduced = sp.cse(exprs)
    lines = [f"  const double {s} = {printer.doprint(e)};" for s, e in replacements]
    lines += [f"  {t} = {printer.doprint(e)};" for t, e in zip(targets, reduced)]
    return lines


def _column_major(name: str, rows: int, cols: int) -> list[str]:
    return [f"{name}[{j * rows + i}]" for j in range(cols) for i in range(rows)]


def _dense_cholesky(n: int) -> list[str]:
    """Unrolled m = L Lᵀ over every entry (m column-major in ``m``), then L w = b, Lᵀ x = w
    (``b`` in ``qr_ddot``); returns 1 when m is not positive definite."""
    lines = []
    for j in range(n):
        acc = " - ".join([f"m[{j * n + j}]"] + [f"l{j}_{k} * l{j}_{k}" for k in range(j)])
        lines.append(f"  const double d{j} = {acc};")
        lines.append(f"  if (!(d{j} > 0.0)) return 1;")
        lines.append(f"  const double l{j}_{j} = sqrt(d{j});")
        for i in range(j + 1, n):
            acc = " - ".join([f"m[{j * n + i}]"] + [f"l{i}_{k} * l{j}_{k}" for k in range(j)])
            lines.append(f"  const double l{i}_{j} = ({acc}) / l{j}_{j};")
    for i in range(n):
        acc = " - ".join([f"qr_ddot[{i}]"] + [f"l{i}_{k} * w{k}" for k in range(i)])
        lines.append(f"  const double w{i} = ({acc}) / l{i}_{i};")
    for i in reversed(range(n)):
        acc = " - ".join([f"w{i}"] + [f"l{k}_{i} * qr_ddot[{k}]" for k in range(i + 1, n)])
        lines.append(f"  qr_ddot[{i}] = ({acc}) / l{i}_{i};")
    lines.append("  return 0;")
    return lines


def sympy_source(kr: KaneReduced) -> str:
    """peers_sympy.c: ``peers_sympy_m_f_se`` and ``peers_sympy_sd``."""
    k, nq, nu = len(kr.speeds), len(kr.coordinates), len(kr.inputs)
    out = [
        "/* sympy.cse + sympy.printing.c.ccode of the independent Kane derivation of",
        f" * {MODEL} (twbr_compare.kane_reference), sympy {sp.__version__}; written by",
        " * `python -m twbr_compare.peers`. Matrices column-major; p in the IR's order. */",
        "#include <math.h>",
        "",
        "void peers_sympy_m_f_se(const double *q, const double *qr_dot, const double *p,",
        "                        double *m, double *f, double *se) {",
        *_unpack(kr, with_u=False),
        *_cse_lines(
            list(kr.m.T) + list(kr.f) + list(kr.se.T),
            _column_major("m", k, k) + _column_major("f", k, 1) + _column_major("se", k, nu),
        ),
        "}",
        "",
        "/* q̇ = Sᵀ q̇r and q̈r = m⁻¹ (f + SE u); returns 1 when m is not positive definite. */",
        "int peers_sympy_sd(const double *q, const double *qr_dot, const double *u,",
        "                   const double *p, double *q_dot, double *qr_ddot) {",
        f"  double m[{k * k}];",
        *_unpack(kr, with_u=True),
        *_cse_lines(
            list(kr.m.T) + list(kr.rhs) + list(kr.s_t),
            _column_major("m", k, k)
            + _column_major("qr_ddot", k, 1)
            + _column_major("q_dot", nq, 1),
        ),
        *_dense_cholesky(k),
        "}",
        "",
    ]
    return "\n".join(out)


def generate(out: Path) -> dict[str, Any]:
    """Writes the peers' C and returns the manifest."""
    ir_parameters = [
        x["name"] for x in json.loads(IR_FILE.read_text(encoding="utf-8"))["parameters"]
    ]
    d = unshortened()
    if d.parameters != ir_parameters:
        raise RuntimeError(f"the pipeline's parameters {d.parameters} are not the IR's")
    files = casadi_sources(d, out, cse=False) | casadi_sources(d, out, cse=True)
    (out / "peers_sympy.c").write_text(sympy_source(kane_reduced(ir_parameters)), encoding="utf-8")
    files |= {"peers_sympy_m_f_se": "peers_sympy.c", "peers_sympy_sd": "peers_sympy.c"}
    return {
        "model": MODEL,
        "parameters": ir_parameters,
        "casadi": metadata.version("casadi"),
        "sympy": sp.__version__,
        "casadi_solve": CASADI_SOLVE,
        "sympy_solve": SYMPY_SOLVE,
        "files": files,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twbr_compare.peers", description=__doc__)
    ap.add_argument("--out", type=Path, required=True, help="folder for the C files")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    manifest = generate(args.out.resolve())
    (args.out / "peers.json").write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
    print(f"twbr_compare.peers: wrote {len(set(manifest['files'].values()))} C files to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
