"""Cost of twbr's derivation against the number of trunk segments N (or of rods).

``python -m twbr_compare.scale [--segments 1 2 4 8 16 32] [--timeout 600]
[--shortening on|off] [--out DIR] [--family segmented|chain]
[--angles absolute|relative|both] [--table]`` (with ``PYTHONPATH=derive``) derives each member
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

``--angles relative`` derives ``build_segmented(N, angles="relative")`` instead (the
segments' pitches relative to the body below; ``bending_hz`` is then null), ``both`` each
convention in turn, every line then with ``"angles"``. ``--family chain`` derives the
planar chain of N rods of ``twbr_compare.chain`` (``bending_hz`` null). ``--table`` ends
with a Markdown table of the seconds and the operations (m + f + SE, and the
articulated-body recursion) per N and convention, for docs/regen.md.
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


def derive_member(
    n: int, shortening: bool, out: str | None, family: str = "segmented", angles: str = "absolute"
) -> dict[str, Any]:
    """Derives segmented_twbr_n{n} (or its relative-angle twin, or the chain of n rods);
    returns its time, operation counts and first bending frequency."""
    from twbr_derive import pipeline
    from twbr_derive.irjson import dumps
    from twbr_derive.loader import load_file

    if family == "chain":
        from twbr_compare import chain

        model = chain.build_chain(n, angles)
        path = Path(chain.__file__)
    else:
        load_file(FAMILY, ROOT)  # the family's module, as the regen loads it
        module = sys.modules[f"twbr_model_{FAMILY.stem}"]
        model = module.build_segmented(n, angles)
        path = FAMILY
    source = path.read_bytes()
    rel = path.relative_to(ROOT).as_posix()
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
        "bending_hz": (
            first_bending_frequency(d.ir, n)
            if family == "segmented" and angles == "absolute"
            else None
        ),
    }


def _table(rows: list[dict[str, Any]]) -> str:
    """The Markdown table of seconds and operations per N, absolute against relative."""

    def cell(row: dict[str, Any] | None, what: str) -> str:
        if row is None:
            return "–"
        if row["seconds"] is None:
            return "timeout"
        if what == "seconds":
            return f"{row['seconds']:.2f}"
        ops = row["operations"]
        equations = sum(ops.get(k, 0) for k in ("mass_matrix", "forces", "input_matrix"))
        return f"{equations} / {ops.get('forward_dynamics', 0)}"

    by = {(r["n"], r.get("angles", "absolute")): r for r in rows}
    lines = [
        "| N | absolute s | relative s | absolute ops | relative ops |",
        "|---:|---:|---:|---:|---:|",
    ]
    for n in sorted({r["n"] for r in rows}):
        a, b = by.get((n, "absolute")), by.get((n, "relative"))
        lines.append(
            f"| {n} | {cell(a, 'seconds')} | {cell(b, 'seconds')} | {cell(a, 'ops')} "
            f"| {cell(b, 'ops')} |"
        )
    return "\n".join(lines)


def _name(family: str, n: int, angles: str) -> str:
    if family == "chain":
        return f"chain_{angles}_n{n}"
    return f"segmented_twbr_relative_n{n}" if angles == "relative" else f"segmented_twbr_n{n}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twbr_compare.scale", description=__doc__)
    ap.add_argument("--segments", type=int, nargs="+", default=DEFAULT_SEGMENTS, metavar="N")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per derivation")
    ap.add_argument("--shortening", choices=["on", "off"], default="on")
    ap.add_argument("--out", type=Path, help="folder for the members' IR files")
    ap.add_argument("--family", choices=["segmented", "chain"], default="segmented")
    ap.add_argument("--angles", choices=["absolute", "relative", "both"], default="absolute")
    ap.add_argument("--table", action="store_true", help="end with a Markdown table")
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
    conventions = ["absolute", "relative"] if args.angles == "both" else [args.angles]
    failed = 0
    rows = []
    for n in args.segments:
        for angles in conventions:
            status, value = bounded_call(
                derive_member,
                (n, args.shortening == "on", out, args.family, angles),
                args.timeout,
            )
            name = _name(args.family, n, angles)
            row: dict[str, Any] = {"model": name, "n": n}
            if args.angles != "absolute" or args.family != "segmented":
                row["angles"] = angles
            if status == "ok":
                row |= value
            else:
                row |= {"seconds": None, "operations": None, "bending_hz": None}
                if status == "error":
                    print(f"error: {name}: {value}", file=sys.stderr)
                    failed += 1
            rows.append(row)
            print(json.dumps(row), flush=True)
    if args.table:
        print(_table(rows))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
