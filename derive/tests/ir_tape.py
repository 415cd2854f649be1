"""A reference interpreter of the IR's tapes, shared by the tests (independent of codegen)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from twbr_compare.bending import BINARY, UNARY

Array = npt.NDArray[np.float64]


class IrModel:
    """One IR document; its functions evaluated by running their tapes."""

    @classmethod
    def load(cls, path: Path) -> IrModel:
        with path.open(encoding="utf-8") as fh:
            return cls(json.load(fh))

    def __init__(self, doc: dict[str, Any]) -> None:
        self.doc = doc
        self.coordinates: list[str] = [c["name"] for c in self.doc["coordinates"]]
        self.quasi_velocities: list[str] = [c["name"] for c in self.doc["quasi_velocities"]]
        self.parameters: list[str] = [p["name"] for p in self.doc["parameters"]]
        self.defaults: Array = np.array([p["default"] for p in self.doc["parameters"]], float)
        self.functions: dict[str, dict[str, Any]] = {f["name"]: f for f in self.doc["functions"]}

    def evaluate(self, name: str, args: dict[str, Array]) -> dict[str, Array]:
        """Runs the tape of function ``name`` on the named argument vectors."""
        fn = self.functions[name]
        assert sorted(fn["arguments"]) == sorted(args), (name, fn["arguments"])
        values: list[float] = []
        for ins in fn["tape"]:
            op = ins[0]
            if op == "input":
                values.append(float(args[ins[1]][ins[2]]))
            elif op == "const":
                values.append(float(ins[1]))
            elif op in UNARY and len(ins) == 2:
                values.append(UNARY[op](values[ins[1]]))
            elif op in BINARY and len(ins) == 3:
                values.append(BINARY[op](values[ins[1]], values[ins[2]]))
            else:
                raise ValueError(f"{name}: unknown tape instruction {ins!r}")
        out: dict[str, Array] = {}
        for o in fn["outputs"]:
            mat = np.zeros((o["rows"], o["cols"]))
            for row, col, ref in o["entries"]:
                mat[row, col] = values[ref]
            out[o["name"]] = mat
        return out
