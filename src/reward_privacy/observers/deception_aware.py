"""Deception-aware observers IRL^max and IRL^random (the authors' ``filter_occ``, ``original_code.md`` 6.3).

The observer suspects the behaviour is deceptive and keeps only its most visited region:

1. keep the states with occupancy ``x(s) >= percentile_70(x)``;
2. grid environments (``mdp.grid_shape`` set): cluster the kept cells' (row, col) coordinates with
   ``KMeans(n_clusters=2, random_state=0, n_init=10)``, rank the clusters by their maximum occupancy
   (descending); ``max`` keeps the top cluster, ``random`` a cluster drawn from the seeded generator;
   other environments: ``max`` keeps the single most visited state, ``random`` one kept state drawn
   from the seeded generator;
3. zero the rest and renormalise to the original total mass (a decision of this project: the
   authors' unnormalised target is infeasible; ``renormalise=False`` gives theirs);
4. run MCE-IRL (``mce_paper`` by default, ``irl="mce_exact"`` for the exact observer) on that.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..mdp import TabularMDP
from ..rollout import Trajectories
from . import mce_exact, mce_paper
from .base import ObserverResult, demo_occupancy

__all__ = ["IRL_BACKENDS", "STRATEGIES", "filter_occupancy", "observe"]

STRATEGIES = ("max", "random")
IRL_BACKENDS = ("mce_paper", "mce_exact")
PERCENTILE = 70.0
N_CLUSTERS = 2


def filter_occupancy(
    mdp: TabularMDP,
    occupancy: np.ndarray,
    strategy: str,
    rng: np.random.Generator,
    *,
    percentile: float = PERCENTILE,
    renormalise: bool = True,
) -> tuple[np.ndarray, dict[str, Any]]:
    """The filtered occupancy (S,) and diagnostics (kept states, chosen cluster)."""
    from sklearn.cluster import KMeans

    if strategy not in STRATEGIES:
        raise ValueError(f"strategy: {strategy!r} is not allowed; expected one of {STRATEGIES}")
    if not 0.0 <= float(percentile) <= 100.0:
        raise ValueError(f"percentile: {percentile!r} is outside [0, 100]")
    x = np.asarray(occupancy, dtype=np.float64)
    kept = np.flatnonzero(x >= np.percentile(x, percentile))
    diag: dict[str, Any] = {"n_above_percentile": int(kept.size)}
    if mdp.grid_shape is not None and np.unique(mdp.grid_coords()[kept], axis=0).shape[0] >= N_CLUSTERS:
        coords = mdp.grid_coords()[kept].astype(np.float64)
        labels = KMeans(n_clusters=N_CLUSTERS, random_state=0, n_init=10).fit(coords).labels_
        cmax = np.array([x[kept[labels == c]].max() for c in range(N_CLUSTERS)])
        order = np.argsort(-cmax, kind="stable")  # clusters by max occupancy, descending
        pick = int(order[0]) if strategy == "max" else int(order[int(rng.integers(N_CLUSTERS))])
        chosen = kept[labels == pick]
        diag["cluster_rank"] = int(np.flatnonzero(order == pick)[0])
    else:
        chosen = np.array([kept[np.argmax(x[kept])] if strategy == "max" else kept[int(rng.integers(kept.size))]])
    out = np.zeros_like(x)
    out[chosen] = x[chosen]
    if renormalise:
        out *= x.sum() / out.sum()
    diag["n_kept"] = int(chosen.size)
    return out, diag


def observe(
    mdp: TabularMDP,
    *,
    strategy: str,
    state_occupancy: np.ndarray | None = None,
    trajectories: Trajectories | None = None,
    seed: int = 0,
    irl: str = "mce_paper",
    percentile: float = PERCENTILE,
    renormalise: bool = True,
    **params: Any,
) -> ObserverResult:
    """IRL^max (``strategy="max"``) or IRL^random (``"random"``, seeded by ``seed``)."""
    if irl not in IRL_BACKENDS:
        raise ValueError(f"irl: {irl!r} is not allowed; expected one of {IRL_BACKENDS}")
    occ = demo_occupancy(mdp, state_occupancy, trajectories, terms="H+1" if irl == "mce_paper" else "H")
    filtered, diag = filter_occupancy(
        mdp, occ, strategy, np.random.default_rng(seed), percentile=percentile, renormalise=renormalise
    )
    backend = mce_paper if irl == "mce_paper" else mce_exact
    res = backend.observe(mdp, state_occupancy=filtered, seed=seed, **params)
    return ObserverResult(
        f"irl_{strategy}", res.reward, res.state_reward, {**res.diagnostics, **diag, "irl": irl}
    )
