"""twbr.animate gives the page `twbr animate` writes for the same run, byte for byte."""

import subprocess
from pathlib import Path

import pytest

import twbr


def test_the_page_is_the_clis(twbr_bin: Path, tmp_path: Path) -> None:
    subprocess.run(
        [
            str(twbr_bin),
            "simulate",
            "--model",
            "rigid_twbr",
            "--init",
            "theta_b=0.3",
            "--t-end",
            "0.4",
            "--dt",
            "0.01",
            "--out",
            str(tmp_path),
            "--quiet",
        ],
        check=True,
    )
    csv = tmp_path / "rigid_twbr.csv"
    page = tmp_path / "page.html"
    subprocess.run(
        [str(twbr_bin), "animate", str(csv), "--out", str(page)],
        check=True,
        capture_output=True,
    )
    m = twbr.Model("rigid_twbr")
    x0 = [0.0] * m.nx
    x0[m.state_names.index("theta_b")] = 0.3
    a = twbr.animate(m, m.simulate(x0, t_end=0.4, dt=0.01), source=str(csv))
    assert a._repr_html_() == page.read_text()
    a.save(tmp_path / "ours.html")
    assert (tmp_path / "ours.html").read_text() == a.html
    assert a.gif(fps=10)[:6] == b"GIF89a"
    with pytest.raises(ValueError, match="one row per time"):
        twbr.animate(m, ([0.0, 0.1], [x0]))
