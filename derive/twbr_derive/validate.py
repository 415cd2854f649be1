"""Structural checks of a model declaration, before anything is derived.

The checks only read the model; building A(q) from rolling discs is the pipeline's next
step (:mod:`twbr_derive.contact`), after which :func:`check_quasi_velocity_count` checks
k = n − r."""

from __future__ import annotations

import casadi as ca

from .model import Model, ModelError, equation_problem


def _free_names(expr: ca.SX) -> set[str]:
    return {str(s) for s in ca.symvar(ca.SX(expr))}


def _check_uses(model: Model, item: str, expr: ca.SX, allowed: set[str]) -> None:
    unknown = sorted(_free_names(expr) - allowed)
    if unknown:
        raise ModelError(
            model.name,
            item,
            f"uses {', '.join(unknown)}, which is not declared (or not allowed here)",
        )


def validate(model: Model) -> None:
    """Raises :class:`ModelError` naming the item when the declaration is inconsistent.

    Reads the model and changes nothing. The number of quasi-velocities is checked by
    :func:`check_quasi_velocity_count` once A is known (typed, or from rolling discs)."""
    n, _, m, _ = model.sizes()
    if n == 0:
        raise ModelError(model.name, "coordinates", "no generalized coordinates declared")
    if not model.bodies:
        raise ModelError(model.name, "bodies", "no rigid bodies declared")
    params = {p.name for p in model.parameters}
    coords = {c.name for c in model.coordinates}
    vels = {v.name for v in model.velocities}
    geometric = params | coords
    for b in model.bodies:
        item = f"body {b.name}"
        _check_uses(model, f"{item} mass", b.mass, params)
        _check_uses(model, f"{item} position", b.position, geometric)
        for axis, angle in b.rotations:
            _check_uses(model, f"{item} rotation about {axis}", angle, geometric)
        for name, j in zip(("Jxx", "Jyy", "Jzz"), b.inertia):
            _check_uses(model, f"{item} inertia {name}", j, params)
    for name, u in model.potentials:
        _check_uses(model, f"potential {name}", u, geometric)
    if model.gravity_accel is not None:
        _check_uses(model, "gravity", model.gravity_accel, params)
    if model.dissipation_function is not None:
        _check_uses(model, "dissipation D", model.dissipation_function, geometric | vels)
    if model.input_matrix is None and m:
        names = ", ".join(i.name for i in model.inputs)
        raise ModelError(model.name, "input map E", f"not declared, but {m} inputs are ({names})")
    e = model.e()  # n×0 without inputs
    if e.shape != (n, m):
        raise ModelError(model.name, "input map E", f"must be n×m = {n}×{m}, got {e.shape}")
    _check_uses(model, "input map E", e, geometric)
    for disc in model.rolling_discs:
        _check_uses(model, f"rolling_disc {disc.body} radius", disc.radius, params)
    if model.constraint_matrix is not None:
        a = model.constraint_matrix
        if a.shape[1] != n:
            raise ModelError(model.name, "constraints A", f"must be r×n = r×{n}, got {a.shape}")
        _check_uses(model, "constraints A", a, geometric)
    _check_quasi_definitions(model, geometric | vels)
    for function, numbers in model.equation_numbers.items():
        problem = equation_problem(function, numbers)
        if problem is not None:
            raise ModelError(model.name, "equations", problem)


def check_quasi_velocity_count(model: Model) -> None:
    """k = n − r: as many quasi-velocities as the constraints A (r×n) leave independent."""
    n, k, _, _ = model.sizes()
    r = 0 if model.constraint_matrix is None else model.constraint_matrix.shape[0]
    if k != n - r:
        raise ModelError(
            model.name,
            "quasi-velocities",
            f"{k} declared, but n − r = {n} − {r} = {n - r} are independent",
        )


def _check_quasi_definitions(model: Model, allowed: set[str]) -> None:
    qd = model.q_dot()
    for qv, d in zip(model.quasi_velocities, model.quasi_velocity_definitions):
        item = f"quasi-velocity {qv.name}"
        if d.shape != (1, 1):
            raise ModelError(model.name, item, "definition must be a scalar")
        _check_uses(model, item, d, allowed)
        if ca.depends_on(ca.jacobian(d, qd), qd):
            raise ModelError(model.name, item, "definition must be linear in the velocities q̇")
