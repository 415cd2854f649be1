"""Structural checks of a model declaration, before anything is derived."""

from __future__ import annotations

import casadi as ca

from .model import Model, ModelError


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
    """Raises :class:`ModelError` naming the item when the declaration is inconsistent."""
    n, k, m, _ = model.sizes()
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
    if model.input_matrix is None:
        raise ModelError(model.name, "input map E", "not declared")
    if model.input_matrix.shape != (n, m):
        raise ModelError(
            model.name, "input map E", f"must be n×m = {n}×{m}, got {model.input_matrix.shape}"
        )
    _check_uses(model, "input map E", model.input_matrix, geometric)
    if model.constraint_matrix is not None:
        a = model.constraint_matrix
        r = a.shape[0]
        if a.shape[1] != n:
            raise ModelError(model.name, "constraints A", f"must be r×n = r×{n}, got {a.shape}")
        _check_uses(model, "constraints A", a, geometric)
    else:
        r = 0
    if k != n - r:
        raise ModelError(
            model.name,
            "quasi-velocities",
            f"{k} declared, but n − r = {n} − {r} = {n - r} are independent",
        )
    qd = model.q_dot()
    for qv, d in zip(model.quasi_velocities, model.quasi_velocity_definitions):
        item = f"quasi-velocity {qv.name}"
        if d.shape != (1, 1):
            raise ModelError(model.name, item, "definition must be a scalar")
        _check_uses(model, item, d, geometric | vels)
        if ca.depends_on(ca.jacobian(d, qd), qd):
            raise ModelError(model.name, item, "definition must be linear in the velocities q̇")
