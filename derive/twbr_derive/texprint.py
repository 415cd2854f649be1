"""LaTeX of the derived entries, printed from their polynomial form (no CAS).

An entry is printed as a sum over its state monomials (products of sin/cos of the
coordinates, coordinates, quasi-velocities and inputs), each with its parameter coefficient
factored as rational × common monomial × remaining sum, e.g.
``\\frac{H_{b_1} \\left(M_{b_1} + 2 M_{b_2}\\right)}{2} \\cos{\\left(\\theta_{b_1} \\right)}``.
Sines and cosines appear of the ring's angles only (the coordinates, or the sums of them a
model in relative angles takes sines of), as the tapes compute them.
"""

from __future__ import annotations

from fractions import Fraction

from .shorten import content
from .trigpoly import Monomial, Poly, Ring

_FUNCTIONS = {
    "sqrt": (r"\sqrt{", "}"),
    "exp": (r"\exp{\left(", r" \right)}"),
    "log": (r"\log{\left(", r" \right)}"),
    "tan": (r"\tan{\left(", r" \right)}"),
    "atan": (r"\operatorname{atan}{\left(", r" \right)}"),
    "tanh": (r"\tanh{\left(", r" \right)}"),
    "abs": (r"\left|", r"\right|"),
    "sin": (r"\sin{\left(", r" \right)}"),
    "cos": (r"\cos{\left(", r" \right)}"),
}


class Printer:
    """Prints polynomials of ``ring``; ``names[i]`` is the LaTeX of symbol i."""

    def __init__(self, ring: Ring, names: list[str]) -> None:
        self.ring, self.names = ring, names

    def _factor(self, v: int, e: int) -> str:
        """v^e for e ≥ 1."""
        d = self.ring.vars[v]
        sup = f"^{{{e}}}" if e != 1 else ""
        if d.kind == "symbol":
            return self.names[d.index] + sup
        if d.kind in ("sin", "cos"):
            return f"\\{d.kind}{sup}{{\\left({self._angle(d.index, d.angle)} \\right)}}"
        args = [self.poly(dict(a)) for a in d.args]
        if d.op == "inv":
            body = f"\\frac{{1}}{{{args[0]}}}"
        elif d.op == "pow":
            body = f"\\left({args[0]}\\right)^{{{args[1]}}}"
        elif d.op == "atan2":
            body = f"\\operatorname{{atan_{{2}}}}{{\\left({args[0]}, {args[1]} \\right)}}"
        else:
            open_, close = _FUNCTIONS[d.op]
            body = open_ + args[0] + close
        return body if e == 1 else f"\\left({body}\\right){sup}"

    def _product(self, g: Fraction, factors: list[str], den: list[str]) -> str:
        """|g| · Π factors / Π den as one LaTeX product (g's sign is the caller's)."""
        g = abs(g)
        if g.denominator > 10**6:  # not a small fraction: the float CasADi computes with
            num, dd = [repr(float(g))] + factors, den
        else:
            num = ([str(g.numerator)] if g.numerator != 1 or not factors else []) + factors
            dd = ([str(g.denominator)] if g.denominator != 1 else []) + den
        n = " ".join(num)
        return f"\\frac{{{n}}}{{{' '.join(dd)}}}" if dd else n

    def _angle(self, index: int, angle: tuple[int, ...]) -> str:
        """The argument of a sine or cosine: coordinate ``index``, or Σ angle_j q_j."""
        if not angle:
            return self.names[index]
        terms = [
            (c < 0, (f"{abs(c)} " if abs(c) != 1 else "") + self.names[j])
            for j, c in enumerate(angle)
            if c
        ]
        return self._join(terms)

    def _order(self, v: int) -> tuple[int, ...]:
        """Printing order: symbols as declared, then sin/cos by (last) coordinate, the
        coordinate's own before combinations, then atoms."""
        d = self.ring.vars[v]
        if d.kind == "symbol":
            return (0, d.index, 0)
        if d.kind in ("sin", "cos"):
            return (1, d.index, int(bool(d.angle)), *d.angle, 0 if d.kind == "sin" else 1)
        return (2, v, 0)

    def _split(self, m: Monomial) -> tuple[list[str], list[str]]:
        ordered = sorted(m, key=lambda ve: self._order(ve[0]))
        num, den = [], []
        for v, e in ordered:
            d = self.ring.vars[v]
            if d.kind == "atom" and d.op == "inv" and e > 0:  # 1/(…) goes below the line
                arg = dict(d.args[0])
                body = self._paren(arg) if len(arg) > 1 else self.poly(arg)
                den.append(body if e == 1 else f"{body}^{{{e}}}")
            elif e > 0:
                num.append(self._factor(v, e))
            else:
                den.append(self._factor(v, -e))
        return num, den

    @staticmethod
    def _join(terms: list[tuple[bool, str]]) -> str:
        out = ""
        for i, (neg, t) in enumerate(terms):
            if i == 0:
                out = f"- {t}" if neg else t
            else:
                out += f" - {t}" if neg else f" + {t}"
        return out

    def poly(self, p: Poly) -> str:
        """An expanded sum of monomials (used for coefficients and atom arguments)."""
        if not p:
            return "0"
        terms = []
        for m, c in sorted(p.items()):
            num, den = self._split(m)
            terms.append((c < 0, self._product(Fraction(c), num, den)))
        return self._join(terms)

    def entry(self, p: Poly) -> str:
        """One entry, grouped by state monomial with factored parameter coefficients."""
        if not p:
            return "0"
        state = {v for v, d in enumerate(self.ring.vars) if d.state}
        groups: dict[Monomial, Poly] = {}
        for m, c in p.items():
            sm = tuple((v, e) for v, e in m if v in state)
            pm = tuple((v, e) for v, e in m if v not in state)
            groups.setdefault(sm, {})[pm] = c
        terms = []

        def order(m: Monomial) -> tuple[int, list[tuple[int, ...]]]:
            return sum(abs(e) for _, e in m), sorted((*self._order(v), -e) for v, e in m)

        for sm in sorted(groups, key=order):
            coef = tuple(sorted(groups[sm].items()))
            g = content(coef)
            prim = [(dict(m), c / g) for m, c in coef]
            common: dict[int, int] = {}
            for v, e0 in prim[0][0].items():
                exps = [d.get(v, 0) for d, _ in prim]
                if all(x * e0 > 0 for x in exps):
                    common[v] = min(exps) if e0 > 0 else max(exps)
            rest: Poly = {}
            for d, c in prim:
                r = {v: e - common.get(v, 0) for v, e in d.items() if e != common.get(v, 0)}
                rest[tuple(sorted(r.items()))] = c
            cnum, cden = self._split(tuple(sorted(common.items())))
            snum, sden = self._split(sm)
            alone = not cnum and not snum and (g.numerator == 1 or g.denominator != 1)
            if rest == {(): Fraction(1)}:
                inner = []
            else:
                inner = [self.poly(rest) if alone else self._paren(rest)]
            terms.append((g < 0, self._product(g, cnum + inner + snum, cden + sden)))
        return self._join(terms)

    def _paren(self, p: Poly) -> str:
        if len(p) == 1:
            return self.poly(p)
        return f"\\left({self.poly(p)}\\right)"
