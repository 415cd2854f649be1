"""The angles of a model: which combinations of coordinates its sines and cosines are of.

The shortening's ring (:mod:`.trigpoly`) is polynomial in sin φ_b and cos φ_b of a basis
φ = B q of the coordinates' angles, with B an integer matrix of determinant ±1 (a
unimodular change of coordinates), modulo sin² φ_b + cos² φ_b = 1. Because B is
unimodular, every integer combination v·q of coordinates is an integer combination w·φ of
the basis (w = v B⁻¹), so sin and cos of it expand by the addition theorems into that ring,
and the normal form stays canonical: equal entries get equal forms, and cancellations are
exact, in any basis.

The basis decides what is short. With B = I (every angle a coordinate, the identity), a
chain written in relative angles, where rod i's absolute angle is q₁ + … + q_i, expands
cos(q₁ + … + q_k) into 2^(k−1) products. So B is chosen from the angles the model takes
sines and cosines of (:func:`scan`): each of them becomes a basis row when it can, and
then sin(q₁ + … + q_k) is one ring variable, and the ring is that of the same chain
written in absolute angles. A model whose angles are all single coordinates keeps B = I,
so its ring (and its IR) is the one it had before angles were chosen.

Choice (:func:`choose_basis`): the angles, made primitive (gcd 1, first nonzero
coefficient positive, since sin(−φ) = −sin φ and sin 2φ expands from φ), are taken single
coordinates first, then by their first appearance in the model, each kept when it extends
the rows kept so far to a unimodular basis (the part of it outside the kept rows has gcd
1); the remaining rows are the coordinates themselves where possible.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from math import gcd

import casadi as ca

Angle = tuple[int, ...]  # integer coefficients over the n coordinates


@dataclass(frozen=True)
class AngleBasis:
    """φ = B q: ``rows`` is B (n rows of n integers, det ±1), ``inverse`` is B⁻¹."""

    rows: tuple[Angle, ...]
    inverse: tuple[Angle, ...]

    @staticmethod
    def identity(n: int) -> AngleBasis:
        unit = tuple(tuple(int(i == j) for j in range(n)) for i in range(n))
        return AngleBasis(unit, unit)

    @property
    def is_identity(self) -> bool:
        return all(sum(map(abs, r)) == 1 and r[i] == 1 for i, r in enumerate(self.rows))

    def coordinates(self, v: Sequence[int]) -> list[int]:
        """w with v·q = w·φ: w = v B⁻¹ (integers, B being unimodular)."""
        n = len(self.rows)
        return [sum(v[i] * self.inverse[i][j] for i in range(n) if v[i]) for j in range(n)]

    def unit(self, b: int) -> int | None:
        """The coordinate φ_b is, when it is one (row b a unit vector), else None."""
        r = self.rows[b]
        nz = [j for j, c in enumerate(r) if c]
        return nz[0] if len(nz) == 1 and r[nz[0]] == 1 else None


def primitive(v: Sequence[int]) -> Angle | None:
    """v divided by the gcd of its entries, first nonzero entry positive; None for v = 0."""
    g = 0
    for c in v:
        g = gcd(g, c)
    if g == 0:
        return None
    first = next(c for c in v if c)
    s = g if first > 0 else -g
    return tuple(c // s for c in v)


def scan(fn: ca.Function, n_coordinates: int) -> list[Angle]:
    """The integer combinations of coordinates that ``fn`` takes sin or cos of, primitive,
    in the order of their first appearance in its instructions.

    ``fn`` takes one vector whose first ``n_coordinates`` entries are the coordinates. Each
    instruction's value is followed as an affine form c₀ + Σ c_j q_j with rational c while
    it is one (constants, coordinates, +, −, negation, products and quotients by constants);
    a sin or cos of a form with c₀ = 0 and integer c_j is an angle.
    """
    forms: dict[int, dict[int, Fraction] | None] = {}  # work slot → {−1: c₀, j: c_j}
    found: dict[Angle, None] = {}

    def constant(f: dict[int, Fraction] | None) -> Fraction | None:
        if f is None or any(k != -1 for k in f):
            return None
        return f.get(-1, Fraction(0))

    def combine(a: dict[int, Fraction], b: dict[int, Fraction], sb: int) -> dict[int, Fraction]:
        out = dict(a)
        for k, c in b.items():
            out[k] = out.get(k, Fraction(0)) + sb * c
        return {k: c for k, c in out.items() if c}

    def scaled(a: dict[int, Fraction], s: Fraction) -> dict[int, Fraction]:
        return {k: c * s for k, c in a.items() if c * s}

    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        i, o = fn.instruction_input(k), fn.instruction_output(k)
        if op == ca.OP_OUTPUT:
            continue
        out: dict[int, Fraction] | None = None
        if op == ca.OP_INPUT:
            out = {i[1]: Fraction(1)} if i[1] < n_coordinates else None
        elif op == ca.OP_CONST:
            c = Fraction(fn.instruction_constant(k))
            out = {-1: c} if c else {}
        elif op in (ca.OP_ADD, ca.OP_SUB):
            a, b = forms.get(i[0]), forms.get(i[1])
            if a is not None and b is not None:
                out = combine(a, b, 1 if op == ca.OP_ADD else -1)
        elif op in (ca.OP_NEG, ca.OP_TWICE):
            a = forms.get(i[0])
            out = None if a is None else scaled(a, Fraction(-1 if op == ca.OP_NEG else 2))
        elif op == ca.OP_MUL:
            a, b = forms.get(i[0]), forms.get(i[1])
            ca_, cb = constant(a), constant(b)
            if ca_ is not None and b is not None:
                out = scaled(b, ca_)
            elif cb is not None and a is not None:
                out = scaled(a, cb)
        elif op == ca.OP_DIV:
            a, cb = forms.get(i[0]), constant(forms.get(i[1]))
            if a is not None and cb:
                out = scaled(a, 1 / cb)
        elif op in (ca.OP_SIN, ca.OP_COS):
            a = forms.get(i[0])
            if a and -1 not in a and all(c.denominator == 1 for c in a.values()):
                v = [0] * n_coordinates
                for j, c in a.items():
                    v[j] = int(c)
                angle = primitive(v)
                if angle is not None:
                    found.setdefault(angle, None)
        if o:
            forms[o[0]] = out
    return list(found)


def choose_basis(angles: Sequence[Angle], n: int) -> AngleBasis:
    """A unimodular basis holding as many of ``angles`` as rows as it can (see the module
    docstring for the order); the other rows are coordinates where possible."""
    rows = [list(r) for r in AngleBasis.identity(n).rows]
    inv = [list(r) for r in AngleBasis.identity(n).rows]
    kept = [False] * n
    order = sorted(range(len(angles)), key=lambda a: (sum(1 for c in angles[a] if c), a))
    for a in order:
        v = angles[a]
        # w = v B⁻¹, and the part of v outside the kept rows, t = w over the free rows.
        w = [sum(v[i] * inv[i][j] for i in range(n) if v[i]) for j in range(n)]
        free = [j for j in range(n) if not kept[j] and w[j]]
        g = 0
        for j in free:
            g = gcd(g, w[j])
        if g != 1:
            continue  # dependent on the kept rows (g = 0), or not primitive beside them
        # Euclid on t by row operations b_i += q b_j (then t_j −= q t_i) until one
        # coefficient, ±1, is left: the row it is on is replaced by v.
        while len(free) > 1:
            i = min(free, key=lambda j: (abs(w[j]), -j))
            for j in free:
                if j != i:
                    q = w[j] // w[i]
                    if q:
                        rows[i] = [x + q * y for x, y in zip(rows[i], rows[j], strict=True)]
                        for r in inv:  # B⁻¹ ← B⁻¹ (I − q e_i e_jᵀ): column j −= q column i
                            r[j] -= q * r[i]
                        w[j] -= q * w[i]
            free = [j for j in free if w[j]]
        (i,) = free
        # Row i := v = Σ_j w_j b_j, i.e. B ← E B with E = I but row i = w (w_i = ±1);
        # B⁻¹ ← B⁻¹ E⁻¹: column i /= w_i, column j −= (w_j / w_i) column i.
        wi = w[i]
        for r in inv:
            ci = r[i] * wi  # r[i] / w_i, w_i = ±1
            for j in range(n):
                if j != i and w[j]:
                    r[j] -= w[j] * ci
            r[i] = ci
        rows[i] = list(v)
        kept[i] = True
    return AngleBasis(tuple(map(tuple, rows)), tuple(map(tuple, inv)))


def combinations(rows: Sequence[Sequence[int]], items: Sequence[ca.SX]) -> list[ca.SX]:
    """Σ_j rows[r][j] · items[j] for every row r, each built as the one built before that
    differs least from it plus the difference (rows with fewer terms first): along a chain,
    q₁ + … + q_i = (q₁ + … + q_{i−1}) + q_i, one addition each."""
    built: dict[tuple[int, ...], ca.SX] = {}
    out: list[ca.SX | None] = [None] * len(rows)
    for r in sorted(range(len(rows)), key=lambda r: (sum(1 for c in rows[r] if c), r)):
        row = tuple(rows[r])
        if row not in built:
            base: ca.SX | None = None
            diff: tuple[int, ...] = row
            for done, e in built.items():
                d = tuple(a - b for a, b in zip(row, done, strict=True))
                if sum(map(abs, d)) < sum(map(abs, diff)):
                    base, diff = e, d
            acc = base
            for j, c in enumerate(diff):
                if c:
                    t = items[j] if abs(c) == 1 else abs(c) * items[j]
                    if acc is None:
                        acc = t if c > 0 else -t
                    else:
                        acc = acc + t if c > 0 else acc - t
            built[row] = acc if acc is not None else ca.SX.zeros(*items[0].shape)
        out[r] = built[row]
    return [e for e in out if e is not None]


def model_angles(fn: ca.Function, n_coordinates: int) -> AngleBasis:
    """The basis of the angles ``fn`` takes sin or cos of (:func:`scan`, :func:`choose_basis`)."""
    return choose_basis(scan(fn, n_coordinates), n_coordinates)
