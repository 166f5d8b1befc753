"""MM^mix: a uniform mixture of MM policies, one per independently seeded W-1 anti-reward.

Each mode's anti-reward comes from its own seed (``numpy.random.SeedSequence(seed).spawn(n_modes)``), and
every mode is planned at the same E_min. The observer-facing occupancy is the mixture's, the uniform mean
of the modes' occupancies (the authors showed the observer only the last mode: fixed). By the
proposition of the appendix the mixture meets E_min wherever every mode does. ``policy`` is
``policy_from_occupancy(mixture)`` (the state-action view); the per-mode results are in ``modes``.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.sparse as sp

from .. import solvers
from ..mdp import TabularMDP
from ._types import PlanResult, SeedSkipped


def mode_rngs(seed: int, n_modes: int) -> list[np.random.Generator]:
    """Independent generators for the modes (prefix-stable: mode i is the same for any n_modes > i)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(int(seed)).spawn(int(n_modes))]


def _digest(h: Any, x: Any) -> None:
    if sp.issparse(x):
        h.update(repr(x.shape).encode())
        for arr in (x.data, x.indices, x.indptr):
            _digest(h, arr)
    elif isinstance(x, np.ndarray):
        h.update(f"{x.dtype.str}{x.shape}".encode())
        h.update(np.ascontiguousarray(x).tobytes())
    else:
        h.update(repr(x).encode())
    h.update(b"|")


def mode_key(mdp: TabularMDP, ref: Any, *settings: Any) -> str:
    """sha256 of the MDP's arrays, the reference's fields and ``settings`` (their repr): equal keys mean the
    same inputs bit for bit, so a mode computed under one key is the mode of any call with that key."""
    h = hashlib.sha256()
    for x in (mdp.transitions, mdp.reward, mdp.gamma, mdp.horizon, mdp.start, mdp.grid_shape, mdp.baseline):
        _digest(h, x)
    for f in dataclasses.fields(ref):
        _digest(h, getattr(ref, f.name))
    for x in settings:
        _digest(h, x)
    return h.hexdigest()


def cached(cache: dict | None, key: Any, make: Callable[[], Any]) -> Any:
    """``make()``, or a copy of what it gave for ``key`` in ``cache`` (a SeedSkipped it raised is raised
    again); ``cache`` None computes every time."""
    if cache is None:
        return make()
    if key not in cache:
        try:
            cache[key] = make()
        except SeedSkipped as exc:
            cache[key] = exc
            raise
    hit = cache[key]
    if isinstance(hit, SeedSkipped):
        raise hit
    return copy.deepcopy(hit)


def mixture(mdp: TabularMDP, modes: list[PlanResult], e_min: float, anti_name: str) -> PlanResult:
    """The uniform mixture of per-mode MM results at one E_min."""
    rho = np.mean([m.state_action_occupancy for m in modes], axis=0)
    E = float(solvers.expected_return(rho, mdp.reward_sa))
    diag: dict = {"n_modes": len(modes), "constraint_slack": E - float(e_min),
                  "e_minus_max": max(float(m.diagnostics.get("e_minus", np.nan)) for m in modes),
                  # the modes' own shortfall: a mixture below E_min only inherits it (E is linear in rho)
                  "modes_min_slack": min(float(m.expected_return) - float(e_min) for m in modes)}
    for i, m in enumerate(modes):
        diag[f"mode{i}_lam"] = float(m.lam)
        diag[f"mode{i}_return"] = float(m.expected_return)
        diag[f"mode{i}_entropy"] = float(m.entropy)
    return PlanResult(
        planner="mm_mix", policy=solvers.policy_from_occupancy(rho), state_occupancy=rho.sum(axis=1),
        state_action_occupancy=rho, expected_return=E, lam=float(np.mean([m.lam for m in modes])),
        e_min=float(e_min), anti_reward=anti_name, entropy=float(solvers.causal_entropy(rho)),
        diagnostics=diag, modes=tuple(modes),
    )
