"""One model through the whole derivation: declaration → checks → A from rolling discs →
M, V, S, m, f, SE → simplified outputs → self-checks → IR."""

from __future__ import annotations

import dataclasses
import hashlib
import time
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import metadata
from typing import Any

import casadi as ca
import numpy as np

from . import __version__
from .angle_model import angle_model
from .angles import model_angles
from .articulated import forward_dynamics
from .bodies import bodies_ir, body_poses_tape
from .cache import IR_VERSION, package_sha256
from .checks import CheckReport, random_parameters, random_state, self_check
from .contact import with_rolling_constraints
from .contact_forces import contact_ir
from .jacobians import Jacobians, jacobian_tapes, jacobians, shortened
from .lagrange import lagrange
from .model import DERIVED_FUNCTIONS, Model, ModelError, Quantity
from .routh import Reduced, check_constraints_numerically, reduce
from .shorten import shorten_matrix
from .tape import build_tape, operation_count
from .texprint import Printer
from .trigpoly import Poly, Ring, from_casadi
from .validate import check_quasi_velocity_count, validate

SEED = 20261213


@dataclass(frozen=True)
class Derived:
    """The IR document of a model and what the derivation measured."""

    ir: dict[str, Any]
    seconds: float
    checks: CheckReport
    operations: dict[str, int]


def _symbols(model: Model) -> tuple[list[ca.SX], list[str], list[str]]:
    """Free symbols of the outputs: q, q̇r, u, p, with their names and LaTeX."""
    qs: list[Quantity] = (
        model.coordinates + model.quasi_velocities + model.inputs + model.parameters
    )
    return [x.symbol for x in qs], [str(x.symbol) for x in qs], [x.latex for x in qs]


def _declared(model: Model) -> ca.Function:
    """The model's declared expressions (bodies' centroids and rotation angles, potentials,
    dissipation, constraints, quasi-velocities, input map), of (q, q̇, u, p): every sine and
    cosine the derivation takes is of an angle these take it of."""
    exprs: list[ca.SX] = []
    for b in model.bodies:
        exprs.append(b.position)
        exprs += [ca.sin(angle) for _, angle in b.rotations]
    exprs += [e for _, e in model.potentials] + model.quasi_velocity_definitions
    if model.dissipation_function is not None:
        exprs.append(model.dissipation_function)
    if model.constraint_matrix is not None:
        exprs.append(ca.vec(model.constraint_matrix))
    exprs.append(ca.vec(model.e()))
    args = ca.vertcat(model.q(), model.q_dot(), model.u(), model.p())
    return ca.Function("declared", [args], [ca.vertcat(*[ca.vec(ca.SX(e)) for e in exprs])])


def _ring(model: Model) -> Ring:
    """The polynomial ring of a model's entries: q, q̇r, u are state, p parameters; its
    angles are those the model takes sines and cosines of (angles.py)."""
    n, k, m_in, _ = model.sizes()
    basis = model_angles(_declared(model), n)
    return Ring(len(_symbols(model)[0]), n, n + k + m_in, basis)


def _simplified(
    model: Model, ring: Ring, name: str, expr: ca.SX, rng: np.random.Generator, shorten: bool
) -> tuple[ca.SX, list[Poly]]:
    """Shortened form of a derived matrix, checked equal to CasADi's at random points.

    The entries are expanded into polynomials in sin/cos of the coordinates (returned,
    column-major, for printing) and rebuilt in a short factored form (see shorten.py);
    with ``shorten`` false, CasADi's own expression is kept (and checked all the same).
    """
    syms, _, _ = _symbols(model)
    args = ca.vertcat(*syms) if syms else ca.SX(0, 1)
    original = ca.Function("original", [args], [ca.densify(ca.SX(expr))])
    short = from_casadi(ring, original)[0]
    rebuilt = shorten_matrix(ring, syms, short, expr.shape) if shorten else ca.SX(expr)
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    fn = ca.Function("cmp", [q, qr, u, p], [expr, rebuilt])
    for _ in range(50):
        qv, qrv = random_state(model, rng)
        a, b = (
            np.array(x)
            for x in fn(qv, qrv, rng.uniform(-5, 5, u.shape[0]), random_parameters(model, rng))
        )
        err = np.abs(a - b) / (1.0 + np.abs(a))
        if err.size and err.max() > 1e-9:
            i, j = (int(v) for v in np.unravel_index(np.argmax(err), err.shape))
            raise RuntimeError(
                f"{model.name}: simplified {name}[{i},{j}] differs from the derivation"
            )
    return rebuilt, short


def _quantities(qs: list[Quantity], with_default: bool = False) -> list[dict[str, Any]]:
    out = []
    for x in qs:
        d: dict[str, Any] = {"name": x.name, "unit": x.unit, "meaning": x.meaning, "latex": x.latex}
        if with_default:
            d["default"] = x.default
            d["positive"] = x.positive
        out.append(d)
    return out


