"""Rolling without slip: rows of the constraints A(q) q̇ = 0 (17) derived from the contact.

A body declared with ``mdl.rolling_disc(body, radius, axle)`` is a disc whose axle is its
body-frame ``axle`` axis. With R(q) its orientation (the chain of rotations of (6)), r_c(q)
its centre and ω its angular velocity in {OXYZ}:

* the axle direction is a = R e_axle;
* the contact point is the lowest point of the rim, P = r_c + ρ d, where ρ is the radius and
  d = (−e_z + a_z a)/w, w = √(1 − a_z²), is the unit vector in the disc plane pointing down
  (w is simplified exactly with sympy; where it is |g(q)| for a smooth g the smooth branch
  g is taken, signed so that d points down at q = 0, so that the rows stay smooth through
  a lean past ±π/2);
* the material point of the disc at P moves with v_P = ṙ_c + ω × ρ d, and rolling without
  slip is v_P = 0.

The horizontal part of v_P = 0 gives two rows, taken along the disc's heading
f = (a × e_z)/w (rolling: the centre advances by ρ times the spin) and across it,
l = e_z × f (no side slip): [f·v_P; l·v_P] = A_disc(q) q̇. The vertical part e_z·v_P must
vanish by the geometry — it is the rate of the contact point's height, so it vanishes
exactly when the disc's centre sits at the height its radius and lean put it above a plane;
it is checked at random states. The rows of all discs are stacked and a maximal linearly
independent subset is kept (two discs on one rigid axle share their no-side-slip row).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from .lagrange import angular_velocity
from .model import AXES, Body, Model, ModelError, RollingDisc, chain_rotation

if TYPE_CHECKING:
    import sympy as sp  # type: ignore[import-untyped]

# sympy (and .symbolic, which imports it) is imported by the functions that use it, so that
# deriving a model without rolling discs does not pay for importing it.

CHECK_SAMPLES = 40
VERTICAL_TOLERANCE = 1e-9
RANK_TOLERANCE = 1e-9
SEED = 17


@dataclasses.dataclass(frozen=True)
class DiscRows:
    """The two rows of A of one rolling disc, and the vertical contact velocity."""

    disc: str
    rows: ca.SX  # 2×n: [f·v_P; l·v_P] = rows q̇
    labels: tuple[str, str]  # "rolling(<body>)", "no side slip(<body>)"
    vertical: ca.SX  # 1×n: e_z·v_P = vertical q̇, zero for a disc resting on a plane
    vertical_terms: ca.SX  # 1×n: the same with every term made positive (its size)
    readable: tuple[str, str]  # each row as "… = 0" in the model's names


def _cross(a: sp.Matrix, b: sp.Matrix) -> sp.Matrix:
    import sympy as sp

    return sp.Matrix(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def _smooth_root(expr: sp.Expr, at_zero: dict[sp.Symbol, float]) -> sp.Expr:
    """√expr, exactly; |g| is replaced by the smooth g, signed positive at ``at_zero``."""
    import sympy as sp

    root = sp.sqrt(sp.trigsimp(sp.expand(expr)))
    root = root.replace(sp.Abs, lambda inner: inner)
    value = float(root.subs(at_zero))
    return -root if value < 0 else root


def _defaults(model: Model) -> tuple[dict[str, float], np.ndarray]:
    d = np.array([p.default for p in model.parameters], dtype=float)
    return {p.name: float(p.default or 0.0) for p in model.parameters}, d


@dataclasses.dataclass(frozen=True)
class _DiscFrame:
    """A disc's axle, the unit vector d from its centre down to the contact, and its radius
    (sympy), with the symbol tables to convert back."""

    s_a: sp.Matrix
    w: sp.Expr
    down: sp.Matrix
    rho: sp.Expr
    syms: list[ca.SX]
    names: list[str]
    table: dict[str, ca.SX]


def _disc_frame(model: Model, disc: RollingDisc, a: ca.SX) -> _DiscFrame:
    import sympy as sp

    from .symbolic import to_sympy

    item = f"rolling_disc {disc.body}"
    quantities = model.coordinates + model.velocities + model.parameters
    syms = [x.symbol for x in quantities]
    names = [str(x.symbol) for x in quantities]
    table = dict(zip(names, syms))
    s_a = to_sympy(a, syms, names)
    rho = to_sympy(disc.radius, syms, names)[0, 0]
    defaults, _ = _defaults(model)
    at_zero = {sp.Symbol(c.name, real=True): 0.0 for c in model.coordinates}
    at_zero |= {sp.Symbol(n, real=True): v for n, v in defaults.items()}
    s_a = s_a.applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    a_z = s_a[2]
    w = _smooth_root(1 - a_z**2, at_zero)
    if abs(float(w.subs(at_zero))) < 1e-12:
        raise ModelError(
            model.name,
            item,
            f"the axle ({disc.axle}) is vertical at q = 0 (the disc lies flat), so it has no "
            "lowest point there",
        )
    e_z = sp.Matrix([0, 0, 1])
    down = _tidy((-e_z + a_z * s_a) / w)  # d, unit, in the disc plane
    return _DiscFrame(s_a, w, down, rho, syms, names, table)


def _tidy(m: sp.Matrix) -> sp.Matrix:
    import sympy as sp

    return m.applyfunc(lambda e: sp.cancel(sp.trigsimp(sp.cancel(e))))


def _axle(body: Body, disc: RollingDisc) -> ca.SX:
    e_axle = ca.SX.zeros(3, 1)
    e_axle[AXES.index(disc.axle)] = 1
    return chain_rotation(body.rotations) @ e_axle


def contact_point(model: Model, disc: RollingDisc) -> ca.SX:
    """The contact point P = r_c + ρ d of a rolling disc in {OXYZ} (3×1, in q and p)."""
    from .symbolic import from_sympy

    body = next(b for b in model.bodies if b.name == disc.body)
    fr = _disc_frame(model, disc, _axle(body, disc))
    offset = fr.down * fr.rho
    return body.position + ca.vertcat(*[from_sympy(offset[i], fr.table) for i in range(3)])


def contact_frame(model: Model, disc: RollingDisc) -> tuple[ca.SX, ca.SX, ca.SX]:
    """The contact point P, the heading f = (a × e_z)/w and the across direction
    l = e_z × f of a rolling disc in {OXYZ} (each 3×1, in q and p): the directions of its
    rolling and no-side-slip rows, and of its longitudinal and lateral contact forces."""
    import sympy as sp

    from .symbolic import from_sympy

    body = next(b for b in model.bodies if b.name == disc.body)
    fr = _disc_frame(model, disc, _axle(body, disc))
    e_z = sp.Matrix([0, 0, 1])
    heading = _tidy(_cross(fr.s_a, e_z) / fr.w)
    across = _tidy(_cross(e_z, heading))

    def back(v: sp.Matrix) -> ca.SX:
        return ca.vertcat(*[from_sympy(v[i], fr.table) for i in range(3)])

    return contact_point(model, disc), back(heading), back(across)


def disc_rows(model: Model, disc: RollingDisc) -> DiscRows:
    """Derives the two constraint rows of one rolling disc (see the module docstring)."""
    import sympy as sp

    from .symbolic import from_sympy, simplify_entry, to_sympy

    body = next(b for b in model.bodies if b.name == disc.body)
    q, qd = model.q(), model.q_dot()
    rot = chain_rotation(body.rotations)
    a = _axle(body, disc)
    omega = rot @ angular_velocity(body, q, qd)  # ω in {OXYZ}
    c_dot = ca.jtimes(body.position, q, qd)
    fr = _disc_frame(model, disc, a)
    s_a, down, rho, table = fr.s_a, fr.down, fr.rho, fr.table
    s_w, s_c = (to_sympy(x, fr.syms, fr.names) for x in (omega, c_dot))
    e_z = sp.Matrix([0, 0, 1])
    heading = _tidy(_cross(s_a, e_z) / fr.w)  # f
    across = _tidy(_cross(e_z, heading))  # l
    v_p = s_c + _cross(s_w, rho * down)
    qd_syms = [sp.Symbol(v.name, real=True) for v in model.velocities]

    def coefficients(expr: sp.Expr) -> sp.Matrix:
        e = sp.expand(expr)
        return sp.Matrix([[simplify_entry(e.coeff(v)) for v in qd_syms]])

    fwd = coefficients(heading.dot(v_p))
    lat = coefficients(across.dot(v_p))
    vert = sp.Matrix([[sp.expand(v_p[2]).coeff(v) for v in qd_syms]])
    terms = vert.applyfunc(
        lambda e: sum((abs(t) for t in sp.Add.make_args(sp.expand(e))), sp.Integer(0))
    )

    def back(m: sp.Matrix) -> ca.SX:
        out = ca.SX(m.shape[0], m.shape[1])
        for j in range(m.shape[1]):
            if m[0, j] != 0:
                out[0, j] = from_sympy(m[0, j], table)
        return out

    def readable(row: sp.Matrix) -> str:
        return f"{sp.sstr(sp.expand(sum(c * v for c, v in zip(row, qd_syms))))} = 0"

    return DiscRows(
        disc.body,
        ca.vertcat(back(fwd), back(lat)),
        (f"rolling({disc.body})", f"no side slip({disc.body})"),
        back(vert),
        back(terms),
        (readable(fwd), readable(lat)),
    )


def _random_points(model: Model, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    _, d = _defaults(model)
    n = len(model.coordinates)
    return [
        (rng.uniform(-np.pi, np.pi, n), d * rng.uniform(0.3, 3.0, d.shape))
        for _ in range(CHECK_SAMPLES)
    ]


def _unit_rows(a: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(a, axis=1, keepdims=True)
    return a / np.where(norms > 0, norms, 1.0)


def _rank(a: np.ndarray) -> int:
    if a.shape[0] == 0:
        return 0
    s = np.linalg.svd(_unit_rows(a), compute_uv=False)
    return int(np.sum(s > RANK_TOLERANCE * max(1.0, float(s[0]))))


def check_vertical(model: Model, rows: DiscRows, rng: np.random.Generator) -> None:
    """e_z·v_P = 0 at random states: the disc rests on a plane (a ModelError otherwise)."""
    q, qd, p = model.q(), model.q_dot(), model.p()
    fn = ca.Function(
        "vertical", [q, qd, p], [rows.vertical @ qd, rows.vertical_terms @ ca.fabs(qd)]
    )
    for qv, pv in _random_points(model, rng):
        qdv = rng.uniform(-2.0, 2.0, qv.shape)
        vz, size = (float(x) for x in fn(qv, qdv, pv))
        if not np.isfinite(vz) or abs(vz) > VERTICAL_TOLERANCE * max(size, 1e-300):
            raise ModelError(
                model.name,
                f"rolling_disc {rows.disc}",
                f"the contact point's vertical velocity is not zero ({vz:.3g} m/s at "
                f"q = {np.round(qv, 4).tolist()}, q̇ = {np.round(qdv, 4).tolist()}): the disc's "
                "centre is not at the height its radius and lean put it above a plane",
            )


def rolling_rows(model: Model) -> tuple[ca.SX, list[str], list[str]]:
    """The independent rows of A from every rolling disc, their labels and readable forms."""
    rng = np.random.default_rng(SEED)
    derived = [disc_rows(model, d) for d in model.rolling_discs]
    for rows in derived:
        check_vertical(model, rows, rng)
    stacked = ca.vertcat(*[r.rows for r in derived])
    labels = [lab for r in derived for lab in r.labels]
    texts = [t for r in derived for t in r.readable]
    q, p = model.q(), model.p()
    fn = ca.Function("rows", [q, p], [stacked])
    values = [np.array(fn(qv, pv)) for qv, pv in _random_points(model, rng)]
    keep: list[int] = []
    for i in range(stacked.shape[0]):
        gains = sum(_rank(v[[*keep, i]]) > _rank(v[keep]) for v in values)
        if 2 * gains > len(values):
            keep.append(i)
    return stacked[keep, :], [labels[i] for i in keep], [texts[i] for i in keep]


def _in_span(values: list[tuple[np.ndarray, np.ndarray]], row: int, of_typed: bool) -> bool:
    """Whether row ``row`` of one matrix lies in the row space of the other, at every sample."""
    for typed, rolling in values:
        base, extra = (rolling, typed) if not of_typed else (typed, rolling)
        if _rank(np.vstack([base, extra[row : row + 1]])) > _rank(base):
            return False
    return True


def compare(model: Model, typed: ca.SX, rolling: ca.SX, labels: list[str], texts: list[str]) -> str:
    """A note comparing a typed A with the rows of rolling without slip (row spaces)."""
    rng = np.random.default_rng(SEED + 1)
    q, p = model.q(), model.p()
    fn = ca.Function("cmp", [q, p], [typed, rolling])
    values = [
        (np.array(t), np.array(r)) for t, r in (fn(qv, pv) for qv, pv in _random_points(model, rng))
    ]
    discs = ", ".join(d.body for d in model.rolling_discs)
    typed_out = [i for i in range(typed.shape[0]) if not _in_span(values, i, of_typed=False)]
    rolling_out = [i for i in range(rolling.shape[0]) if not _in_span(values, i, of_typed=True)]
    if not typed_out and not rolling_out:
        return (
            f"constraints A (typed, used) equal rolling without slip of {discs} "
            "(same row space at random states)"
        )
    parts = [f"constraints A (typed, used) differ from rolling without slip of {discs}:"]
    if typed_out:
        rows = ", ".join(str(i + 1) for i in typed_out)
        parts.append(f"typed row(s) {rows} are not implied by rolling;")
    if rolling_out:
        parts.append(
            "rolling requires "
            + "; ".join(f"{labels[i]}: {texts[i]}" for i in rolling_out)
            + ", which the typed A does not imply"
        )
    return " ".join(parts)


def with_rolling_constraints(model: Model) -> Model:
    """The model to derive: A from the rolling discs, or the typed A compared with them."""
    if not model.rolling_discs:
        return model
    rows, labels, texts = rolling_rows(model)
    if model.constraint_matrix is not None:
        note = compare(model, model.constraint_matrix, rows, labels, texts)
        mismatch = None if note.startswith("constraints A (typed, used) equal") else note
        return dataclasses.replace(model, notes=[*model.notes, note], rolling_mismatch=mismatch)
    discs = ", ".join(d.body for d in model.rolling_discs)
    note = f"constraints A: derived from rolling without slip of {discs}: " + "; ".join(
        f"{lab}: {t}" for lab, t in zip(labels, texts)
    )
    return dataclasses.replace(model, constraint_matrix=rows, notes=[*model.notes, note])
