"""Cost of twbr's derivation against the number of trunk segments N.

``python -m twbr_compare.scale [--segments 1 2 4 8] [--timeout 600] [--shortening on|off]
[--out DIR]`` (with ``PYTHONPATH=derive``) derives each member ``segmented_twbr_n{N}`` of
derive/models/segmented_twbr.py with the pipeline (``twbr_derive.pipeline.derive``:
CasADi, shortening, self-checks, IR), each in a child process with a time limit, and prints
one JSON object per member on stdout:

    {"model": "segmented_twbr_n8", "n": 8, "seconds": 14.3, "operations": {...}}

with ``"seconds": null, "operations": null`` when the derivation did not finish within
``--timeout`` seconds. ``cargo xtask scale-report`` reads these lines for its table and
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

from twbr_compare.kane_compare import FAMILY, ROOT, bounded_call


def derive_member(n: int, shortening: bool, out: str | None) -> dict[str, Any]:
    """Derives segmented_twbr_n{n}; returns its time and operation counts."""
    from twbr_derive import pipeline
    from twbr_derive.irjson import dumps
    from twbr_derive.loader import load_file

    members = {ms.model.name: ms for ms in load_file(FAMILY, ROOT)}
    ms = members[f"segmented_twbr_n{n}"]
    t0 = time.perf_counter()
    d = pipeline.derive(ms.model, ms.path, ms.source, shorten=shortening)
    seconds = time.perf_counter() - t0
    if out is not None:
        path = Path(out) / f"{ms.model.name}.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(dumps(d.ir) + "\n", encoding="utf-8")
        tmp.replace(path)
    return {"seconds": seconds, "operations": d.operations}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twbr_compare.scale", description=__doc__)
    ap.add_argument("--segments", type=int, nargs="+", default=[1, 2, 4, 8], metavar="N")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per derivation")
    ap.add_argument("--shortening", choices=["on", "off"], default="on")
    ap.add_argument("--out", type=Path, help="folder for the members' IR files")
    args = ap.parse_args(argv)
    if args.timeout <= 0:
        print(f"error: --timeout must be positive, got {args.timeout}", file=sys.stderr)
        return 2
    bad = [n for n in args.segments if n not in (1, 2, 4, 8)]
    if bad:
        print(
            f"error: --segments: no member N = {bad[0]} (the family has 1, 2, 4, 8)",
            file=sys.stderr,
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
            row |= {"seconds": None, "operations": None}
            if status == "error":
                print(f"error: segmented_twbr_n{n}: {value}", file=sys.stderr)
                failed += 1
        print(json.dumps(row), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
