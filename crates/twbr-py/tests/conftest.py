"""Fixtures of the package's tests: the twbr command line whose JSON the binding must
reproduce, and a seeded random generator."""

import json
import os
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]

Cli = Callable[..., Any]


def _binary() -> Path:
    """`TWBR_BIN`, else the dev build's `target/debug/twbr` (built when missing)."""
    given = os.environ.get("TWBR_BIN")
    if given:
        return Path(given)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    binary = target / "debug" / "twbr"
    if not binary.exists():
        subprocess.run(
            ["cargo", "build", "--quiet", "-p", "twbr-cli", "--bin", "twbr"],
            cwd=ROOT,
            check=True,
        )
    return binary


@pytest.fixture(scope="session")
def twbr_bin() -> Path:
    return _binary()


@pytest.fixture(scope="session")
def cli(twbr_bin: Path) -> Cli:
    """Runs `twbr ARGS` and returns its JSON (one value, or a list for several lines)."""

    def run(*args: str, stdin: str | None = None, lines: bool = False) -> Any:
        out = subprocess.run(
            [str(twbr_bin), *args],
            input=stdin,
            capture_output=True,
            text=True,
            check=False,
        )
        assert out.returncode == 0, out.stderr
        if lines:
            return [json.loads(line) for line in out.stdout.splitlines() if line.strip()]
        return json.loads(out.stdout)

    return run


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(29)
