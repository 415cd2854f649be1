"""Short straight-line forms of the derived entries: greedy multivariate Horner, no CAS.

Each entry, a polynomial of :mod:`.trigpoly` (expanded, cos² = 1 − sin²), is rebuilt as a
CasADi expression by factoring out, again and again, the variable that occurs in the most
terms (``x·P + R``), and the rational content of every sum (``¼ (a + 4 b)``). Identical
sub-sums are built once, so the tape's CSE shares them between entries. Two orders are
tried per matrix, the state variables (sin/cos, velocities) first or every variable alike,
and the one whose tape is shorter is kept. The result stays polynomial in sin/cos of the
ring's angles: one sine and one cosine per angle, nothing else trigonometric. An angle that
is a combination of coordinates (a chain in relative angles) is computed once, as the
angle built before it that differs least from it plus the difference.
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from math import gcd, lcm

import casadi as ca

from .angles import Angle, combinations
from .tape import build_tape, operation_count
from .trigpoly import Coefficient, Monomial, Poly, Ring, exact

Terms = tuple[tuple[Monomial, Coefficient], ...]
Signed = tuple[int, ca.SX]  # value = sign · expression

_ATOMS: dict[str, Callable[..., ca.SX]] = {
    "inv": lambda a: 1 / a,
    "sqrt": ca.sqrt,
    "sin": ca.sin,
    "cos": ca.cos,
    "exp": ca.exp,
    "log": ca.log,
    "tan": ca.tan,
    "atan": ca.atan,
    "tanh": ca.tanh,
    "abs": ca.fabs,
    "pow": lambda a, b: a**b,
    "atan2": ca.atan2,
}


def content(terms: Terms) -> Fraction:
    """The rational gcd of the coefficients, with the sign of the first term."""
    num, den = 0, 1
    for _, c in terms:
        if type(c) is int:
            num = gcd(num, c)
        else:
            num = gcd(num, c.numerator)
            den = lcm(den, c.denominator)
    g = Fraction(num, den)
    return g if terms[0][1] > 0 else -g


# The largest numerator and denominator of a content worth factoring out. The coefficients
# of a model with decimal constants (a URDF's masses and offsets) are binary fractions with
# denominators up to 2^52 each, and their products reach 2^150: factoring out such a
# content leaves integers of 1e45 behind it and a division by another, which is no
# shorter, rounds worse, and overflows single precision (f32's largest is 3.4e38).
_CONTENT_BOUND = 1 << 20


def _worth_factoring(g: Fraction) -> bool:
    return abs(g.numerator) <= _CONTENT_BOUND and g.denominator <= _CONTENT_BOUND


def _scaled(e: ca.SX, g: Fraction) -> ca.SX:
    """e·g for g > 0: a product when g is exact in binary (2, ½, ¾ …), else a division
    by the integer 1/g when there is one (⅓, ⅕), so the rounding stays that of one step."""
    if g == 1:
        return e
    d = g.denominator
    if g.numerator == 1 and d & (d - 1) and d <= _CONTENT_BOUND:
        return e / float(d)
    return e * float(g)


class Emitter:
    """Builds CasADi expressions of a ring's polynomials; ``state_first`` picks the order."""

    def __init__(self, ring: Ring, symbols: list[ca.SX], state_first: bool) -> None:
        self.ring, self.symbols, self.state_first = ring, symbols, state_first
        self._memo: dict[Terms, Signed] = {}
        self._vars: dict[int, ca.SX] = {}
        basis = ring.basis
        combos = [row for b, row in enumerate(basis.rows) if basis.unit(b) is None]
        built = combinations(combos, symbols[: ring.n_coordinates]) if combos else []
        self._angles: dict[Angle, ca.SX] = dict(zip(combos, built, strict=True))

    def _argument(self, v: int) -> ca.SX:
        d = self.ring.vars[v]
        return self._angles[d.angle] if d.angle else self.symbols[d.index]

    def var(self, v: int) -> ca.SX:
        if v not in self._vars:
            d = self.ring.vars[v]
            if d.kind == "symbol":
                e = self.symbols[d.index]
            elif d.kind == "sin":
                e = ca.sin(self._argument(v))
            elif d.kind == "cos":
                e = ca.cos(self._argument(v))
            else:
                e = _ATOMS[d.op](*(self.poly(dict(a)) for a in d.args))
            self._vars[v] = e
        return self._vars[v]

    def _power(self, v: int, e: int) -> ca.SX:
        x = self.var(v)
        if e == 1:
            return x
        if e == 2:
            return x * x
        return ca.constpow(x, e)

    def _monomial(self, m: Monomial) -> ca.SX:
        num: ca.SX | None = None
        den: ca.SX | None = None
        for v, e in m:
            x = self._power(v, abs(e))
            if e > 0:
                num = x if num is None else num * x
            else:
                den = x if den is None else den * x
        if den is None:
            return num if num is not None else ca.SX(1)
        return 1 / den if num is None else num / den

    def poly(self, p: Poly) -> ca.SX:
        """The expression of one polynomial."""
        if not p:
            return ca.SX(0)
        s, e = self._build(tuple(sorted(p.items())))
        return e if s > 0 else -e

    def _build(self, terms: Terms) -> Signed:
        if terms not in self._memo:
            self._memo[terms] = self._build_new(terms)
        return self._memo[terms]

    def _build_new(self, terms: Terms) -> Signed:
        g = content(terms)
        if len(terms) > 1 and not _worth_factoring(g):
            g = Fraction(1 if g > 0 else -1)  # every term keeps its own coefficient
        if g != 1:
            sg, ex = self._build(tuple((m, exact(c / g)) for m, c in terms))
            return (sg if g > 0 else -sg), _scaled(ex, abs(g))
        if len(terms) == 1:
            return 1, self._monomial(terms[0][0])
        # Occurrences of each variable, in the numerators (key v) and denominators (key ~v).
        counts: dict[int, int] = {}
        get = counts.get
        for m, _ in terms:
            for v, e in m:
                k = v if e > 0 else ~v
                counts[k] = get(k, 0) + 1
        ring_vars, state_first = self.ring.vars, self.state_first

        def score(item: tuple[int, int]) -> tuple[int, int, int]:
            k, n = item
            v, sign = (k, 1) if k >= 0 else (~k, -1)
            first = 1000 if state_first and ring_vars[v].state else 0
            return (n + first if n > 1 else n, -v, sign)

        k, n = max(counts.items(), key=score)
        v, sign = (k, 1) if k >= 0 else (~k, -1)
        if n < 2:  # no variable is shared: a plain sum of monomials
            return self._sum([self._build(((m, c),)) for m, c in terms])
        inner: list[tuple[Monomial, Coefficient]] = []
        rest: list[tuple[Monomial, Coefficient]] = []
        for m, c in terms:
            for i, (w, e) in enumerate(m):
                if w == v:
                    if e * sign > 0:  # x·P: v's exponent lowered by one (removed at zero)
                        nm = (
                            m[:i] + m[i + 1 :]
                            if e == sign
                            else m[:i] + ((v, e - sign),) + m[i + 1 :]
                        )
                        inner.append((nm, c))
                    else:
                        rest.append((m, c))
                    break
            else:
                rest.append((m, c))
        si, ei = self._build(tuple(inner))
        x = self.var(v)
        parts = [(si, ei * x if sign > 0 else ei / x)]
        if rest:
            parts.append(self._build(tuple(rest)))
        return self._sum(parts)

    @staticmethod
    def _sum(parts: list[Signed]) -> Signed:
        pos = [e for s, e in parts if s > 0]
        neg = [e for s, e in parts if s < 0]
        sign = 1
        if not pos:
            pos, neg, sign = neg, [], -1
        acc = pos[0]
        for e in pos[1:]:
            acc = acc + e
        for e in neg:
            acc = acc - e
        return sign, acc


def shorten_matrix(
    ring: Ring,
    symbols: list[ca.SX],
    polys: list[Poly],
    shape: tuple[int, int],
    orders: tuple[bool, ...] = (True, False),
) -> ca.SX:
    """The shortest of the emitted forms of a matrix (entries column-major), by tape length,
    over the factoring ``orders`` (state variables first, or every variable alike)."""
    best: tuple[int, ca.SX] | None = None
    args = ca.vertcat(*symbols) if symbols else ca.SX(0, 1)
    for state_first in orders:
        em = Emitter(ring, symbols, state_first)
        out = ca.SX(*shape)
        for j in range(shape[1]):
            for i in range(shape[0]):
                p = polys[j * shape[0] + i]
                if p:
                    out[i, j] = em.poly(p)
        ops = operation_count(build_tape("count", [("x", args)], [("y", out)]))
        if best is None or ops < best[0]:
            best = (ops, out)
    assert best is not None
    return best[1]
