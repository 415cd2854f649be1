"""twbr's targets that read the committed IR in Python: the CasADi export.

``python -m twbr_export casadi --model NAME --out FILE.casadi`` rebuilds a model's IR tapes
(``crates/twbr-model/ir/NAME.json``, the shortened, checked equations; nothing is derived
again) as CasADi SX functions and saves them with ``casadi.Function.save``; a user loads
them with ``casadi.Function.load``. See docs/optimal-control.md.
"""

from twbr_export.casadi_export import (
    FUNCTIONS,
    Export,
    ExportError,
    build,
    load_ir,
    operation_count,
    operation_count_ir,
    repository_ir_dir,
)

__all__ = [
    "FUNCTIONS",
    "Export",
    "ExportError",
    "build",
    "load_ir",
    "operation_count",
    "operation_count_ir",
    "repository_ir_dir",
]
