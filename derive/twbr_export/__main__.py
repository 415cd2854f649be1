"""``python -m twbr_export casadi --model NAME --out FILE.casadi``: a model's CasADi functions.

One function per file (``casadi.Function.save``): ``--function NAME`` (default
``state_derivative``), or ``--function all`` with ``--out DIR``, which writes
``DIR/<function>.casadi`` for every function. A mistake prints one line ``error: …`` on
stderr, exits with code 2 and writes nothing; files are written to a temporary name and
renamed, so a failed export leaves no half-written file.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, NoReturn

from twbr_export.casadi_export import FUNCTIONS, ExportError, build, load_ir, operation_count


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2)."""

    def error(self, message: str) -> NoReturn:
        raise ExportError(message)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m twbr_export", description=__doc__)
    sub = parser.add_subparsers(dest="target", required=True, parser_class=_Parser)
    c = sub.add_parser("casadi", help="save a model's CasADi functions (Function.save)")
    c.add_argument("--model", required=True, help="model name (crates/twbr-model/ir/NAME.json)")
    c.add_argument(
        "--out", required=True, type=Path, help="FILE.casadi, or DIR with --function all"
    )
    c.add_argument(
        "--function",
        default="state_derivative",
        choices=[*FUNCTIONS, "all"],
        help="which function to save [default: state_derivative]",
    )
    c.add_argument(
        "--solve",
        default="auto",
        choices=["auto", "cholesky", "recursion"],
        help="q̈r by an unrolled LDLᵀ of m or the IR's forward_dynamics [default: the cheaper]",
    )
    c.add_argument("--ir", type=Path, default=None, help="IR folder [default: the repository's]")
    c.add_argument("--quiet", action="store_true", help="no summary line on stdout")
    return parser


def _targets(out: Path, function: str) -> list[tuple[str, Path]]:
    """(function, file) pairs to write; checks the paths before anything is built."""
    if function == "all":
        if out.exists() and not out.is_dir():
            raise ExportError(f"--out {out}: --function all needs a directory, this is a file")
        if not out.parent.is_dir():
            raise ExportError(f"--out {out}: the folder {out.parent} does not exist")
        return [(name, out / f"{name}.casadi") for name in FUNCTIONS]
    if out.is_dir():
        raise ExportError(f"--out {out}: is a directory; give FILE.casadi")
    if not out.parent.is_dir():
        raise ExportError(f"--out {out}: the folder {out.parent} does not exist")
    return [(function, out)]


def _save_all(files: list[tuple[str, Path]], functions: dict[str, Any]) -> None:
    """Saves every function to a temporary file next to its target, then renames them all;
    on any failure the temporary files are removed and no target changes."""
    staged: list[tuple[Path, Path]] = []
    created = [p for p in {t.parent for _, t in files} if not p.exists()]
    try:
        for name, target in files:
            target.parent.mkdir(parents=False, exist_ok=True)
            fd, name_tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
            os.close(fd)
            staged.append((Path(name_tmp), target))
            os.chmod(name_tmp, 0o644)  # mkstemp's 0600 is for secrets, not for a model
            functions[name].save(name_tmp)
        for tmp, final in staged:
            os.replace(tmp, final)
    except (OSError, RuntimeError) as e:
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)
        for folder in created:
            folder.rmdir()
        raise ExportError(f"--out: cannot write: {e}".splitlines()[0]) from e


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
        files = _targets(args.out, args.function)
        start = time.perf_counter()
        export = build(load_ir(args.model, args.ir), solve=args.solve)
        _save_all(files, dict(export.functions))
        seconds = time.perf_counter() - start
    except ExportError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not args.quiet:
        counts = ", ".join(
            f"{name} {operation_count(export.functions[name])}"
            for name, _ in files
            if name != "default_parameters"
        )
        written = ", ".join(str(p) for _, p in files)
        print(
            f"{export.model}: wrote {written} in {seconds:.2f} s "
            f"(q̈r by {export.solve}; operations: {counts})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
