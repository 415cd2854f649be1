"""Are `twbr identify`'s standard errors honest on data it did not produce? A Monte Carlo.

For each seed, an independent record (``independent_record``: Kane's equations, scipy's
DOP853, a discrete LQR designed with scipy, Gaussian noise) is identified by the ``twbr``
binary, and z = (estimate − truth) / std error is collected per parameter. With honest
standard errors z is standard normal: its standard deviation near 1, mean |z| near 0.80,
and |z| > 3 in about 0.3 % of the values.

    PYTHONPATH=derive derive/.venv/bin/python -m twbr_compare.identify_coverage \\
        --twbr target/debug/twbr --seeds 24 --rate 100 --sigma 1e-4 --seconds 6

prints one Markdown table row per parameter and a summary line (docs/identification.md,
"Honest standard errors"). A slow measurement (about 11 s per seed), not part of the
tests.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from .independent_record import record

PARAMETERS = ("k", "c", "j_b1yy", "j_b2yy")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--twbr", type=Path, required=True, help="the twbr binary")
    ap.add_argument("--seeds", type=int, default=24, help="number of records (seeds 1..N)")
    ap.add_argument("--rate", type=float, default=100.0, help="sample rate, Hz")
    ap.add_argument("--sigma", type=float, default=1e-4, help="noise σ on the angles, rad")
    ap.add_argument("--seconds", type=float, default=6.0, help="length of each record, s")
    a = ap.parse_args(argv)
    if a.seeds < 2 or not a.twbr.is_file():
        ap.error("--seeds must be at least 2 and --twbr an existing binary")
    z: dict[str, list[float]] = {n: [] for n in PARAMETERS}
    zr: dict[str, list[float]] = {n: [] for n in PARAMETERS}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, a.seeds + 1):
            csv = Path(tmp) / f"record-{seed}.csv"
            truth = record(a.rate, a.sigma, a.seconds, seed, 0.4, csv)["truth"]
            out = subprocess.run(
                [str(a.twbr), "identify", "--model", "flexible_twbr", "--data", str(csv)]
                + ["--estimate", "k,c,j_b1yy,j_b2yy,j_b1zz", "--quiet"],
                capture_output=True,
                text=True,
                check=True,
            )
            r = json.loads(out.stdout)
            for n in PARAMETERS:
                e = r["estimates"][n]
                z[n].append((e["value"] - truth[n]) / e["std_error"])
                zr[n].append((e["value"] - truth[n]) / e["robust_std_error"])
            print(f"seed {seed}: done", file=sys.stderr)
    print("| parameter | records | mean z | sd z | mean \\|z\\| | max \\|z\\| | sd z (robust) |")
    print("|---|---|---|---|---|---|---|")
    for n in PARAMETERS:
        v = z[n]
        print(
            f"| {n} | {len(v)} | {statistics.mean(v):+.2f} | {statistics.pstdev(v):.2f} "
            f"| {statistics.mean(map(abs, v)):.2f} | {max(map(abs, v)):.2f} "
            f"| {statistics.pstdev(zr[n]):.2f} |"
        )
    every = [abs(x) for n in PARAMETERS for x in z[n]]
    print(
        f"\nall {len(every)} values: mean |z| {statistics.mean(every):.2f} "
        f"(standard normal: {math.sqrt(2 / math.pi):.2f}), max {max(every):.2f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
