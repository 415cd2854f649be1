"""twbr.identify against `twbr identify` on the record of docs/identification.md's worked
example: the same estimates, errors and diagnostics."""

import subprocess
from pathlib import Path

import numpy as np
import pytest

import twbr
from tests.conftest import Cli


def test_identify_equals_twbr_identify(cli: Cli, twbr_bin: Path, tmp_path: Path) -> None:
    subprocess.run(
        [
            str(twbr_bin),
            "simulate",
            "--model",
            "double_pendulum",
            "--init",
            "theta_1=1.0",
            "--init",
            "theta_2=-0.5",
            "--set",
            "m_2=1.3",
            "--t-end",
            "1.5",
            "--dt",
            "0.01",
            "--quiet",
            "--out",
            str(tmp_path),
        ],
        check=True,
    )
    csv = tmp_path / "double_pendulum.csv"
    want = cli(
        "identify",
        "--model",
        "double_pendulum",
        "--data",
        str(csv),
        "--estimate",
        "m_2,l_1",
        "--quiet",
    )
    m = twbr.Model("double_pendulum")
    x0 = [1.0, -0.5, 0.0, 0.0]
    sim = m.simulate(x0, params={"m_2": 1.3}, t_end=1.5, dt=0.01)
    columns = np.genfromtxt(csv, delimiter=",", names=True)
    record = {name: columns[name] for name in columns.dtype.names or ()}
    for rec in (sim, record):
        got = twbr.identify(m, rec, ["m_2", "l_1"])
        assert got.estimates == want["estimates"]
        assert got.unidentifiable == want["unidentifiable"]
        np.testing.assert_array_equal(got.correlation, want["correlation"])
        assert (got.residual_rms, got.samples, got.windows, got.iterations) == (
            want["residual_rms"],
            want["samples"],
            want["windows"],
            want["iterations"],
        )
        assert [(d["name"], d["verdict"], d["ljung_box"]) for d in got.diagnostics] == [
            (d["name"], d["verdict"], d["ljung_box"]) for d in want["diagnostics"]
        ]
    assert got.params[[p.name for p in m.parameters].index("m_2")] == got.estimates["m_2"]["value"]


def test_identify_refuses_bad_records() -> None:
    m = twbr.Model("rigid_twbr")
    t = np.arange(20) * 0.01
    with pytest.raises(ValueError, match=r"records\[0\]: missing input column 'tau_l'"):
        twbr.identify(m, {"t": t, "theta_b": np.zeros(20)}, ["m_b"])
    with pytest.raises(ValueError, match=r"unknown column 'pitch'"):
        twbr.identify(m, {"t": t, "tau_l": t, "tau_r": t, "pitch": t}, ["m_b"])
    with pytest.raises(ValueError, match="unknown parameter 'mass'"):
        twbr.identify(m, {"t": t, "tau_l": t, "tau_r": t, "theta_b": t}, ["mass"])