def sum_polys(ring: Ring, polys: list[Poly]) -> Poly:
    """Σ polys."""
    acc: Poly = {}
    for p in polys:
        acc = ring.add(acc, p)
    return acc


def entry_names(k: int, m: int) -> dict[str, tuple[str, int, int]]:
    """Audit names of the entries: m11… (upper triangle), f1…, se1… (rows of SE·u)."""
    sep = "_" if k > 9 else ""
    names: dict[str, tuple[str, int, int]] = {}
    for i in range(k):
        for j in range(i, k):
            names[f"m{i + 1}{sep}{j + 1}"] = ("m", i, j)
    for i in range(k):
        names[f"f{i + 1}"] = ("f", i, 0)
    for i in range(k):
        names[f"se{i + 1}"] = ("se", i, 0)
    return names


def constrained(model: Model) -> Model:
    """The first steps: the declaration checked (it is not changed), then the model with A
    (17) built from its rolling discs (or a typed A compared with them, a note), then
    k = n − r checked."""
    validate(model)
    model = with_rolling_constraints(model)
    check_quasi_velocity_count(model)
    return model


def equations(model: Model) -> dict[str, str]:
    """The IR's ``model.equations``: the numbers the model file gives, in the IR's order of
    functions (empty when it gives none)."""
    return {f: model.equation_numbers[f] for f in DERIVED_FUNCTIONS if f in model.equation_numbers}


def _reduced_items(red: Reduced) -> list[tuple[str, ca.SX]]:
    """The derived matrices by their names in the derivation."""
    return [
        ("s_t", red.velocity_map),
        ("m", red.mass_matrix),
        ("f", red.forces),
        ("se", red.input_matrix),
        ("kinetic", red.kinetic),
        ("potential", red.potential),
        ("dissipation", red.dissipated_power),
    ]


def _check_equal(model: Model, red: Reduced, final: Reduced, rng: np.random.Generator) -> None:
    """The equations mapped back from the model in its angles' coordinates equal the model's
    own (CasADi's derivation in q, q̇r) at random points, to 1e-9 relative."""
    q, qr, u, p = model.q(), model.qr_dot(), model.u(), model.p()
    pairs = list(zip(_reduced_items(red), _reduced_items(final), strict=True))
    fn = ca.Function("angles_cmp", [q, qr, u, p], [e for (_, a), (_, b) in pairs for e in (a, b)])
    for _ in range(20):
        qv, qrv = random_state(model, rng)
        out = fn(qv, qrv, rng.uniform(-5, 5, u.shape[0]), random_parameters(model, rng))
        for i, ((name, _), _) in enumerate(pairs):
            a, b = np.array(out[2 * i]), np.array(out[2 * i + 1])
            err = np.abs(a - b) / (1.0 + np.abs(a))
            if err.size and not err.max() <= 1e-9:
                r, c = (int(v) for v in np.unravel_index(np.argmax(err), err.shape))
                raise RuntimeError(
                    f"{model.name}: {name}[{r},{c}] derived in the angles' coordinates "
                    "differs from the derivation in the model's own"
                )


def _latex(model: Model, ring: Ring, short: dict[str, list[Poly]]) -> dict[str, str]:
    """The IR's LaTeX of every entry (m upper triangle, f, rows of SE·u), from its polynomial."""
    _, _, latex_names = _symbols(model)
    printer = Printer(ring, latex_names)
    n, k, m_in, _ = model.sizes()
    u_vars = ring.symbol_var[n + k : n + k + m_in]
    se_u = [  # rows of SE·u, as the paper prints (30)
        sum_polys(
            ring, [ring.mul(short["se"][j * k + i], ring.var(u_vars[j])) for j in range(m_in)]
        )
        for i in range(k)
    ]
    latex: dict[str, str] = {}
    for entry, (kind, i, j) in entry_names(k, m_in).items():
        if kind == "m":
            e = short["m"][j * k + i]
        elif kind == "f":
            e = short["f"][i]
        else:
            e = se_u[i]
        latex[entry] = printer.entry(e)
    return latex


