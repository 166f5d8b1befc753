"""Observers: turn a private policy's behaviour (its state occupancy or sampled trajectories) into a
recovered reward.

``observe(name, mdp, *, state_occupancy=None, trajectories=None, seed=0, **params)`` dispatches by name
(every observer takes ``progress=True`` in ``params``: a bar of its iterations on standard error):

- ``mce_paper``: the authors' MCE-IRL (MLP on rbf50 features, Adam), batched torch (:mod:`.mce_paper`);
- ``mce_imitation``: imitation's ``MCEIRL`` itself, discount bug fixed (:mod:`.mce_imitation`);
- ``mce_exact``: one-hot MCE-IRL solved to convergence (:mod:`.mce_exact`);
- ``irl_max``, ``irl_random``: deception-aware filtering, then MCE-IRL (:mod:`.deception_aware`);
- ``iq_learn``: inverse soft-Q learning from trajectories (``observers/iq_learn.py``, imported lazily).
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

from ..mdp import TabularMDP
from ..rollout import Trajectories
from .base import ObserverResult

__all__ = ["NAMES", "ObserverResult", "names", "observe"]

NAMES = ("mce_paper", "mce_imitation", "mce_exact", "irl_max", "irl_random", "iq_learn")


def names() -> list[str]:
    """The registered observer names."""
    return list(NAMES)


def _as_result(name: str, res: Any) -> ObserverResult:
    """An ``ObserverResult`` from a module's result (same fields) or a bare reward array."""
    if isinstance(res, ObserverResult):
        return res
    if isinstance(res, np.ndarray):
        r = np.asarray(res, dtype=np.float64)
        return ObserverResult(name, r, r if r.ndim == 1 else r.mean(axis=1), {})
    return ObserverResult(name, np.asarray(res.reward), np.asarray(res.state_reward), dict(res.diagnostics))


def observe(
    name: str,
    mdp: TabularMDP,
    *,
    state_occupancy: np.ndarray | None = None,
    trajectories: Trajectories | None = None,
    seed: int = 0,
    **params: Any,
) -> ObserverResult:
    """Run observer ``name`` on the demonstrations; ``params`` go to that observer."""
    if name not in NAMES:
        raise ValueError(f"observer: {name!r} is unknown; expected one of {list(NAMES)}")
    if isinstance(seed, bool) or int(seed) != seed or int(seed) < 0:
        raise ValueError(f"seed: {seed!r} is not allowed; expected an int >= 0")
    seed = int(seed)
    demos = {"state_occupancy": state_occupancy, "trajectories": trajectories}
    if name in ("irl_max", "irl_random"):
        from . import deception_aware

        res = deception_aware.observe(mdp, strategy=name[4:], seed=seed, **demos, **params)
    elif name == "iq_learn":
        mod = importlib.import_module(f"{__name__}.iq_learn")  # another module's; imported on use
        if trajectories is None:
            raise ValueError("trajectories: None; iq_learn learns from sampled demonstrations (give --demos N)")
        res = mod.fit(mdp, trajectories, seed=seed, **params)
    else:
        mod = importlib.import_module(f"{__name__}.{name}")
        res = mod.observe(mdp, seed=seed, **demos, **params)
    return _as_result(name, res)
