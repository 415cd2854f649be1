"""Types of the native module twbr._twbr (crates/twbr-py/src). See docs/python.md."""

from collections.abc import Mapping, Sequence
from os import PathLike
from typing import Any, TypeAlias, final

import numpy as np
import numpy.typing as npt

Float: TypeAlias = npt.NDArray[np.float64]
Complex: TypeAlias = npt.NDArray[np.complex128]
ArrayLike: TypeAlias = npt.ArrayLike
# One parameter set or one per batch row: a dict of any subset of the names (each value a
# number or an array of the batch shape), or an array (*batch, n_params) in model order.
Params: TypeAlias = Mapping[str, float | ArrayLike] | ArrayLike | None

class ModelError(Exception):
    """The model gave no finite result (m not positive definite, an entry not finite, a
    fault during an integration); the message names the function, row and entry."""

def models() -> list[str]:
    """The names of the generated models."""

def threads() -> int:
    """The number of threads a large batch is spread over (RAYON_NUM_THREADS or the cores)."""

@final
class Symbol:
    """A coordinate, quasi-velocity or input."""

    @property
    def name(self) -> str: ...
    @property
    def unit(self) -> str: ...
    @property
    def meaning(self) -> str: ...

@final
class Parameter:
    """A physical parameter with its default (SI units)."""

    @property
    def name(self) -> str: ...
    @property
    def unit(self) -> str: ...
    @property
    def meaning(self) -> str: ...
    @property
    def default(self) -> float: ...
    @property
    def positive(self) -> bool: ...

@final
class Simulation:
    """A run of ``Model.simulate``: rows t_k = k dt."""

    @property
    def t(self) -> Float:
        """Times, (T,)."""
    @property
    def states(self) -> Float:
        """x = [q, qr_dot] at each row, (T, nx)."""
    @property
    def energy(self) -> Float:
        """T + U at each row, (T,)."""
    @property
    def state_names(self) -> list[str]: ...
    @property
    def method(self) -> str: ...
    @property
    def stats(self) -> dict[str, int]:
        """evaluations, accepted, rejected, jacobians, factorizations."""

