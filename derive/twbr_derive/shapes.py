"""Principal inertias of simple solids, for documented default parameters (7)."""

from __future__ import annotations


def solid_cuboid(mass: float, depth: float, width: float, height: float) -> tuple[float, ...]:
    """(Jxx, Jyy, Jzz) of a solid cuboid about its centroid: depth along x, width along y,
    height along z."""
    return (
        mass * (width**2 + height**2) / 12,
        mass * (depth**2 + height**2) / 12,
        mass * (depth**2 + width**2) / 12,
    )


def solid_disc(mass: float, radius: float) -> tuple[float, ...]:
    """(Jxx, Jyy, Jzz) of a thin solid disc whose axle is the y axis."""
    return (mass * radius**2 / 4, mass * radius**2 / 2, mass * radius**2 / 4)
