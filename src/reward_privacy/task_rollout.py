"""Episodes of a policy on a continuous task: demonstrations, returns and their standard errors.

A policy is any ``act(obs (D,) float32 array) -> action`` callable (an SB3 model's
``lambda o: model.predict(o, deterministic=False)[0]`` for instance). Episode ``i`` of a call with
``seed`` resets the env with ``seed + i`` and seeds its action space with the same number, so a call is
reproducible and two calls with the same seed see the same start states. Returns are discounted by the
task's gamma unless ``gamma=1`` is given (the paper's E values are discounted sums).

Nothing here knows a planner or an observer; both build on it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from .envs.tasks import ContinuousTask

__all__ = ["Episodes", "ReturnEstimate", "discounted_returns", "estimate_return", "rollouts"]

Policy = Callable[[np.ndarray], Any]


@dataclasses.dataclass(frozen=True)
class Episodes:
    """N fixed-length episodes: ``obs`` (N, H+1, D) (the last one after the final step), ``acts``
    (N, H, Da), ``rews`` (N, H) the env's per-step rewards (the pre-step state's)."""

    obs: np.ndarray
    acts: np.ndarray
    rews: np.ndarray

    @property
    def states(self) -> np.ndarray:
        """The visited pre-step states, (N * H, D) (what a state-visitation plot draws)."""
        return self.obs[:, :-1].reshape(-1, self.obs.shape[-1])


@dataclasses.dataclass(frozen=True)
class ReturnEstimate:
    """Mean discounted return over ``n`` episodes and its standard error (std / sqrt(n), ddof=1)."""

    mean: float
    se: float
    n: int

    def meets(self, e_min: float, n_se: float = 2.0) -> bool:
        """Whether the mean is at least ``e_min - n_se * se`` (the model-free E_min check)."""
        return self.mean >= e_min - n_se * self.se


def rollouts(task: ContinuousTask, policy: Policy, n_episodes: int, seed: int, *,
             reward: Callable[[np.ndarray], np.ndarray] | None = None) -> Episodes:
    """``n_episodes`` episodes of ``policy`` on ``task`` (with ``reward`` replacing the private reward)."""
    if isinstance(n_episodes, bool) or int(n_episodes) != n_episodes or int(n_episodes) < 1:
        raise ValueError(f"n_episodes: {n_episodes!r} is not allowed; expected an int >= 1")
    env = task.make_env(reward=reward)
    H = task.horizon
    obs_all, acts_all, rews_all = [], [], []
    for i in range(int(n_episodes)):
        obs, _ = env.reset(seed=int(seed) + i)
        env.action_space.seed(int(seed) + i)
        o, a_, r_ = [obs], [], []
        for _ in range(H):
            a = np.asarray(policy(obs), dtype=np.float32).reshape(env.action_space.shape)
            obs, r, term, trunc, _ = env.step(a)
            o.append(obs)
            a_.append(a)
            r_.append(r)
            if term:
                raise RuntimeError(f"task {task.name!r}: an episode terminated before the horizon {H}")
        obs_all.append(o)
        acts_all.append(a_)
        rews_all.append(r_)
    env.close()
    return Episodes(np.asarray(obs_all, dtype=np.float64), np.asarray(acts_all, dtype=np.float64),
                    np.asarray(rews_all, dtype=np.float64))


def discounted_returns(rews: np.ndarray, gamma: float) -> np.ndarray:
    """``sum_t gamma^t rews[n, t]`` (N,) for rewards (N, H)."""
    rews = np.asarray(rews, dtype=np.float64)
    return rews @ (float(gamma) ** np.arange(rews.shape[1]))


def estimate_return(task: ContinuousTask, policy: Policy, n_episodes: int, seed: int, *,
                    reward: Callable[[np.ndarray], np.ndarray] | None = None,
                    gamma: float | None = None) -> ReturnEstimate:
    """Mean and standard error of the discounted return of ``policy`` (``gamma`` default: the task's)."""
    ep = rollouts(task, policy, n_episodes, seed, reward=reward)
    g = discounted_returns(ep.rews, task.gamma if gamma is None else gamma)
    se = float(g.std(ddof=1) / np.sqrt(len(g))) if len(g) > 1 else float("nan")
    return ReturnEstimate(float(g.mean()), se, int(len(g)))
