"""The trunk's first bending frequency (twbr_compare.bending) from the committed IR."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from typing import Any

import pytest

from twbr_compare.bending import first_bending_frequency, trunk_frequencies

ROOT = Path(__file__).resolve().parents[2]


def _ir(n: int) -> dict[str, Any]:
    path = ROOT / "crates/twbr-model/ir" / f"segmented_twbr_n{n}.json"
    with path.open(encoding="utf-8") as fh:
        doc: dict[str, Any] = json.load(fh)
    return doc


def test_n1_is_the_waist_spring_against_the_trunk_about_the_waist() -> None:
    """N = 1, chassis held: one pitch, ω² = (k − M g H/2) / (J_yy + M (H/2)²) (Table 1)."""
    m, h, k, g, depth = 10.0, 0.25, 25.0, 9.8, 0.1
    j_yy = m * (depth**2 + h**2) / 12  # solid cuboid about its centroid
    omega = math.sqrt((k - m * g * h / 2) / (j_yy + m * (h / 2) ** 2))
    assert first_bending_frequency(_ir(1), 1) == pytest.approx(omega / (2 * math.pi), rel=1e-12)


def test_frequencies_of_n2_are_n2_of_them_ascending() -> None:
    f = trunk_frequencies(_ir(2), 2)
    assert f.shape == (2,) and 0 < f[0] < f[1]


def test_first_bending_frequency_rises_and_settles_with_n() -> None:
    """More segments, a stiffer discretisation of the same beam: the first frequency rises
    and each doubling of N changes it less than the one before."""
    f = [first_bending_frequency(_ir(n), n) for n in (1, 2, 4, 8, 16)]  # the generated members
    steps = [b - a for a, b in itertools.pairwise(f)]
    assert all(s > 0 for s in steps), f
    assert all(b < a for a, b in itertools.pairwise(steps)), f
