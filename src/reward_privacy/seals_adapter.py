"""A :class:`~reward_privacy.mdp.TabularMDP` as a seals ``TabularModelPOMDP`` (for imitation's MCEIRL).

seals 0.2.1's constructor is keyword-only: ``TabularModelPOMDP(transition_matrix (S, A, S),
observation_matrix (S, F), reward_matrix (S,) | (S, A) | (S, A, S), horizon, initial_state_dist (S,))``.

Conventions to keep in mind when comparing with :mod:`reward_privacy.solvers`:

- imitation's ``mce_partition_fh(env, reward=r, discount=g)`` takes a *state* reward ``r`` (S,) and is
  our ``solvers.soft_vi`` at inverse temperature 1 (same ``V``, ``Q``, ``pi``).
- imitation's ``mce_occupancy_measures`` returns ``D`` with H+1 rows (d_0..d_H) and
  ``Dcum = sum_{t=0}^{H} g^t d_t``; ours stops at t = H-1, so ``Dcum - g^H D[H]`` is
  ``solvers.occupancy(...).state``.
- imitation's ``mce_occupancy_measures(pi=None)`` plans with discount 1 whatever ``discount`` says
  (``metrics.md`` section 4.3, item 1): pass ``pi`` explicitly when gamma < 1.
- imitation's functions read ``env.reward_matrix[:, None]``: give a state-only reward to use their
  default reward. An (S, A) MDP reward is kept as (S, A) (seals accepts it) but then pass ``reward=``.
"""

from __future__ import annotations

import numpy as np
from seals.base_envs import TabularModelPOMDP

from .mdp import TabularMDP

__all__ = ["to_seals"]


def to_seals(
    mdp: TabularMDP, observation_matrix: np.ndarray | None = None, *, horizon: int | None = None
) -> TabularModelPOMDP:
    """The MDP as a seals ``TabularModelPOMDP``.

    Args:
        mdp: a finite-horizon MDP (imitation's MCE-IRL supports only finite horizons).
        observation_matrix: features ``X[s, f]`` (S, F); None gives one-hot features (identity, float64).
            The paper's MCE-IRL observer passes ``mdp.features("rbf50")``.
        horizon: overrides ``mdp.horizon`` (required when the MDP is infinite-horizon).

    The arrays are copies (writable, float64 for P, reward, start) so seals/imitation never alias
    the MDP's read-only arrays.
    """
    if not isinstance(mdp, TabularMDP):
        raise ValueError(f"mdp: {type(mdp).__name__} is not allowed; expected a TabularMDP")
    S = mdp.n_states
    H = mdp.horizon if horizon is None else horizon
    if H is None:
        raise ValueError(
            f"horizon: None for MDP {mdp.name!r}; imitation's MCE-IRL needs a finite horizon "
            "(pass horizon=H to to_seals)"
        )
    if isinstance(H, bool) or int(H) != H or int(H) < 1:
        raise ValueError(f"horizon: {H!r} is not allowed; expected an int >= 1")
    if observation_matrix is None:
        X = np.eye(S)
    else:
        X = np.array(observation_matrix, copy=True)
        if X.ndim != 2 or X.shape[0] != S:
            raise ValueError(f"observation_matrix: shape {X.shape} is not allowed; expected ({S}, F)")
        if not np.issubdtype(X.dtype, np.number) or not np.all(np.isfinite(X)):
            raise ValueError("observation_matrix: must be finite numbers")
    return TabularModelPOMDP(
        transition_matrix=np.array(mdp.P, dtype=np.float64, copy=True),
        observation_matrix=X,
        reward_matrix=np.array(mdp.reward, dtype=np.float64, copy=True),
        horizon=int(H),
        initial_state_dist=np.array(mdp.start, dtype=np.float64, copy=True),
    )
