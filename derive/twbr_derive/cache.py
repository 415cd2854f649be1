"""Which models must be derived again: content hashes recorded in each IR file.

Every IR file records

* ``model.source_sha256``: SHA-256 of its model file;
* ``generator.derive_sha256``: SHA-256 of the derive package's manifest, the lines
  ``<sha256>  <path>`` (as ``sha256sum`` prints them, sorted by path) of every file under
  ``derive/twbr_derive/``, of ``derive/requirements.txt`` and of the helper modules
  ``derive/models/_*.py`` that model files may import (hidden files, ``__pycache__`` and
  ``*.pyc`` excluded);
* ``generator.models_from_source``: the names of all models its model file builds;
* ``generator.ir_sha256``: SHA-256 of the IR text itself with this value written as 64
  zeros, so an IR file edited by hand is noticed.

A model file is *fresh* when the IR of each model it built is there, and every one of them
records the file's current hash, the current package hash, the current IR version and an
intact ``ir_sha256``. Only stale files are loaded and derived; fresh ones keep their IR
byte for byte. This module imports nothing heavy (no CasADi), so a check that finds every
file fresh takes a fraction of a second.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

IR_VERSION = 1
"""The version of the IR this package writes (``ir_version``)."""

DERIVE_DIR = Path(__file__).resolve().parents[1]
"""The ``derive`` folder this package was loaded from."""

_ZERO = "0" * 64
_SEAL = re.compile(r'("ir_sha256": ")([0-9a-f]{64})(")')


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def package_files(derive_dir: Path = DERIVE_DIR) -> list[Path]:
    """The files whose contents every derivation depends on, sorted by path."""
    files = [derive_dir / "requirements.txt"]
    for p in (derive_dir / "twbr_derive").rglob("*"):
        rel = p.relative_to(derive_dir).parts
        hidden = any(x.startswith(".") or x == "__pycache__" for x in rel)
        if p.is_file() and not hidden and p.suffix != ".pyc":
            files.append(p)
    files.extend(p for p in (derive_dir / "models").glob("_*.py") if p.is_file())
    return sorted(files, key=lambda p: p.relative_to(derive_dir.parent).as_posix())


def package_manifest(derive_dir: Path = DERIVE_DIR) -> str:
    """``sha256sum``-style lines of the package files, paths relative to the repository."""
    return "".join(
        f"{sha256(p.read_bytes())}  {p.relative_to(derive_dir.parent).as_posix()}\n"
        for p in package_files(derive_dir)
    )


def package_sha256(derive_dir: Path = DERIVE_DIR) -> str:
    """SHA-256 of :func:`package_manifest`."""
    return sha256(package_manifest(derive_dir).encode())


def model_files(models_dir: Path) -> list[Path]:
    """The model files of a folder: ``*.py`` not starting with ``_``, in name order."""
    return sorted(p for p in models_dir.glob("*.py") if not p.name.startswith("_"))


def seal(text: str) -> str:
    """The IR text with its ``ir_sha256`` (written as zeros) set to the text's hash."""
    if text.count(_ZERO) != 1 or not _SEAL.search(text):
        raise ValueError("the IR text must hold exactly one zeroed ir_sha256")
    return text.replace(_ZERO, sha256(text.encode()), 1)


def intact(text: str) -> bool:
    """True when the text's ``ir_sha256`` is the hash of the text with it zeroed."""
    m = _SEAL.search(text)
    if m is None:
        return False
    zeroed = text[: m.start(2)] + _ZERO + text[m.end(2) :]
    return m.group(2) == sha256(zeroed.encode())


@dataclass(frozen=True)
class Committed:
    """An IR file found in the output folder: its text and the head of its document
    (:func:`head`)."""

    path: Path
    text: str
    ir: dict[str, Any]


_SIZES = ',\n  "sizes": '


def head(text: str) -> dict[str, Any]:
    """The IR document's fields before ``sizes`` (``ir_version``, ``model``, ``generator``:
    all that :func:`fresh` reads), without parsing its tapes; the whole document when it is
    not laid out as ``irjson.dumps`` writes it."""
    end = text.find(_SIZES)
    if end > 0:
        try:
            doc = json.loads(text[:end] + "\n}")
            if isinstance(doc, dict) and "model" in doc and "generator" in doc:
                return doc
        except ValueError:
            pass
    doc = json.loads(text)
    if not isinstance(doc, dict):
        raise TypeError("an IR document is a JSON object")
    return doc


def committed(ir_dir: Path) -> dict[str, list[Committed]]:
    """The readable IR files of a folder, by the model source they name."""
    out: dict[str, list[Committed]] = {}
    if not ir_dir.is_dir():
        return out
    for p in sorted(ir_dir.glob("*.json")):
        text = p.read_text(encoding="utf-8")
        try:
            ir = head(text)
            source = ir["model"]["source"]
        except (ValueError, KeyError, TypeError):
            continue  # unreadable: never reused, so it is derived again or reported
        if isinstance(source, str):
            out.setdefault(source, []).append(Committed(p, text, ir))
    return out


def fresh(irs: list[Committed], source_bytes: bytes, package: str, ir_version: int) -> bool:
    """True when these IR files are exactly what deriving their model file would give."""
    if not irs:
        return False
    names = sorted(c.ir["model"].get("name", "") for c in irs)
    for c in irs:
        gen = c.ir.get("generator", {})
        if not (
            c.ir.get("ir_version") == ir_version
            and c.path.stem == c.ir["model"].get("name")
            and c.ir["model"].get("source_sha256") == sha256(source_bytes)
            and gen.get("derive_sha256") == package
            and sorted(gen.get("models_from_source", [])) == names
            and intact(c.text)
        ):
            return False
    return True
