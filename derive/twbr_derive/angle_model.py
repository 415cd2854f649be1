"""A model in the coordinates of its angles: relative angles derived as absolute ones.

A chain written in relative angles (the robotics convention: q_i is rod i's angle relative
to rod i − 1) takes sines of sums, sin(q₁ + … + q_i), and its quasi-velocities are relative
rates. Its equations are those of the same chain in absolute angles φ_i = q₁ + … + q_i
after a constant, linear change of coordinates and of quasi-velocities:

    φ = B q,   ω = C q̇r        (B, C integer, determinant ±1; :mod:`.angles` chooses B)

and, since T, U, D and the virtual power are invariant (q̇ = B⁻¹ φ̇, q̇r = C⁻¹ ω),

    m_q = Cᵀ m_φ C,   f_q = Cᵀ f_φ,   SE_q = Cᵀ SE_φ,   Sᵀ_q = B⁻¹ Sᵀ_φ C,

with m_φ, f_φ, SE_φ, Sᵀ_φ of the model in (φ, ω), evaluated at φ = B q, ω = C q̇r, and
T, U, D the same functions. The model in (φ, ω) has short entries (those of the absolute
chain: no sum of angles, no product of sums of rates), so it is derived and shortened
instead, and the results are mapped back by these products, which cost additions only
(:func:`.angles.combinations`: each sum built from a previous one). Expanded in q and q̇r,
the entries of m_q alone hold O(N⁴) terms for a chain of N rods; this way the tapes grow
as those of the absolute chain, plus O(N²) additions.

C acts on the quasi-velocities that are plain rates q̇_j of coordinates as B acts on the
coordinates (ω = φ̇ there); it exists when every coordinate of a combined angle has its
own rate among the quasi-velocities. Otherwise C = I (only the coordinates change).

The model in (φ, ω) (:func:`angle_model`):

* coordinate b is φ_b (an original coordinate where row b of B is one, else a new symbol);
* every declared expression is substituted with q = B⁻¹ φ and q̇ = B⁻¹ φ̇; the input map
  becomes B⁻ᵀ E (virtual power uᵀEᵀq̇ = uᵀ(B⁻ᵀE)ᵀφ̇), the constraints A B⁻¹;
* the quasi-velocities are ω = C q̇r, defined by C applied to the original definitions.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import casadi as ca

from .angles import Angle, AngleBasis, combinations
from .jacobians import Jacobians
from .model import Model, Quantity
from .routh import Reduced


@dataclass(frozen=True)
class AngleChange:
    """φ = B q, ω = C q̇r and the model in (φ, ω)."""

    basis: AngleBasis  # B and B⁻¹
    rates: tuple[Angle, ...]  # C, k×k
    original: Model
    model: Model  # the model in (φ, ω)

    def _substituted(self, expr: ca.SX, accelerations: tuple[ca.SX, ca.SX] | None = None) -> ca.SX:
        """expr(φ, ω) at φ = B q, ω = C q̇r (each sum built from a previous one), and at
        ω̇ = C q̈r for ``accelerations`` = (ω̇, q̈r) symbols."""
        o, m = self.original, self.model
        phi = combinations(self.basis.rows, [c.symbol for c in o.coordinates])
        omega = combinations(self.rates, [v.symbol for v in o.quasi_velocities])
        old, new = [m.q(), m.qr_dot()], [*phi, *omega]
        if accelerations is not None:
            k = accelerations[1].shape[0]
            old.append(accelerations[0])
            new += combinations(self.rates, [accelerations[1][i] for i in range(k)])
        return ca.substitute(ca.SX(expr), ca.vertcat(*old), ca.vertcat(*new))

    def jacobians_to_original(self, given: Jacobians) -> Jacobians:
        """The Jacobians of the residual r_q(q, q̇r, q̈r) = Cᵀ r_φ(B q, C q̇r, C q̈r) and of
        q̇ = B⁻¹ Sᵀ_φ ω from those of the model in (φ, ω): ∂r_q/∂q = Cᵀ (∂r_φ/∂φ) B,
        ∂r_q/∂q̇r = Cᵀ (∂r_φ/∂ω) C, ∂q̇/∂q = B⁻¹ ∂(Sᵀ_φ ω)/∂φ B, ∂r_q/∂p = Cᵀ ∂r_φ/∂p
        (AD of the mapped-back residual would build each entry's sums anew)."""
        omega_dot, jac = given
        qr_ddot = ca.SX.sym("qr_ddot", self.original.qr_dot().shape[0])
        c_t, b = _transpose(self.rates), self.basis
        at = (omega_dot, qr_ddot)
        mapped = {
            "dr_dq": _left(c_t, _right(jac["dr_dq"], b.rows)),
            "dr_dqr": _left(c_t, _right(jac["dr_dqr"], self.rates)),
            "dqdot_dq": _left(b.inverse, _right(jac["dqdot_dq"], b.rows)),
            "dr_dp": _left(c_t, jac["dr_dp"]),
        }
        return qr_ddot, {name: self._substituted(e, at) for name, e in mapped.items()}

    def to_original(self, red: Reduced) -> Reduced:
        """m_q = Cᵀ m_φ C, f_q = Cᵀ f_φ, SE_q = Cᵀ SE_φ, Sᵀ_q = B⁻¹ Sᵀ_φ C; energies as they are."""
        c_t = _transpose(self.rates)
        m = _left(c_t, _right(self._substituted(red.mass_matrix), self.rates))
        k = m.shape[0]
        sym = ca.SX(k, k)  # symmetric by construction: the upper triangle mirrored
        for i in range(k):
            for j in range(i, k):
                if m[i, j].nnz():
                    sym[i, j] = sym[j, i] = m[i, j]
        return Reduced(
            _left(self.basis.inverse, _right(self._substituted(red.velocity_map), self.rates)),
            sym,
            _left(c_t, self._substituted(red.forces)),
            _left(c_t, self._substituted(red.input_matrix)),
            self._substituted(red.kinetic),
            self._substituted(red.potential),
            self._substituted(red.dissipated_power),
        )


def _transpose(rows: tuple[Angle, ...]) -> tuple[Angle, ...]:
    return tuple(zip(*rows, strict=True)) if rows else ()


def _left(rows: tuple[Angle, ...], x: ca.SX) -> ca.SX:
    """R·x for the integer matrix R (rows), row by row as sums of x's rows."""
    if x.shape[0] == 0 or x.shape[1] == 0:
        return ca.SX(len(rows), x.shape[1])
    return ca.vertcat(*combinations(rows, [x[i, :] for i in range(x.shape[0])]))


def _right(x: ca.SX, rows: tuple[Angle, ...]) -> ca.SX:
    """x·R for the integer matrix R, column by column as sums of x's columns."""
    if x.shape[0] == 0 or x.shape[1] == 0:
        return ca.SX(x.shape[0], len(rows[0]) if rows else 0)
    return ca.horzcat(*combinations(_transpose(rows), [x[:, j] for j in range(x.shape[1])]))


def _rate_rows(model: Model, basis: AngleBasis) -> tuple[Angle, ...]:
    """C: B on the quasi-velocities that are rates of coordinates, or I when a combined
    angle has a coordinate without its own rate."""
    _, k, _, _ = model.sizes()
    identity = tuple(tuple(int(i == j) for j in range(k)) for i in range(k))
    rate_of: dict[int, int] = {}
    for r, d in enumerate(model.quasi_velocity_definitions):
        for j, v in enumerate(model.velocities):
            if ca.is_equal(ca.SX(d), v.symbol, 1):
                rate_of.setdefault(j, r)
    rows = [list(r) for r in identity]
    for b, row in enumerate(basis.rows):
        if basis.unit(b) == b:
            continue
        support = [j for j, c in enumerate(row) if c]
        if b not in rate_of or any(j not in rate_of for j in support):
            return identity
        rows[rate_of[b]] = [0] * k
        for j in support:
            rows[rate_of[b]][rate_of[j]] = row[j]
    return tuple(map(tuple, rows))


def _combination_name(model: Model, row: Angle, latex: bool) -> str:
    parts = []
    for j, c in enumerate(row):
        if c:
            q = model.coordinates[j]
            name = q.latex if latex else q.name
            sign = "-" if c < 0 else "+"
            parts.append(f"{sign} {abs(c)} {name}" if abs(c) != 1 else f"{sign} {name}")
    text = " ".join(parts)
    return text.removeprefix("+ ")


def angle_model(model: Model, basis: AngleBasis) -> AngleChange:
    """The model in the coordinates φ = B q of its angles and rates ω = C q̇r."""
    n = len(model.coordinates)
    rates = _rate_rows(model, basis)
    coords: list[Quantity] = []
    vels: list[Quantity] = []
    for b, row in enumerate(basis.rows):
        if basis.unit(b) == b:
            coords.append(model.coordinates[b])
            vels.append(model.velocities[b])
            continue
        what = _combination_name(model, row, False)
        tex = _combination_name(model, row, True)
        name = f"angle_{b}"
        coords.append(Quantity(name, "rad", what, tex, ca.SX.sym(name)))
        vels.append(
            Quantity(name + "_dot", "rad/s", f"rate of {what}", tex, ca.SX.sym(name + "_dot"))
        )
    phi = ca.vertcat(*[c.symbol for c in coords])
    phi_dot = ca.vertcat(*[v.symbol for v in vels])
    q_of_phi = combinations(basis.inverse, [phi[i] for i in range(n)])
    qd_of_phi = combinations(basis.inverse, [phi_dot[i] for i in range(n)])
    old = ca.vertcat(model.q(), model.q_dot())
    new = ca.vertcat(*q_of_phi, *qd_of_phi)

    def sub(e: ca.SX) -> ca.SX:
        return ca.substitute(ca.SX(e), old, new)

    qvs: list[Quantity] = []
    definitions: list[ca.SX] = []
    originals = [sub(d) for d in model.quasi_velocity_definitions]
    for r, row in enumerate(rates):
        if sum(map(abs, row)) == 1 and row[r] == 1:
            qvs.append(model.quasi_velocities[r])
            definitions.append(originals[r])
            continue
        name = f"rate_{r}"
        qvs.append(Quantity(name, "rad/s", f"rate {r}", name, ca.SX.sym(name)))
        definitions.append(sum((c * originals[j] for j, c in enumerate(row) if c), ca.SX(0)))
    inv_t = _transpose(basis.inverse)
    bodies = [
        dataclasses.replace(
            body,
            mass=sub(body.mass),
            position=sub(body.position),
            rotations=tuple((axis, sub(angle)) for axis, angle in body.rotations),
            inertia=(sub(body.inertia[0]), sub(body.inertia[1]), sub(body.inertia[2])),
        )
        for body in model.bodies
    ]
    e = model.input_matrix
    a = model.constraint_matrix
    changed = dataclasses.replace(
        model,
        coordinates=coords,
        velocities=vels,
        quasi_velocities=qvs,
        quasi_velocity_definitions=definitions,
        bodies=bodies,
        potentials=[(name, sub(u)) for name, u in model.potentials],
        dissipation_function=(
            None if model.dissipation_function is None else sub(model.dissipation_function)
        ),
        input_matrix=None if e is None else _left(inv_t, sub(e)),
        constraint_matrix=None if a is None else _right(sub(a), basis.inverse),
        rolling_discs=[],
        shapes=[],
    )
    return AngleChange(basis, rates, model, changed)
