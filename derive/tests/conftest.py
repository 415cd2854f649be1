"""Test setup: the derive folder on sys.path, and the models built once per session."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

DERIVE = Path(__file__).resolve().parents[1]
ROOT = DERIVE.parent
if str(DERIVE) not in sys.path:
    sys.path.insert(0, str(DERIVE))

from twbr_derive.loader import ModelSource, load_file


@pytest.fixture(scope="session")
def flexible() -> ModelSource:
    return load_file(DERIVE / "models" / "flexible_twbr.py", ROOT)[0]


@pytest.fixture(scope="session")
def rigid() -> ModelSource:
    return load_file(DERIVE / "models" / "rigid_twbr.py", ROOT)[0]
