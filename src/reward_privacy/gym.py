"""A :class:`~reward_privacy.mdp.TabularMDP` as a gymnasium environment.

Episodes have fixed length H (``mdp.horizon``): ``s_0 ~ start``; at step t = 0..H-1 the agent acts
``a_t``, receives the reward of the pre-transition state (and action) ``reward_sa[s_t, a_t]``, and the
state moves to ``s_{t+1} ~ P[s_t, a_t, :]``. The H-th step returns ``truncated=True`` (never
``terminated``: the episode is cut by the horizon, the state is not absorbing). With an infinite
horizon (``mdp.horizon is None``) and no ``horizon`` override, episodes never end.

Observations are the state index (``Discrete(S)``) or, given a feature matrix ``X[s, f]`` (S, F), the
row ``X[s]`` (a ``Box``). ``info["state"]`` always carries the state index and ``info["t"]`` the step
count. All randomness comes from gymnasium's ``self.np_random`` (seeded by ``reset(seed=...)``).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from .mdp import TabularMDP

__all__ = ["TabularEnv"]


class TabularEnv(gymnasium.Env):
    """Gymnasium view of a tabular MDP (fixed-length episodes, reward of the pre-transition state).

    Args:
        mdp: the MDP.
        observation_matrix: optional features ``X[s, f]`` (S, F); None gives ``Discrete(S)``
            observations (the state index).
        horizon: episode length; defaults to ``mdp.horizon`` (None: no truncation).
        observation_dtype: dtype of Box observations (default float32, as SB3 networks expect).
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        mdp: TabularMDP,
        observation_matrix: np.ndarray | None = None,
        *,
        horizon: int | None = None,
        observation_dtype: type | np.dtype = np.float32,
    ) -> None:
        super().__init__()
        if not isinstance(mdp, TabularMDP):
            raise ValueError(f"mdp: {type(mdp).__name__} is not allowed; expected a TabularMDP")
        S, A = mdp.n_states, mdp.n_actions
        H = mdp.horizon if horizon is None else horizon
        if H is not None:
            if isinstance(H, bool) or int(H) != H or int(H) < 1:
                raise ValueError(f"horizon: {H!r} is not allowed; expected an int >= 1 or None")
            H = int(H)
        self.mdp = mdp
        self.horizon = H
        self.n_states, self.n_actions = S, A
        self._reward_sa = np.ascontiguousarray(mdp.reward_sa, dtype=np.float64)  # (S, A)
        # Cumulative rows for inverse-CDF sampling: s2 = #{k : cdf[s, a, k] <= u}.
        cdf = np.cumsum(mdp.P, axis=-1)  # (S, A, S)
        cdf[..., -1] = np.inf  # guards u close to 1 against rounding of the row sum
        self._cdf = cdf
        start_cdf = np.cumsum(mdp.start)
        start_cdf[-1] = np.inf
        self._start_cdf = start_cdf
        self.action_space = spaces.Discrete(A)
        if observation_matrix is None:
            self.observation_matrix = None
            self.observation_space = spaces.Discrete(S)
        else:
            X = np.asarray(observation_matrix)
            if X.ndim != 2 or X.shape[0] != S:
                raise ValueError(f"observation_matrix: shape {X.shape} is not allowed; expected ({S}, F)")
            X = X.astype(observation_dtype)
            if not np.all(np.isfinite(X)):
                raise ValueError("observation_matrix: contains NaN or inf (after the dtype cast)")
            X.flags.writeable = False
            self.observation_matrix = X
            # Bounds: the per-feature range of X (every observation is a row of X).
            self.observation_space = spaces.Box(
                low=X.min(axis=0), high=X.max(axis=0), shape=(X.shape[1],), dtype=X.dtype
            )
        self._state: int | None = None
        self._t = 0

    # ------------------------------------------------------------------ helpers
    @property
    def state(self) -> int:
        """The current state index (after ``reset``)."""
        if self._state is None:
            raise RuntimeError("state: call reset() before reading the state")
        return self._state

    def _obs(self, s: int) -> int | np.ndarray:
        return s if self.observation_matrix is None else self.observation_matrix[s].copy()

    def _info(self) -> dict[str, int]:
        return {"state": int(self._state), "t": int(self._t)}

    # ---------------------------------------------------------------- gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int | np.ndarray, dict[str, int]]:
        """Start an episode: ``s_0 ~ start``. ``options={"state": s}`` starts in state ``s``."""
        super().reset(seed=seed)
        if options and "state" in options:
            s = int(options["state"])
            if not 0 <= s < self.n_states:
                raise ValueError(f"options['state']: {s} is outside [0, {self.n_states})")
        else:
            s = int(np.searchsorted(self._start_cdf, self.np_random.random(), side="right"))
        self._state, self._t = s, 0
        return self._obs(s), self._info()

    def step(self, action: int) -> tuple[int | np.ndarray, float, bool, bool, dict[str, int]]:
        """One step: reward ``reward_sa[s, a]`` of the pre-transition state, then ``s2 ~ P[s, a]``."""
        if self._state is None:
            raise RuntimeError("step: call reset() before step()")
        a = int(action)
        if not 0 <= a < self.n_actions or a != action:
            raise ValueError(f"action: {action!r} is not allowed; expected an int in [0, {self.n_actions})")
        if self.horizon is not None and self._t >= self.horizon:
            raise RuntimeError(f"step: the episode ended at t = {self.horizon}; call reset()")
        s = self._state
        r = float(self._reward_sa[s, a])
        self._state = int(np.searchsorted(self._cdf[s, a], self.np_random.random(), side="right"))
        self._t += 1
        truncated = self.horizon is not None and self._t >= self.horizon
        return self._obs(self._state), r, False, truncated, self._info()
