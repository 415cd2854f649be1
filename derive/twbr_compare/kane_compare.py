"""twbr against sympy.physics.mechanics (KanesMethod) on the N-segment trunk.

``python -m twbr_compare.kane_compare [--segments 1 2 4] [--timeout 120]`` (with
``PYTHONPATH=derive``) derives the model of derive/models/segmented_twbr.py once with twbr
(``twbr_derive.pipeline.derive``: CasADi, shortening, self-checks, IR) and once with Kane's
method (``twbr_compare.kane_reference``, built from the physical description — nothing of
twbr_derive is used on that side) and prints one table: both derivation times and both
operation counts.

* twbr's operation count is that of the IR's ``mass_matrix`` + ``forces`` +
  ``input_matrix`` tapes (after common-subexpression elimination), as ``cargo xtask regen``
  prints it;
* Kane's is sympy's ``count_ops`` of ``KanesMethod.mass_matrix`` + ``forcing`` (the dynamic
  equations of the independent speeds and the differentiated velocity constraints), the
  form a user of sympy.physics.mechanics gets.

Every derivation runs in a child process with a time limit (``--timeout`` s per derivation):
one that does not finish is reported as ``> T s`` and killed. ``--shortening off`` (or
``both``) times twbr with its shortening bypassed (``pipeline.derive(..., shorten=False)``):
the derivation and self-checks alone.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from twbr_compare.kane_reference import kane_model, kane_operation_count, segmented

ROOT = Path(__file__).resolve().parents[2]
FAMILY = ROOT / "derive" / "models" / "segmented_twbr.py"


# -- the two derivations, each in a child process with a time limit --------------------------


@dataclass(frozen=True)
class Measured:
    """One derivation: seconds and operation count, or None when it did not finish."""

    seconds: float | None
    operations: int | None
    error: str | None = None


def _twbr(n: int, shortening: bool) -> tuple[float, int]:
    from twbr_derive import pipeline
    from twbr_derive.loader import load_file

    members = {ms.model.name: ms for ms in load_file(FAMILY, ROOT)}
    ms = members[f"segmented_twbr_n{n}"]
    t0 = time.perf_counter()
    d = pipeline.derive(ms.model, ms.path, ms.source, shorten=shortening)
    seconds = time.perf_counter() - t0
    ops = d.operations
    return seconds, ops["mass_matrix"] + ops["forces"] + ops["input_matrix"]


def _kane(n: int) -> tuple[float, int]:
    km = kane_model(segmented(n))
    return km.seconds, kane_operation_count(km)


def _child(job: Callable[..., Any], args: tuple[Any, ...], pipe: Any) -> None:
    try:
        pipe.send(("ok", job(*args)))
    except Exception as e:  # noqa: BLE001 - any failure is one line of the report
        pipe.send(("error", f"{type(e).__name__}: {e}"))


def bounded_call(job: Callable[..., Any], args: tuple[Any, ...], timeout: float) -> tuple[str, Any]:
    """Runs ``job(*args)`` in a child process, killed after ``timeout`` seconds.

    Returns ("ok", result), ("error", message) or ("timeout", None).
    """
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(job, args, send), daemon=True)
    proc.start()
    send.close()
    try:
        ready = recv.poll(timeout)
        result: tuple[str, Any] = recv.recv() if ready else ("timeout", None)
    except EOFError:  # the child died without an answer (killed, out of memory)
        result = ("error", f"the child process ended with exit code {proc.exitcode}")
    if result[0] == "timeout":
        proc.kill()
    proc.join()
    return result


def bounded(
    job: Callable[..., tuple[float, int]], args: tuple[Any, ...], timeout: float
) -> Measured:
    """A derivation's (seconds, operations), measured in a child process with a time limit."""
    status, value = bounded_call(job, args, timeout)
    if status == "timeout":
        return Measured(None, None)
    if status == "error":
        return Measured(None, None, str(value))
    seconds, ops = value
    return Measured(float(seconds), int(ops))


def fmt_time(m: Measured, timeout: float) -> str:
    if m.error is not None:
        return "failed"
    return f"> {timeout:g} s" if m.seconds is None else f"{m.seconds:.2f} s"


def fmt_ops(m: Measured) -> str:
    return "–" if m.operations is None else str(m.operations)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m twbr_compare.kane_compare", description=__doc__)
    ap.add_argument("--segments", type=int, nargs="+", default=[1, 2, 4], metavar="N")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per derivation")
    ap.add_argument(
        "--shortening",
        choices=["on", "off", "both"],
        default="on",
        help="twbr with its shortening (on, the pipeline as it is), bypassed (off: "
        "the derivation alone), or both columns",
    )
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
    modes = {"on": [True], "off": [False], "both": [True, False]}[args.shortening]
    header = ["N"]
    for shortening in modes:
        tag = "" if shortening else ", no shortening"
        header += [f"twbr derive{tag}", f"twbr ops (m+f+SE){tag}"]
    header += ["Kane derive", "Kane count_ops (M+F)"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header), flush=True)
    errors = []
    for n in args.segments:
        runs = [bounded(_twbr, (n, shortening), args.timeout) for shortening in modes]
        runs.append(bounded(_kane, (n,), args.timeout))
        cells = [str(n)]
        for m in runs:
            cells += [fmt_time(m, args.timeout), fmt_ops(m)]
            if m.error:
                errors.append(f"N = {n}: {m.error}")
        print("| " + " | ".join(cells) + " |", flush=True)
    for e in errors:
        print(f"error: {e}", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
