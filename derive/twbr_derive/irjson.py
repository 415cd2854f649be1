"""Deterministic, diff-friendly JSON for the IR: one tape instruction per line."""

from __future__ import annotations

import json
import math
from typing import Any


def _is_flat(v: Any) -> bool:
    return isinstance(v, list) and all(not isinstance(x, (list, dict)) for x in v)


def dumps(v: Any, indent: int = 0) -> str:
    pad, inner = "  " * indent, "  " * (indent + 1)
    if isinstance(v, dict):
        if not v:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {dumps(x, indent + 1)}" for k, x in v.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(v, list):
        if _is_flat(v):
            return json.dumps(v, ensure_ascii=False)
        items = [f"{inner}{dumps(x, indent + 1)}" for x in v]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    if isinstance(v, float) and not math.isfinite(v):
        raise ValueError("a non-finite number cannot enter the IR")
    return json.dumps(v, ensure_ascii=False)
