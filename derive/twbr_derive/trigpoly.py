"""Sparse polynomials in sin/cos of the coordinates: the shortening's algebra, no CAS.

A derived entry of m, f, SE, Sᵀ or the energies is a polynomial in sin qᵢ, cos qᵢ, the
coordinates, quasi-velocities, inputs and parameters, with Laurent exponents for divisions
by a monomial (1/R_w, 1/R_w²). :func:`from_casadi` reads a CasADi function instruction by
instruction into that form, expanding

* products and powers, with cos² qᵢ = 1 − sin² qᵢ after every product (the normal form of
  the ring modulo sin² + cos² = 1, so equal entries get equal forms and cancellations are
  exact);
* sin and cos of integer combinations of coordinates by the addition theorems, so no
  sin 2θ or sin(θ₁ − θ₂) survives: the result is polynomial in sin/cos of the ring's
  angles φ = B q (:mod:`.angles`): the coordinates themselves (B = I) unless the model
  takes sines of sums of them, as a chain in relative angles does (sin(q₁ + q₂) is then an
  angle of its own, and sin q₂ = sin(φ₂ − φ₁) expands in it).

Anything else (a division by a sum, √, exp, …) becomes an *atom*: a new variable standing
for that operation on its (already expanded) arguments. Coefficients are exact rationals.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction

import casadi as ca

from .angles import Angle, AngleBasis

Monomial = tuple[tuple[int, int], ...]  # ((variable, exponent ≠ 0), …) sorted by variable
Coefficient = Fraction | int  # exact; an int whenever it is integral (the fast path)
Poly = dict[Monomial, Coefficient]
PolyKey = tuple[tuple[Monomial, Coefficient], ...]

_ATOM_UNARY: dict[int, str] = {
    ca.OP_SQRT: "sqrt",
    ca.OP_EXP: "exp",
    ca.OP_LOG: "log",
    ca.OP_TAN: "tan",
    ca.OP_ATAN: "atan",
    ca.OP_TANH: "tanh",
    ca.OP_FABS: "abs",
    ca.OP_SIN: "sin",
    ca.OP_COS: "cos",
    ca.OP_INV: "inv",
}


@dataclass(frozen=True)
class Var:
    """One variable of the ring.

    ``kind`` is ``"symbol"`` (a coordinate, quasi-velocity, input or parameter, ``index``
    into the symbol list), ``"sin"`` / ``"cos"`` (of coordinate ``index``, or, when
    ``angle`` is not empty, of the combination Σ angle_j q_j, whose last coordinate is
    ``index``) or ``"atom"`` (``op`` applied to the polynomials ``args``). ``state`` is
    False for parameter-only variables (parameters, atoms of parameters).
    """

    kind: str
    index: int
    state: bool
    op: str = ""
    args: tuple[PolyKey, ...] = ()
    angle: Angle = ()


def _number(v: float) -> Coefficient:
    """The exact rational of a CasADi constant: a small fraction when it is one (0.5, 1/12)."""
    f = Fraction(v)
    r = f.limit_denominator(10**6)
    return exact(r if float(r) == v else f)


def exact(c: Coefficient) -> Coefficient:
    """c as an int when it is integral (Python's int arithmetic is some 50× faster than
    Fraction's), else the Fraction; equal values hash and compare equal either way."""
    if type(c) is Fraction and c.denominator == 1:
        return c.numerator
    return c


def key(p: Poly) -> PolyKey:
    """A hashable, canonical key of a polynomial."""
    return tuple(sorted(p.items()))


def _mono_mul(a: Monomial, b: Monomial) -> Monomial:
    """The product of two monomials: a merge of the two sorted variable lists."""
    if not a:
        return b
    if not b:
        return a
    out: list[tuple[int, int]] = []
    i = j = 0
    la, lb = len(a), len(b)
    while i < la and j < lb:
        va, vb = a[i][0], b[j][0]
        if va < vb:
            out.append(a[i])
            i += 1
        elif vb < va:
            out.append(b[j])
            j += 1
        else:
            e = a[i][1] + b[j][1]
            if e:
                out.append((va, e))
            i += 1
            j += 1
    if i < la:
        out.extend(a[i:])
    if j < lb:
        out.extend(b[j:])
    return tuple(out)


class Ring:
    """The variables of one model's entries and the arithmetic on them.

    ``symbols`` are the free CasADi symbols in argument order; the first ``n_coordinates``
    are the coordinates q (the angles sin/cos are taken of); ``n_state`` counts q, q̇r and u
    (the rest are parameters). ``basis`` is the ring's angles φ = B q (default: B = I,
    the coordinates).
    """

    def __init__(
        self, n_symbols: int, n_coordinates: int, n_state: int, basis: AngleBasis | None = None
    ) -> None:
        self.vars: list[Var] = []
        self._index: dict[tuple[object, ...], int] = {}
        self.n_coordinates = n_coordinates
        self.basis = basis if basis is not None else AngleBasis.identity(n_coordinates)
        self._identity = self.basis.is_identity
        self.symbol_var = [self._var(Var("symbol", i, i < n_state)) for i in range(n_symbols)]
        self._sin: dict[int, int] = {}
        self._cos: dict[int, int] = {}
        self.cos_to_sin: dict[int, int] = {}
        self._cosine_cache: dict[Monomial, frozenset[int]] = {}

    def _var(self, v: Var) -> int:
        k = (v.kind, v.index, v.op, v.args, v.angle)
        if k not in self._index:
            self._index[k] = len(self.vars)
            self.vars.append(v)
        return self._index[k]

    def trig(self, coordinate: int) -> tuple[int, int]:
        """Variables sin qᵢ and cos qᵢ (created on first use, sin first)."""
        if coordinate not in self._sin:
            s = self._var(Var("sin", coordinate, True))
            c = self._var(Var("cos", coordinate, True))
            self._sin[coordinate], self._cos[coordinate] = s, c
            self.cos_to_sin[c] = s
        return self._sin[coordinate], self._cos[coordinate]

    def trig_angle(self, b: int) -> tuple[int, int]:
        """Variables sin φ_b and cos φ_b of basis angle b (those of a coordinate when φ_b is
        one, else of the combination; created on first use, sin first)."""
        unit = self.basis.unit(b)
        if unit is not None:
            return self.trig(unit)
        key = ~b  # the combinations' keys in _sin/_cos: negative, apart from coordinates
        if key not in self._sin:
            row = self.basis.rows[b]
            last = max(j for j, c in enumerate(row) if c)
            s = self._var(Var("sin", last, True, angle=row))
            c = self._var(Var("cos", last, True, angle=row))
            self._sin[key], self._cos[key] = s, c
            self.cos_to_sin[c] = s
        return self._sin[key], self._cos[key]

    # -- arithmetic -----------------------------------------------------------------------------
    @staticmethod
    def const(v: Coefficient) -> Poly:
        return {(): exact(Fraction(v))} if v else {}

    @staticmethod
    def var(v: int) -> Poly:
        return {((v, 1),): 1}

    @staticmethod
    def add(a: Poly, b: Poly, sign: int = 1) -> Poly:
        if len(a) < len(b) and sign == 1:
            a, b = b, a
        out = dict(a)
        get = out.get
        for m, c in b.items():
            n = get(m, 0) + (c if sign == 1 else -c)
            if n:
                out[m] = n if type(n) is int else exact(n)
            else:
                del out[m]
        return out

    @staticmethod
    def scale(a: Poly, s: Coefficient) -> Poly:
        return {m: exact(c * s) for m, c in a.items()} if s else {}

    def _reduce(self, m: Monomial) -> Iterator[tuple[Monomial, int]]:
        """cos² q = 1 − sin² q applied until no cosine has an exponent ≥ 2."""
        for i, (v, e) in enumerate(m):
            if e >= 2 and v in self.cos_to_sin:
                s = self.cos_to_sin[v]
                rest = m[:i] + (((v, e - 2),) if e > 2 else ()) + m[i + 1 :]
                yield from self._reduce(rest)
                for mm, c in self._reduce(_mono_mul(rest, ((s, 2),))):
                    yield mm, -c
                return
        yield m, 1

    def _cosines(self, m: Monomial) -> frozenset[int]:
        """The cosine variables of a monomial (exponent 1 in a reduced polynomial), cached."""
        found = self._cosine_cache.get(m)
        if found is None:
            cos = self.cos_to_sin
            found = self._cosine_cache[m] = frozenset(v for v, _ in m if v in cos)
        return found

    def _accumulate(self, out: Poly, m: Monomial, c: Coefficient, reduce: bool) -> None:
        """out += c·m, with cos² = 1 − sin² applied to m when ``reduce``."""
        terms = self._reduce(m) if reduce else ((m, 1),)
        for mm, sgn in terms:
            n = out.get(mm, 0) + (c if sgn > 0 else -c)
            if n:
                out[mm] = n if type(n) is int else exact(n)
            else:
                del out[mm]

    def mul(self, a: Poly, b: Poly) -> Poly:
        """a·b, reduced (a monomial product needs cos² = 1 − sin² only when both factors
        have the cosine of the same coordinate)."""
        if a is b:
            return self.square(a)
        if len(a) > len(b):
            a, b = b, a
        out: Poly = {}
        cosines = self._cosines
        b_items = list(b.items())
        for ma, ca_ in a.items():
            cos_a = cosines(ma)
            for mb, cb in b_items:
                c = ca_ * cb
                if type(c) is not int:
                    c = exact(c)
                reduce = bool(cos_a) and not cos_a.isdisjoint(cosines(mb))
                self._accumulate(out, _mono_mul(ma, mb), c, reduce)
        return out

    def square(self, a: Poly) -> Poly:
        """a², as Σ aᵢ² + 2 Σ_{i<j} aᵢ aⱼ (half the products of a·a, the same result)."""
        items = [(m, c, self._cosines(m)) for m, c in a.items()]
        out: Poly = {}
        for i, (mi, ci, cos_i) in enumerate(items):
            self._accumulate(out, _mono_mul(mi, mi), exact(ci * ci), bool(cos_i))
            for mj, cj, cos_j in items[i + 1 :]:
                c = 2 * ci * cj
                if type(c) is not int:
                    c = exact(c)
                self._accumulate(out, _mono_mul(mi, mj), c, bool(cos_i and cos_i & cos_j))
        return out

    def power(self, a: Poly, n: int) -> Poly:
        out = self.const(1)
        for _ in range(n):
            out = self.mul(out, a)
        return out

    def atom(self, op: str, args: Iterable[Poly]) -> Poly:
        keys = tuple(key(a) for a in args)
        state = any(self.vars[v].state for k in keys for m, _ in k for v, _ in m)
        return self.var(self._var(Var("atom", 0, state, op, keys)))

    def inverse(self, a: Poly) -> Poly:
        """1/a: a Laurent monomial when a is a monomial, else an atom."""
        if not a:
            raise ZeroDivisionError("division by an entry that is identically zero")
        if len(a) == 1:
            ((m, c),) = a.items()
            if all(v not in self.cos_to_sin and self.vars[v].kind != "sin" for v, _ in m):
                return {tuple((v, -e) for v, e in m): exact(Fraction(1) / c)}
        return self.atom("inv", [a])

    def gradient(self, a: Poly, xs: Sequence[int]) -> list[Poly]:
        """[∂a/∂s for the symbols s of the indices ``xs``] (not parameters), reduced, in one
        pass over a's terms: the power rule on a symbol itself, and through the sines and
        cosines of the ring's angles (∂ sin φ/∂s = (∂φ/∂s) cos φ, ∂ cos φ/∂s =
        −(∂φ/∂s) sin φ, ∂φ/∂s the angle's integer coefficient of s when s is a
        coordinate). Raises :class:`NotPolynomial` for an atom of the state (a division by
        a sum, √, …), whose derivative is not in the ring."""
        slot = {x: i for i, x in enumerate(xs)}
        out: list[Poly] = [{} for _ in xs]
        sin_of_cos = self.cos_to_sin
        cos_of_sin = {sv: cv for cv, sv in sin_of_cos.items()}
        # Per variable: the (output, slope, factor) its derivative adds to (memoised).
        moves: dict[int, list[tuple[int, int, int | None]]] = {}

        def how(v: int) -> list[tuple[int, int, int | None]]:
            var = self.vars[v]
            if var.kind == "symbol":
                return [(slot[var.index], 1, None)] if var.index in slot else []
            if var.kind in ("sin", "cos"):
                factor, sign = (cos_of_sin[v], 1) if var.kind == "sin" else (sin_of_cos[v], -1)
                row = var.angle or tuple(int(j == var.index) for j in range(self.n_coordinates))
                return [(slot[j], sign * c, factor) for j, c in enumerate(row) if c and j in slot]
            if var.state:
                raise NotPolynomial(f"the derivative of the state atom {var.op}")
            return []

        for m, c in a.items():
            for i, (v, e) in enumerate(m):
                ways = moves.get(v)
                if ways is None:
                    ways = moves[v] = how(v)
                if not ways:
                    continue
                rest = m[:i] + (((v, e - 1),) if e != 1 else ()) + m[i + 1 :]
                for k, slope, factor in ways:
                    if factor is None:
                        self._accumulate(out[k], rest, exact(c * e * slope), False)
                    else:
                        self._accumulate(
                            out[k], _mono_mul(rest, ((factor, 1),)), exact(c * e * slope), True
                        )
        return out

    def _angle(self, a: Poly) -> list[tuple[int, int]] | None:
        """a as an integer combination Σ nᵢ qᵢ of coordinates, or None."""
        out = []
        for m, c in a.items():
            if len(m) != 1 or m[0][1] != 1 or c.denominator != 1:
                return None
            v = self.vars[m[0][0]]
            if v.kind != "symbol" or v.index >= self.n_coordinates:
                return None
            out.append((v.index, int(c)))
        return out

    def sin_cos(self, a: Poly) -> tuple[Poly, Poly]:
        """sin a and cos a: by the addition theorems when a = Σ nᵢ qᵢ = Σ w_b φ_b (w = n B⁻¹,
        sin(x + y) = sin x cos y + cos x sin y, cos(x + y) = cos x cos y − sin x sin y, one
        φ_b at a time), else atoms."""
        terms = self._angle(a)
        if terms is None:
            return self.atom("sin", [a]), self.atom("cos", [a])
        trig: Callable[[int], tuple[int, int]] = self.trig
        if not self._identity:
            v = [0] * self.n_coordinates
            for coordinate, n in terms:
                v[coordinate] += n
            w = self.basis.coordinates(v)
            terms = [(b, wb) for b, wb in enumerate(w) if wb]
            trig = self.trig_angle
        s_acc, c_acc = self.const(0), self.const(1)
        for coordinate, n in terms:
            sv, cv = trig(coordinate)
            s1, c1 = self.var(sv), self.var(cv)
            if n < 0:
                s1, n = self.scale(s1, -1), -n
            for _ in range(n):
                s_acc, c_acc = (
                    self.add(self.mul(s_acc, c1), self.mul(c_acc, s1)),
                    self.add(self.mul(c_acc, c1), self.mul(s_acc, s1), -1),
                )
        return s_acc, c_acc


class ExpansionTooLarge(ValueError):
    """An intermediate of :func:`from_casadi` expanded past its ``max_terms``."""


class NotPolynomial(ValueError):
    """A derivative that leaves the ring (:meth:`Ring.gradient` of a state atom)."""


def from_casadi(ring: Ring, fn: ca.Function, max_terms: int | None = None) -> list[list[Poly]]:
    """Every output of a CasADi function (single vector argument) as polynomials.

    Output ``j`` is a list of its entries in column-major order (dense). With
    ``max_terms``, an intermediate of more terms than that raises :class:`ExpansionTooLarge`
    (for an optional expansion that the caller may skip).
    """
    work: dict[int, Poly] = {}
    outs = [[ring.const(0)] * fn.numel_out(j) for j in range(fn.n_out())]
    unary_simple = {ca.OP_NEG, ca.OP_SQ, ca.OP_TWICE, ca.OP_INV}
    for k in range(fn.n_instructions()):
        op = fn.instruction_id(k)
        i, o = fn.instruction_input(k), fn.instruction_output(k)
        if op == ca.OP_INPUT:
            work[o[0]] = ring.var(ring.symbol_var[i[1]])
        elif op == ca.OP_OUTPUT:
            outs[o[0]][o[1]] = work[i[0]]
        elif op == ca.OP_CONST:
            work[o[0]] = ring.const(_number(fn.instruction_constant(k)))
        elif op == ca.OP_ADD:
            work[o[0]] = ring.add(work[i[0]], work[i[1]])
        elif op == ca.OP_SUB:
            work[o[0]] = ring.add(work[i[0]], work[i[1]], -1)
        elif op == ca.OP_MUL:
            work[o[0]] = ring.mul(work[i[0]], work[i[1]])
        elif op == ca.OP_DIV:
            work[o[0]] = ring.mul(work[i[0]], ring.inverse(work[i[1]]))
        elif op in unary_simple:
            a = work[i[0]]
            if op == ca.OP_NEG:
                work[o[0]] = ring.scale(a, -1)
            elif op == ca.OP_SQ:
                work[o[0]] = ring.mul(a, a)
            elif op == ca.OP_TWICE:
                work[o[0]] = ring.scale(a, 2)
            else:
                work[o[0]] = ring.inverse(a)
        elif op in (ca.OP_SIN, ca.OP_COS):
            s, c = ring.sin_cos(work[i[0]])
            work[o[0]] = s if op == ca.OP_SIN else c
        elif op in (ca.OP_POW, ca.OP_CONSTPOW):
            base, ex = work[i[0]], work[i[1]]
            n = Fraction(ex.get((), 0)) if len(ex) <= 1 and set(ex) <= {()} else None
            if n is not None and n.denominator == 1 and abs(n) <= 16:
                p = ring.power(base, abs(int(n)))
                work[o[0]] = p if n >= 0 else ring.inverse(p)
            else:
                work[o[0]] = ring.atom("pow", [base, ex])
        elif op in _ATOM_UNARY:
            work[o[0]] = ring.atom(_ATOM_UNARY[op], [work[i[0]]])
        elif op == ca.OP_ATAN2:
            work[o[0]] = ring.atom("atan2", [work[i[0]], work[i[1]]])
        else:
            raise ValueError(f"CasADi operation {op} has no polynomial counterpart")
        if max_terms is not None and op != ca.OP_OUTPUT and len(work[o[0]]) > max_terms:
            raise ExpansionTooLarge(f"an intermediate of more than {max_terms} terms")
    return outs
