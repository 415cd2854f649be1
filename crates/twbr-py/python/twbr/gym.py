"""Gymnasium environments: balance any twbr model with inputs about its trimmed point.

``import twbr.gym`` registers ``twbr/Balance-v0``::

    import gymnasium
    import twbr.gym

    env = gymnasium.make("twbr/Balance-v0", model="flexible_twbr")
    vec = gymnasium.make_vec("twbr/Balance-v0", num_envs=64, vectorization_mode="vector_entry_point")

- observation: the state x = [q, qr_dot] (float64, unbounded);
- action: the input torques u, each within ``[-torque_limit, torque_limit]`` (clipped);
- reward: -(dx' Q dx + du' R du), dx = x - x*, du = u - u* about the point ``twbr.trim``
  finds (Q: 1 on the LQR design state, 0 on the cyclic coordinates, unless given; R: 1);
- terminated when a tilt coordinate (``theta*`` by default) leaves x* by more than
  ``tilt_limit`` rad; truncated after ``max_steps`` steps of ``dt``;
- one step is one RK4 step of ``dt`` with the action held (``Model.rollout``); the
  vectorized environment steps all its environments in one Rust call.

This module needs gymnasium (``pip install twbr[gym]``); ``import twbr`` does not.
"""

from collections.abc import Mapping, Sequence
from typing import Any, SupportsFloat

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

import twbr

Array = npt.NDArray[np.float64]

ENV_ID = "twbr/Balance-v0"


class _Task:
    """What the single and the vectorized environment share: the model, the operating
    point, the weights, the limits."""

    def __init__(
        self,
        model: "str | twbr.Model",
        dt: float,
        max_steps: int,
        tilt_limit: float,
        torque_limit: float,
        init_tilt: float,
        tilt: Sequence[str] | None,
        q_weights: Mapping[str, float] | None,
        r_weights: Mapping[str, float] | None,
        params: Mapping[str, float] | None,
    ) -> None:
        self.model = model if isinstance(model, twbr.Model) else twbr.Model(model)
        m = self.model
        if m.nu == 0:
            raise ValueError(f"model {m.name} has no inputs: there is nothing to balance with")
        for name, v in [
            ("dt", dt),
            ("tilt_limit", tilt_limit),
            ("torque_limit", torque_limit),
        ]:
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive number, got {v}")
        if max_steps < 1:
            raise ValueError(f"max_steps must be at least 1, got {max_steps}")
        self.dt, self.max_steps = float(dt), int(max_steps)
        self.tilt_limit, self.torque_limit = float(tilt_limit), float(torque_limit)
        self.init_tilt = float(init_tilt)
        self.params = dict(params) if params else None
        point = twbr.trim(m, params=self.params)
        self.x_star, self.u_star = point.x.copy(), point.u.copy()
        names = m.state_names
        chosen = (
            list(tilt) if tilt is not None else [n for n in names[: m.nq] if n.startswith("theta")]
        )
        unknown = [n for n in chosen if n not in names[: m.nq]]
        if unknown or not chosen:
            raise ValueError(
                f"tilt: {', '.join(unknown) or 'no coordinate'} is not a coordinate of model "
                f"{m.name}; coordinates: {', '.join(names[: m.nq])}"
            )
        self.tilt = np.array([names.index(n) for n in chosen])
        design = twbr.lqr(m, point, params=self.params)
        q = np.zeros(m.nx)
        q[design.kept] = 1.0
        for name, w in (q_weights or {}).items():
            if name not in names:
                raise ValueError(f"q_weights: {name} is not in the state ({', '.join(names)})")
            q[names.index(name)] = w
        r = np.ones(m.nu)
        inputs = [s.name for s in m.inputs]
        for name, w in (r_weights or {}).items():
            if name not in inputs:
                raise ValueError(f"r_weights: {name} is not an input ({', '.join(inputs)})")
            r[inputs.index(name)] = w
        self.q, self.r = q, r
        self.observation_space = spaces.Box(-np.inf, np.inf, (m.nx,), np.float64)
        self.action_space = spaces.Box(-self.torque_limit, self.torque_limit, (m.nu,), np.float64)

    def start(self, rng: np.random.Generator, n: int) -> Array:
        """n initial states: x* with each tilt coordinate moved by up to init_tilt."""
        x = np.repeat(self.x_star[None, :], n, axis=0)
        x[:, self.tilt] += rng.uniform(-self.init_tilt, self.init_tilt, (n, len(self.tilt)))
        return x

    def advance(self, x: Array, u: Array) -> tuple[Array, Array, npt.NDArray[np.bool_]]:
        """One step of every row: the next states, the rewards and whether each fell."""
        u = np.clip(u, -self.torque_limit, self.torque_limit)
        nxt = self.model.rollout(x, u[:, None, :], self.dt, params=self.params)[:, -1]
        dx, du = x - self.x_star, u - self.u_star
        reward = -(
            np.einsum("bi,i,bi->b", dx, self.q, dx) + np.einsum("bi,i,bi->b", du, self.r, du)
        )
        fell = np.any(np.abs(nxt[:, self.tilt] - self.x_star[self.tilt]) > self.tilt_limit, axis=1)
        return nxt, reward, fell


