"""Deriving several models at once: one forked process per core.

Each model's derivation is independent of the others and seeded by the model alone, so
the IR is the same whether its models are derived one after another or in parallel. The
models are loaded (their files' ``build()`` run) in the parent; forked workers inherit
:data:`TASKS` and send back only the results, which are plain data.
"""

from __future__ import annotations

import multiprocessing
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .loader import ModelSource
    from .pipeline import Derived

TASKS: list[tuple[ModelSource, list[str]]] = []
"""The models to derive: each with the names of all models its file builds."""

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


def derive_all(processes: int) -> dict[int, Derived | Failure]:
    """Derives every model of :data:`TASKS` on up to ``processes`` processes, the largest
    models first (so that the last one to finish is a small one); results by index."""
    order = sorted(range(len(TASKS)), key=lambda i: -len(TASKS[i][0].model.coordinates))
    if processes > 1 and len(TASKS) > 1:
        with multiprocessing.get_context("fork").Pool(min(processes, len(TASKS))) as pool:
            return dict(pool.imap_unordered(derive_task, order))
    return dict(derive_task(i) for i in order)
