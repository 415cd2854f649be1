"""twbr from Python: every generated model of twbr as numpy functions, the simulator, the
control designs and the 3-D animation page.

A thin binding over twbr's Rust crates (the same ``DynModel``, simulator and control code
the ``twbr`` command runs): batched by shape, the GIL released, large batches on all
cores. Guide: docs/python.md.

>>> import twbr
>>> m = twbr.Model("double_pendulum")
>>> m.mass_matrix([0.0, 0.0]).shape
(2, 2)
"""

from twbr._twbr import (
    Animation,
    Identification,
    Kalman,
    Lqr,
    Model,
    ModelError,
    Parameter,
    Simulation,
    Symbol,
    Trim,
    animate,
    identify,
    kalman,
    lqr,
    models,
    threads,
    trim,
)

__all__ = [
    "Animation",
    "Identification",
    "Kalman",
    "Lqr",
    "Model",
    "ModelError",
    "Parameter",
    "Simulation",
    "Symbol",
    "Trim",
    "animate",
    "identify",
    "kalman",
    "lqr",
    "models",
    "threads",
    "trim",
]