class BalanceEnv(gymnasium.Env[Array, Array]):
    """Balance a twbr model about its trimmed point (see the module's docs)."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012 (gymnasium's attribute)

    def __init__(
        self,
        model: "str | twbr.Model" = "flexible_twbr",
        *,
        dt: float = 0.01,
        max_steps: int = 500,
        tilt_limit: float = 0.5,
        torque_limit: float = 20.0,
        init_tilt: float = 0.05,
        tilt: Sequence[str] | None = None,
        q_weights: Mapping[str, float] | None = None,
        r_weights: Mapping[str, float] | None = None,
        params: Mapping[str, float] | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError("BalanceEnv has no render modes; draw a run with twbr.animate")
        self.task = _Task(
            model,
            dt,
            max_steps,
            tilt_limit,
            torque_limit,
            init_tilt,
            tilt,
            q_weights,
            r_weights,
            params,
        )
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space
        self.render_mode = None
        self._x = self.task.x_star.copy()
        self._steps = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Array, dict[str, Any]]:
        super().reset(seed=seed)
        if options and "x0" in options:
            self._x = np.asarray(options["x0"], dtype=np.float64).reshape(self.task.model.nx).copy()
        else:
            self._x = self.task.start(self.np_random, 1)[0]
        self._steps = 0
        return self._x.copy(), {}

    def step(self, action: Array) -> tuple[Array, SupportsFloat, bool, bool, dict[str, Any]]:
        u = np.asarray(action, dtype=np.float64).reshape(1, self.task.model.nu)
        nxt, reward, fell = self.task.advance(self._x[None, :], u)
        self._x = nxt[0]
        self._steps += 1
        truncated = self._steps >= self.task.max_steps and not fell[0]
        return self._x.copy(), float(reward[0]), bool(fell[0]), bool(truncated), {}


class BalanceVectorEnv(VectorEnv[Array, Array, npt.NDArray[Any]]):
    """``num_envs`` BalanceEnvs stepped in one Rust call (``Model.rollout`` of the batch);
    an environment that ended is reset on its next step (gymnasium's next-step autoreset)."""

    metadata: dict[str, Any] = {  # noqa: RUF012 (gymnasium's attribute)
        "render_modes": [],
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 8,
        model: "str | twbr.Model" = "flexible_twbr",
        **kwargs: Any,
    ) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, got {num_envs}")
        if kwargs.pop("render_mode", None) is not None:
            raise ValueError("BalanceVectorEnv has no render modes")
        defaults: dict[str, Any] = {
            "dt": 0.01,
            "max_steps": 500,
            "tilt_limit": 0.5,
            "torque_limit": 20.0,
            "init_tilt": 0.05,
            "tilt": None,
            "q_weights": None,
            "r_weights": None,
            "params": None,
        }
        unknown = set(kwargs) - set(defaults)
        if unknown:
            raise TypeError(f"unknown arguments: {', '.join(sorted(unknown))}")
        defaults.update(kwargs)
        self.task = _Task(model, **defaults)
        self.num_envs = num_envs
        self.single_observation_space = self.task.observation_space
        self.single_action_space = self.task.action_space
        self.observation_space = spaces.Box(
            -np.inf, np.inf, (num_envs, self.task.model.nx), np.float64
        )
        low = np.full((num_envs, self.task.model.nu), -self.task.torque_limit)
        self.action_space = spaces.Box(low, -low, dtype=np.float64)
        self._x = np.repeat(self.task.x_star[None, :], num_envs, axis=0)
        self._steps = np.zeros(num_envs, dtype=np.int64)
        self._ended = np.zeros(num_envs, dtype=bool)

    def reset(
        self,
        *,
        seed: int | list[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[Array, dict[str, Any]]:
        if isinstance(seed, list):
            seed = seed[0]
        super().reset(seed=seed)
        self._x = self.task.start(self.np_random, self.num_envs)
        self._steps[:] = 0
        self._ended[:] = False
        return self._x.copy(), {}

    def step(
        self, actions: Array
    ) -> tuple[Array, Array, npt.NDArray[Any], npt.NDArray[Any], dict[str, Any]]:
        u = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, self.task.model.nu)
        nxt, reward, fell = self.task.advance(self._x, u)
        self._steps += 1
        truncated = (self._steps >= self.task.max_steps) & ~fell
        # The environments that ended on the previous step start again instead.
        restart = self._ended
        if restart.any():
            nxt[restart] = self.task.start(self.np_random, int(restart.sum()))
            reward[restart] = 0.0
            fell[restart] = False
            truncated[restart] = False
            self._steps[restart] = 0
        self._x = nxt
        self._ended = fell | truncated
        return nxt.copy(), reward, fell, truncated, {}


gymnasium.register(
    id=ENV_ID,
    entry_point="twbr.gym:BalanceEnv",
    vector_entry_point="twbr.gym:BalanceVectorEnv",
)
