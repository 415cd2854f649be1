"""A user's script passes `mypy --strict` against the package's stubs (and a script that
misuses the package does not), and it runs."""

import subprocess
import sys
from pathlib import Path

import numpy as np

from tests.typed_usage import pitch_response

HERE = Path(__file__).resolve().parent

MISUSE = """\
import twbr

m = twbr.Model("rigid_twbr")
n: str = m.nx
a, b, c = m.linearize([0.0] * 9)
twbr.lqr(m, dt="0.01")
"""


def test_the_typed_script_passes_mypy_strict(tmp_path: Path) -> None:
    bad = tmp_path / "misuse.py"
    bad.write_text(MISUSE)
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--strict",
            "--no-incremental",
            "--follow-imports=silent",
            str(HERE / "typed_usage.py"),
            str(bad),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    errors = [line for line in out.stdout.splitlines() if ": error:" in line]
    assert not [e for e in errors if "typed_usage.py" in e], out.stdout
    assert len([e for e in errors if "misuse.py" in e]) == 3, out.stdout


def test_the_typed_script_runs() -> None:
    out = pitch_response("rigid_twbr", "theta_b", 0.02)
    assert out.shape == (3, 9) and np.all(np.isfinite(out))
