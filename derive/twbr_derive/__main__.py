"""``python -m twbr_derive``: derive the models of a folder and write one IR file each.

With ``--reuse DIR`` (what ``cargo xtask regen`` passes, DIR the committed IR), a model file
whose IR in DIR records its current hash and the current derive package hash (cache.py) is
not loaded again: its IR files are copied unchanged. Every other model file is derived.

Writes nothing unless every model derives and passes its self-checks. Exit code 2 and one
``error:`` line naming the model file and item when a model is wrong.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from . import cache

if TYPE_CHECKING:
    from .loader import ModelSource
    from .pipeline import Derived


def _derive_stale(
    stale: list[Path], root: Path, taken: dict[str, str], processes: int
) -> list[tuple[ModelSource, Derived]]:
    """Loads the stale model files, then derives their models on ``processes`` processes
    (jobs.py). Raises ModelError naming file and item."""
    from . import jobs
    from .loader import load_file
    from .model import ModelError

    tasks = jobs.TASKS
    tasks.clear()
    for path in stale:
        sources = load_file(path, root)
        names = [ms.model.name for ms in sources]
        for ms in sources:
            if ms.model.name in taken:
                raise ModelError(
                    ms.path,
                    "name",
                    f"model {ms.model.name} is also defined in {taken[ms.model.name]}",
                )
            taken[ms.model.name] = ms.path
            tasks.append((ms, names))
    done = jobs.derive_all(processes)
    results = []
    for i, (ms, _) in enumerate(tasks):
        d = done[i]
        if isinstance(d, tuple):
            raise ModelError(*d)
        results.append((ms, d))
    return results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="twbr_derive", description=__doc__)
    ap.add_argument("--models", type=Path, required=True, help="folder of model files")
    ap.add_argument("--out", type=Path, required=True, help="folder for <model>.json IR files")
    ap.add_argument("--root", type=Path, default=Path.cwd(), help="repository root")
    ap.add_argument(
        "--reuse",
        type=Path,
        help="folder of existing IR: copy the IR of unchanged model files instead of deriving",
    )
    ap.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="processes deriving stale models in parallel (default: one per core)",
    )
    args = ap.parse_args(argv)
    if args.jobs is None:
        from .jobs import cores

        args.jobs = cores()
    if args.jobs < 1:
        print(f"error: --jobs {args.jobs}: must be at least 1", file=sys.stderr)
        return 2
    files = cache.model_files(args.models)
    if not files:
        print(f"error: model {args.models}: folder: contains no model files", file=sys.stderr)
        return 2
    existing = cache.committed(args.reuse) if args.reuse is not None else {}
    package = cache.package_sha256() if existing else ""
    reused: list[tuple[str, cache.Committed]] = []
    stale: list[Path] = []
    taken: dict[str, str] = {}
    for path in files:
        rel = path.resolve().relative_to(args.root.resolve()).as_posix()
        irs = existing.get(rel, [])
        if cache.fresh(irs, path.read_bytes(), package, cache.IR_VERSION):
            for ir in irs:
                reused.append((rel, ir))
                taken[ir.ir["model"]["name"]] = rel
        else:
            stale.append(path)
    results: list[tuple[ModelSource, Derived]] = []
    if stale:
        from . import jobs
        from .model import ModelError

        try:
            results = _derive_stale(stale, args.root, taken, args.jobs)
        except ModelError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        except jobs.WorkerDied as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
    from .irjson import dumps

    args.out.mkdir(parents=True, exist_ok=True)
    for rel, old in reused:
        (args.out / old.path.name).write_text(old.text, encoding="utf-8")
        print(
            f"unchanged {old.ir['model']['name']} from {rel}: IR reused (model file and derive package unchanged)"
        )
    for ms, d in results:
        text = cache.seal(dumps(d.ir) + "\n")
        (args.out / f"{ms.model.name}.json").write_text(text, encoding="utf-8")
        c = d.checks
        ops = ", ".join(f"{k} {v}" for k, v in d.operations.items())
        print(
            f"derived {ms.model.name} from {ms.path} in {d.seconds:.2f} s; operations: {ops}; "
            f"self-checks over {c.samples} samples: {c.summary()}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