@final
class Model:
    """A generated model, e.g. ``Model("flexible_twbr")``.

    Batched by shape: every array argument is (*batch, n) with the same leading axes or
    none (one row for all); results carry the batch axes first. x = [q, qr_dot].
    """

    def __init__(self, name: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def coordinates(self) -> list[Symbol]: ...
    @property
    def quasi_velocities(self) -> list[Symbol]: ...
    @property
    def inputs(self) -> list[Symbol]: ...
    @property
    def parameters(self) -> list[Parameter]: ...
    @property
    def defaults(self) -> dict[str, float]: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def nq(self) -> int: ...
    @property
    def nk(self) -> int: ...
    @property
    def nu(self) -> int: ...
    @property
    def nx(self) -> int: ...
    @property
    def n_params(self) -> int: ...
    @property
    def bodies(self) -> list[str]: ...
    @property
    def wheels(self) -> list[str]: ...
    def mass_matrix(self, q: ArrayLike, params: Params = None) -> Float:
        """m(q), (*batch, nk, nk)."""
    def forces(self, q: ArrayLike, qr_dot: ArrayLike, params: Params = None) -> Float:
        """f(q, qr_dot), (*batch, nk)."""
    def input_matrix(self, q: ArrayLike, params: Params = None) -> Float:
        """SE(q), (*batch, nk, nu)."""
    def velocity_map(self, q: ArrayLike, params: Params = None) -> Float:
        """S^T(q), (*batch, nq, nk)."""
    def energy(self, q: ArrayLike, qr_dot: ArrayLike, params: Params = None) -> dict[str, Float]:
        """kinetic, potential, dissipation and total, each of the batch shape."""
    def state_derivative(
        self, x: ArrayLike, u: ArrayLike | None = None, params: Params = None
    ) -> Float:
        """x_dot = [q_dot, qr_ddot], (*batch, nx); u defaults to zeros."""
    def linearize(
        self, x: ArrayLike, u: ArrayLike | None = None, params: Params = None
    ) -> tuple[Float, Float]:
        """The exact A (*batch, nx, nx) and B (*batch, nx, nu)."""
    def contact_forces(
        self, x: ArrayLike, u: ArrayLike | None = None, params: Params = None
    ) -> Float:
        """Per rolling disc (``wheels``): normal, longitudinal, lateral force and moment,
        (*batch, wheels, 4)."""
    def body_poses(self, q: ArrayLike, params: Params = None) -> dict[str, Float]:
        """positions (*batch, bodies, 3), rotations (*batch, bodies, 3, 3) and the discs'
        contact points (*batch, wheels, 3)."""
    def simulate(
        self,
        x0: ArrayLike | None = None,
        *,
        u: ArrayLike | None = None,
        inputs: tuple[ArrayLike, ArrayLike] | None = None,
        hold: str = "zoh",
        method: str = "dopri5",
        dt: float | None = None,
        t_end: float | None = None,
        rtol: float | None = None,
        atol: float | None = None,
        params: Params = None,
        scenario: str | None = None,
    ) -> Simulation:
        """``twbr simulate``: from x0 (default zeros, or the scenario's) under constant u or
        the schedule inputs = (times, values (K, nu)) held by ``hold`` (zoh, linear), with
        method rk4, dopri5 (default, tolerances 1e-12) or sdirk4 (1e-8); dt default 1 ms,
        t_end default 10 s (the scenario's for fall, flexibility, yaw)."""
    def rollout(
        self,
        x0: ArrayLike,
        controls: ArrayLike | None = None,
        dt: float = 0.01,
        *,
        steps: int | None = None,
        gain: ArrayLike | None = None,
        x_star: ArrayLike | None = None,
        u_star: ArrayLike | None = None,
        limit: float | None = None,
        params: Params = None,
    ) -> Float:
        """Fixed-step RK4 runs, (*batch, steps + 1, nx): under controls (*batch, steps, nu)
        held over each step, or under the sampled feedback u_k = clip(u_star - gain
        (x_k - x_star), -limit, limit) with gain (nu, nx) for ``steps`` steps."""

@final
class Trim:
    """A trimmed operating point (``twbr trim``)."""

    @property
    def model(self) -> str: ...
    @property
    def q(self) -> Float: ...
    @property
    def qr_dot(self) -> Float: ...
    @property
    def u(self) -> Float: ...
    @property
    def x(self) -> Float: ...
    @property
    def residual(self) -> float: ...
    @property
    def names(self) -> dict[str, list[str]]: ...
    @property
    def free(self) -> list[str]: ...
    @property
    def iterations(self) -> int: ...

Point: TypeAlias = Trim | Mapping[str, ArrayLike] | None

def trim(
    model: Model | str,
    *,
    params: Params = None,
    fix: Mapping[str, float] | None = None,
    free: Mapping[str, float | None] | Sequence[str] | None = None,
    tol: float | None = None,
) -> Trim:
    """``twbr trim [--fix NAME=V] [--free NAME[=GUESS]] [--tol X]``."""

@final
class Lqr:
    """An LQR design (``twbr lqr``, with dt ``twbr lqr --dt``)."""

    @property
    def model(self) -> str: ...
    @property
    def state(self) -> list[str]: ...
    @property
    def dropped(self) -> list[str]: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def kept(self) -> list[int]: ...
    @property
    def point(self) -> dict[str, Float]: ...
    @property
    def k(self) -> Float: ...
    @property
    def gain(self) -> Float:
        """k on the whole state x (zero columns for the dropped coordinates), (nu, nx)."""
    @property
    def x_star(self) -> Float: ...
    @property
    def u_star(self) -> Float: ...
    @property
    def closed_loop_eigenvalues(self) -> Complex: ...
    @property
    def riccati_residual(self) -> float: ...
    @property
    def q_weights(self) -> Float: ...
    @property
    def r_weights(self) -> Float: ...
    @property
    def a(self) -> Float: ...
    @property
    def b(self) -> Float: ...
    @property
    def dt(self) -> float | None: ...
    @property
    def a_d(self) -> Float | None: ...
    @property
    def b_d(self) -> Float | None: ...
    @property
    def closed_loop_magnitudes(self) -> Float | None: ...

def lqr(
    model: Model | str,
    point: Point = None,
    *,
    params: Params = None,
    weights_state: Mapping[str, float] | None = None,
    weights_input: Mapping[str, float] | None = None,
    keep: Sequence[str] | None = None,
    dt: float | None = None,
) -> Lqr:
    """``twbr lqr``; point None is ``--trimmed``."""

@final
class Kalman:
    """A steady-state discrete Kalman filter (``twbr kalman``)."""

    @property
    def model(self) -> str: ...
    @property
    def state(self) -> list[str]: ...
    @property
    def dropped(self) -> list[str]: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def point(self) -> dict[str, Float]: ...
    @property
    def dt(self) -> float: ...
    @property
    def measured(self) -> list[str]: ...
    @property
    def a(self) -> Float: ...
    @property
    def b(self) -> Float: ...
    @property
    def a_d(self) -> Float: ...
    @property
    def b_d(self) -> Float: ...
    @property
    def c(self) -> Float: ...
    @property
    def process_noise_covariance(self) -> Float: ...
    @property
    def sensor_noise_covariance(self) -> Float: ...
    @property
    def m(self) -> Float: ...
    @property
    def l(self) -> Float: ...
    @property
    def p(self) -> Float: ...
    @property
    def p_filtered(self) -> Float: ...
    @property
    def estimator_eigenvalues(self) -> Complex: ...
    @property
    def estimator_magnitudes(self) -> Float: ...
    @property
    def unobservable_stable_modes(self) -> list[dict[str, Any]]: ...
    @property
    def riccati_residual(self) -> float: ...

def kalman(
    model: Model | str,
    dt: float,
    measure: Sequence[str],
    point: Point = None,
    *,
    params: Params = None,
    keep: Sequence[str] | None = None,
    sensor_noise: Mapping[str, float] | None = None,
    process_noise: Mapping[str, float] | None = None,
) -> Kalman:
    """``twbr kalman --dt DT --measure ...``; point None is ``--trimmed``."""

@final
class Animation:
    """The 3-D page of a run (what ``twbr animate`` writes)."""

    @property
    def html(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    def _repr_html_(self) -> str: ...
    def save(self, path: str | PathLike[str]) -> None: ...
    def gif(self, fps: float = 25.0, speed: float = 1.0) -> bytes: ...

def animate(
    model: Model,
    trajectory: Simulation | tuple[ArrayLike, ArrayLike],
    *,
    params: Params = None,
    fps: float = 25.0,
    speed: float = 1.0,
    source: str = "twbr.animate",
) -> Animation:
    """The page of a Simulation (or of (t, states)); ``source`` names it on the page."""

@final
class Identification:
    """A parameter identification (``twbr identify``)."""

    @property
    def model(self) -> str: ...
    @property
    def estimates(self) -> dict[str, dict[str, float]]:
        """name -> value, std_error, robust_std_error."""
    @property
    def params(self) -> Float:
        """Every parameter after the fit, in the model's order."""
    @property
    def unidentifiable(self) -> list[str]: ...
    @property
    def combinations(self) -> list[dict[str, Any]]: ...
    @property
    def correlation(self) -> Float: ...
    @property
    def residual_rms(self) -> float: ...
    @property
    def channel_std(self) -> list[dict[str, Any]]: ...
    @property
    def records(self) -> list[dict[str, int]]: ...
    @property
    def samples(self) -> int: ...
    @property
    def windows(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def diagnostics(self) -> list[dict[str, Any]]: ...
    @property
    def biases(self) -> dict[str, dict[str, float]]: ...

Record: TypeAlias = Simulation | Mapping[str, ArrayLike]

def identify(
    model: Model | str,
    records: Record | Sequence[Record],
    estimate: Sequence[str],
    *,
    params: Params = None,
    measure: Mapping[str, Mapping[str, float]] | None = None,
    window: float = 0.25,
    inputs: str = "zoh",
    max_iterations: int = 100,
    bias: Sequence[str] | None = None,
    noise: Mapping[str, float] | None = None,
) -> Identification:
    """``twbr identify``: records are dicts of columns (t, every input, any states or
    ``measure`` names; NaN where not measured) or, for a model without inputs,
    Simulations; ``measure`` names combinations {state: weight}, e.g. an encoder on the
    chassis {"phi_l": 1, "theta_b1": -1}."""
