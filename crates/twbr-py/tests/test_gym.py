"""The gymnasium environment: gymnasium's own checker, the vectorized environment against
the single one, and the LQR policy against doing nothing (the example of docs/python.md)."""

from collections.abc import Callable

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import twbr
import twbr.gym


def test_check_env_passes_unchanged() -> None:
    env = gymnasium.make("twbr/Balance-v0", model="rigid_twbr", max_steps=50)
    check_env(env.unwrapped)
    check_env(twbr.gym.BalanceEnv("flexible_twbr", max_steps=20))


def test_resets_are_seeded_and_episodes_end() -> None:
    env = twbr.gym.BalanceEnv("flexible_twbr", max_steps=300)
    a, _ = env.reset(seed=5)
    b, _ = env.reset(seed=5)
    c, _ = env.reset(seed=6)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(2))
        steps += 1
        done = terminated or truncated
    assert terminated and steps < 300  # the unpowered robot falls past the tilt limit
    with pytest.raises(ValueError, match="has no inputs"):
        twbr.gym.BalanceEnv("double_pendulum")


Policy = Callable[[np.ndarray], np.ndarray]


def episode_return(env: twbr.gym.BalanceEnv, policy: Policy, seed: int) -> tuple[float, int]:
    x, _ = env.reset(seed=seed)
    total, steps, done = 0.0, 0, False
    while not done:
        x, r, terminated, truncated, _ = env.step(policy(x))
        total += float(r)
        steps += 1
        done = terminated or truncated
    return total, steps


def test_lqr_scores_better_than_the_zero_policy() -> None:
    env = twbr.gym.BalanceEnv("flexible_twbr", max_steps=200)
    t = env.task
    d = twbr.lqr(t.model, dt=t.dt)  # sampled LQR at the trimmed point the env is about
    np.testing.assert_array_equal(d.x_star, t.x_star)

    def lqr(x: np.ndarray) -> np.ndarray:
        return d.u_star - d.gain @ (x - d.x_star)

    def zero(x: np.ndarray) -> np.ndarray:
        return np.zeros(t.model.nu)

    lqr_return, lqr_steps = episode_return(env, lqr, seed=1)
    zero_return, zero_steps = episode_return(env, zero, seed=1)
    assert lqr_steps == 200 and zero_steps < 200
    assert lqr_return > zero_return


def test_the_vector_env_steps_like_single_envs() -> None:
    vec = gymnasium.make_vec(
        "twbr/Balance-v0",
        num_envs=4,
        vectorization_mode="vector_entry_point",
        model="flexible_twbr",
        max_steps=10,
    )
    obs, _ = vec.reset(seed=3)
    assert obs.shape == (4, 11)
    single = twbr.gym.BalanceEnv("flexible_twbr", max_steps=10)
    actions = np.full((4, 2), 0.5)
    nxt, reward, terminated, truncated, _ = vec.step(actions)
    for i in range(4):
        single.reset(options={"x0": obs[i]})
        x, r, te, tr, _ = single.step(actions[i])
        np.testing.assert_array_equal(nxt[i], x)
        assert (reward[i], terminated[i], truncated[i]) == (r, te, tr)
    for _ in range(9):  # steps 2 … 10: the tenth ends every episode that has not fallen
        nxt, reward, terminated, truncated, _ = vec.step(actions)
    ended = terminated | truncated
    assert np.all(ended)
    after, reward, terminated, truncated, _ = vec.step(actions)  # they start again
    assert np.all(np.abs(after[:, 3] - single.task.x_star[3]) <= single.task.init_tilt + 1e-12)
    assert not (terminated.any() or truncated.any()) and np.all(reward == 0.0)
    vec.close()