def derive(
    model: Model,
    source: str,
    source_bytes: bytes,
    siblings: Sequence[str] | None = None,
    *,
    shorten: bool = True,
) -> Derived:
    """Derives one model and builds its IR document.

    ``siblings`` names every model its source file builds (default: this one), recorded
    for the freshness check. ``shorten=False`` keeps CasADi's own expressions in the tapes
    (to measure what shortening gains); the regen always shortens.
    """
    t0 = time.perf_counter()
    rng = np.random.default_rng(SEED)
    model = constrained(model)  # validate, then A from the rolling discs, then k = n − r
    lg = lagrange(model)
    red = reduce(model, lg)
    check_constraints_numerically(model, red.velocity_map, rng)

    ring = _ring(model)
    change = None if ring.basis.is_identity else angle_model(model, ring.basis)
    short: dict[str, list[Poly]] = {}
    simple: dict[str, ca.SX] = {}
    # A model whose angles are sums of coordinates (relative angles) is derived in the
    # coordinates of its angles and mapped back (angle_model.py); its own equations, as
    # CasADi derived them above, are the reference the result is checked against.
    target, target_ring = (model, ring) if change is None else (change.model, _ring(change.model))
    target_red = red if change is None else reduce(change.model, lagrange(change.model))
    for name, expr in _reduced_items(target_red):
        simple[name], short[name] = _simplified(target, target_ring, name, expr, rng, shorten)
    final = Reduced(
        simple["s_t"],
        simple["m"],
        simple["f"],
        simple["se"],
        simple["kinetic"],
        simple["potential"],
        simple["dissipation"],
    )

    # ∂r/∂q and ∂r/∂q̇r by AD, shortened like m and f where that is shorter (jacobians.py);
    # in the angles' coordinates for a model derived there, then mapped back.
    def short_jacobians(m: Model, of: Ring) -> Jacobians:
        given = jacobians(m, final)
        # Its own random points, so that the self-checks' samples (and the states their
        # messages name) do not depend on whether the Jacobian was shortened.
        own = np.random.default_rng(SEED + 1)
        return shortened(m, final, of.basis, given, own) if shorten else given

    if change is None:
        given_jacobians = short_jacobians(model, ring)
    else:
        given_jacobians = change.jacobians_to_original(short_jacobians(change.model, target_ring))
        # U and the dissipated power have few terms in the model's own coordinates, and
        # there a spring on a relative angle is k/2 q², not k/2 (φ₂ − φ₁)², whose expanded
        # gradient loses digits of the angles' size: those two are shortened as written.
        own = {
            name: _simplified(model, ring, name, expr, rng, shorten)[0]
            for name, expr in (("potential", red.potential), ("dissipation", red.dissipated_power))
        }
        final = dataclasses.replace(
            change.to_original(final),
            potential=own["potential"],
            dissipated_power=own["dissipation"],
        )
        _check_equal(model, red, final, rng)
    checks = self_check(model, final, rng)
    recursion = forward_dynamics(
        model, lg, final, lambda name, e: _simplified(model, ring, name, e, rng, shorten)[0], rng
    )

    q, qr, p = model.q(), model.qr_dot(), model.p()
    functions = [
        build_tape("mass_matrix", [("q", q), ("p", p)], [("m", final.mass_matrix)]),
        build_tape("forces", [("q", q), ("qr_dot", qr), ("p", p)], [("f", final.forces)]),
        build_tape("input_matrix", [("q", q), ("p", p)], [("se", final.input_matrix)]),
        build_tape("velocity_map", [("q", q), ("p", p)], [("s_t", final.velocity_map)]),
        build_tape(
            "energy",
            [("q", q), ("qr_dot", qr), ("p", p)],
            [
                ("kinetic", final.kinetic),
                ("potential", final.potential),
                ("dissipation", final.dissipated_power),
            ],
        ),
        *jacobian_tapes(model, final, given_jacobians),
        body_poses_tape(model),
    ]
    if recursion is not None:
        functions.append(
            build_tape(
                "forward_dynamics",
                [("q", q), ("qr_dot", qr), ("u", model.u()), ("p", p)],
                [("qr_ddot", recursion.qr_ddot), ("pivots", recursion.pivots)],
            )
        )
    contact, contact_functions = contact_ir(model, final, rng)
    functions += contact_functions
    latex = _latex(model, ring, short) if change is None else {}
    n, k, m_in, n_p = model.sizes()
    ir: dict[str, Any] = {
        "ir_version": IR_VERSION,
        "model": {
            "name": model.name,
            "title": model.title,
            "description": model.description,
            "source": source,
            "source_sha256": hashlib.sha256(source_bytes).hexdigest(),
            "equations": equations(model),
            **({"cargo_feature": model.feature} if model.feature is not None else {}),
        },
        "generator": {
            "twbr_derive": __version__,
            "casadi": metadata.version("casadi"),
            "derive_sha256": package_sha256(),
            "models_from_source": list(siblings) if siblings is not None else [model.name],
            "ir_sha256": "0" * 64,  # set by cache.seal when the IR text is written
        },
        "sizes": {"q": n, "qr_dot": k, "u": m_in, "p": n_p},
        "coordinates": _quantities(model.coordinates),
        "quasi_velocities": _quantities(model.quasi_velocities),
        "inputs": _quantities(model.inputs),
        "parameters": _quantities(model.parameters, with_default=True),
        "notes": list(model.notes),
        "functions": functions,
        "bodies": bodies_ir(model),
        **({"contact": contact} if contact is not None else {}),
        "latex": latex,
    }
    ops = {fn["name"]: operation_count(fn) for fn in functions}
    return Derived(ir, time.perf_counter() - t0, checks, ops)


__all__ = ["IR_VERSION", "Derived", "ModelError", "constrained", "derive", "entry_names"]
