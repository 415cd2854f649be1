"""Deriving several models at once: one forked process per core.

Each model's derivation is independent of the others and seeded by the model alone, so
the IR is the same whether its models are derived one after another or in parallel. The
models are loaded (their files' ``build()`` run) in the parent; forked workers inherit
:data:`TASKS` and send back only the results, which are plain data.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .loader import ModelSource
    from .pipeline import Derived

TASKS: list[tuple[ModelSource, list[str]]] = []
"""The models to derive: each with the names of all models its file builds."""


class WorkerDied(RuntimeError):
    """A derivation process ended without a result (killed, or crashed)."""


Failure = tuple[str, str, str]
"""A ModelError's (model, item, problem), the model named with its file."""


def derive_task(i: int) -> tuple[int, Derived | Failure]:
    """Derives ``TASKS[i]``: its result, or what its ModelError says."""
    from .model import ModelError
    from .pipeline import derive

    ms, names = TASKS[i]
    try:
        return i, derive(ms.model, ms.path, ms.source, names)
    except ModelError as e:
        return i, (f"{ms.path} ({e.model})", e.item, e.problem)


def cores() -> int:
    """The cores this process may run on (its affinity, not the host's count)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def derive_all(processes: int) -> dict[int, Derived | Failure]:
    """Derives every model of :data:`TASKS` on up to ``processes`` processes, the largest
    models first (so that the last one to finish is a small one); results by index. A
    worker that dies (killed for memory, a crash in CasADi) raises WorkerDied naming the
    model, instead of waiting for it forever."""
    order = sorted(range(len(TASKS)), key=lambda i: -len(TASKS[i][0].model.coordinates))
    if processes <= 1 or len(TASKS) <= 1:
        return dict(derive_task(i) for i in order)
    context = multiprocessing.get_context("fork")
    workers = min(processes, len(TASKS))
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = {pool.submit(derive_task, i): i for i in order}
        done: dict[int, Derived | Failure] = {}
        for future in as_completed(futures):
            try:
                i, result = future.result()
            except BrokenProcessPool as e:
                name = TASKS[futures[future]][0].model.name
                raise WorkerDied(
                    f"a derivation process died while deriving {name} (out of memory?); "
                    "run again with --jobs 1 to derive one model at a time"
                ) from e
            done[i] = result
        return done
