"""Cost of twbr's derivation against the number of trunk segments N.

``python -m twbr_compare.scale [--segments 1 2 4 8 16 32] [--timeout 600]
[--shortening on|off] [--out DIR]`` (with ``PYTHONPATH=derive``) derives each member
``segmented_twbr_n{N}`` (``build_segmented(N)`` of derive/models/segmented_twbr.py, any
N ≥ 1, generated in the crate or not) with the pipeline (``twbr_derive.pipeline.derive``:
CasADi, shortening, self-checks, IR), each in a child process with a time limit, and prints
one JSON object per member on stdout:

    {"model": "segmented_twbr_n8", "n": 8, "seconds": 14.3, "operations": {...},
     "bending_hz": 2.82}

with ``"seconds": null, "operations": null, "bending_hz": null`` when the derivation did not
finish within ``--timeout`` seconds. ``bending_hz`` is the trunk's first bending frequency
from the derived IR (``twbr_compare.bending``: upright, chassis and wheels held). ``cargo xtask scale-report`` reads these lines for its table and
plot. ``--shortening off`` bypasses the shortening (``pipeline.derive(..., shorten=False)``),
a development measurement of the derivation without it. ``--out DIR`` also writes each
derived member's IR to ``DIR/<model>.json`` (as ``python -m twbr_derive`` does).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from twbr_compare.bending import first_bending_frequency
from twbr_compare.kane_compare import FAMILY, ROOT, bounded_call

DEFAULT_SEGMENTS = [1, 2, 4, 8, 16, 32]


def derive_member(n: int, shortening: bool, out: str | None) -> dict[str, Any]:
    """Derives segmented_twbr_n{n}; returns its time, operation counts and first bending
    frequency."""
    from twbr_derive import pipeline
    from twbr_derive.irjson import dumps
    from twbr_derive.loader import load_file

    load_file(FAMILY, ROOT)  # the family's module, as the regen loads it
    family = sys.modules[f"twbr_model_{FAMILY.stem}"]
    model = family.build_segmented(n)
    source = FAMILY.read_bytes()
    rel = FAMILY.relative_to(ROOT).as_posix()
    t0 = time.perf_counter()
    d = pipeline.derive(model, rel, source, shorten=shortening)
    seconds = time.perf_counter() - t0
    if out is not None:
        path = Path(out) / f"{model.name}.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(dumps(d.ir) + "\n", encoding="utf-8")
        tmp.replace(path)
    return {
        "seconds": seconds,
        "operations": d.operations,
        "bending_hz": first_bending_frequency(d.ir, n),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twbr_compare.scale", description=__doc__)
    ap.add_argument("--segments", type=int, nargs="+", default=DEFAULT_SEGMENTS, metavar="N")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per derivation")
    ap.add_argument("--shortening", choices=["on", "off"], default="on")
    ap.add_argument("--out", type=Path, help="folder for the members' IR files")
    args = ap.parse_args(argv)
    if args.timeout <= 0:
        print(f"error: --timeout must be positive, got {args.timeout}", file=sys.stderr)
        return 2
    bad = [n for n in args.segments if n < 1]
    if bad:
        print(
            f"error: --segments: N = {bad[0]}: a trunk needs at least one segment", file=sys.stderr
        )
        return 2
    if args.out is not None and not args.out.is_dir():
        print(f"error: --out {args.out}: not a folder", file=sys.stderr)
        return 2
    out = None if args.out is None else str(args.out)
    failed = 0
    for n in args.segments:
        status, value = bounded_call(derive_member, (n, args.shortening == "on", out), args.timeout)
        row: dict[str, Any] = {"model": f"segmented_twbr_n{n}", "n": n}
        if status == "ok":
            row |= value
        else:
            row |= {"seconds": None, "operations": None, "bending_hz": None}
            if status == "error":
                print(f"error: segmented_twbr_n{n}: {value}", file=sys.stderr)
                failed += 1
        print(json.dumps(row), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
