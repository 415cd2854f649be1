"""FMPy's view of an FMU written by `twbr export fmu`, for tests/tests/fmu_export.rs.

Reads one JSON request on stdin and prints one JSON object:

- ``validate``: the FMU path; the answer has ``problems``, fmpy.validate_fmu's list;
- ``runs``: simulations, each ``{"fmi_type": "ModelExchange" | "CoSimulation",
  "start_values": {...}, "stop_time", "output_interval", "relative_tolerance",
  "outputs": [...]}``; the answer has one ``{"time": [...], NAME: [...]}`` per run, or
  ``{"error": "..."}`` when FMPy raised;
- ``time_steps``: a number n of Co-Simulation steps of ``output_interval`` to time; the
  answer has ``step_seconds``, the best of five runs of n steps, per step;
- ``refuse``, ``refuse_state`` and ``refuse_pd``: ``{"name": value}`` (a number, or a string such as
  "NaN") set through fmi3SetFloat64 after instantiation, then initialization and one step;
  the answer has ``refused``, whether the FMU returned an error status, and ``log``, its
  messages.

The answer also has ``binary``, the path of the FMU's shared library, unzipped, and
``token``, its instantiation token.
"""

import json
import os
import sys
import time
from typing import Any

import fmpy
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu


def simulate(fmu: str, run: dict[str, Any]) -> dict[str, Any]:
    """One simulation, its outputs as lists, or the error FMPy raised."""
    try:
        result = fmpy.simulate_fmu(
            fmu,
            fmi_type=run["fmi_type"],
            start_values=run.get("start_values", {}),
            stop_time=run["stop_time"],
            output_interval=run["output_interval"],
            relative_tolerance=run.get("relative_tolerance"),
            output=run["outputs"],
        )
    except Exception as e:  # noqa: BLE001 - the test reads the message
        return {"error": str(e)}
    return {name: result[name].tolist() for name in result.dtype.names}


def instance(fmu: str, log: list[str]) -> tuple[FMU3Slave, dict[str, int]]:
    """An instantiated Co-Simulation instance and the value references by name."""
    md = fmpy.read_model_description(fmu)
    unzipped = fmpy.extract(fmu)
    slave = FMU3Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="probe",
    )

    def logger(_env: object, _status: int, _category: bytes, message: bytes) -> None:
        log.append(message.decode())

    slave.instantiate(logMessage=logger)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return slave, vrs


def time_steps(fmu: str, n: int, dt: float, start: dict[str, float]) -> float:
    """Seconds per Co-Simulation step of size dt, best of five runs of n steps."""
    log: list[str] = []
    slave, vrs = instance(fmu, log)
    best = float("inf")
    for _ in range(5):
        slave.reset()
        slave.setFloat64([vrs[k] for k in start], list(start.values()))
        slave.enterInitializationMode(startTime=0.0)
        slave.exitInitializationMode()
        t = 0.0
        began = time.perf_counter()
        for _ in range(n):
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
            t += dt
        best = min(best, (time.perf_counter() - began) / n)
    slave.terminate()
    slave.freeInstance()
    return best


def refuse(fmu: str, values: dict[str, float | str]) -> dict[str, Any]:
    """Whether setting `values` (then stepping once) gives an error status, and the log."""
    log: list[str] = []
    slave, vrs = instance(fmu, log)
    refused = False
    try:
        slave.setFloat64([vrs[k] for k in values], [float(v) for v in values.values()])
        slave.enterInitializationMode(startTime=0.0)
        slave.exitInitializationMode()
        slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    except Exception:  # noqa: BLE001 - FMPy raises on an error status
        refused = True
    slave.freeInstance()
    return {"refused": refused, "log": log}


def binary(fmu: str) -> str:
    """The FMU's shared library for x86_64-linux, unzipped into a temporary directory."""
    md = fmpy.read_model_description(fmu)
    unzipped = fmpy.extract(fmu)
    name = md.coSimulation.modelIdentifier
    return os.path.join(unzipped, "binaries", "x86_64-linux", name + ".so")


def main() -> None:
    request = json.load(sys.stdin)
    fmu = request["fmu"]
    answer: dict[str, Any] = {"problems": validate_fmu(fmu)}
    answer["runs"] = [simulate(fmu, run) for run in request.get("runs", [])]
    if "time_steps" in request:
        answer["step_seconds"] = time_steps(
            fmu,
            request["time_steps"],
            request.get("output_interval", 1e-3),
            request.get("start_values", {}),
        )
    for key in ("refuse", "refuse_state", "refuse_pd"):
        if key in request:
            answer[key] = refuse(fmu, request[key])
    answer["binary"] = binary(fmu)
    answer["token"] = fmpy.read_model_description(fmu).guid
    json.dump(answer, sys.stdout)


if __name__ == "__main__":
    main()
