"""The paper's environments, seed-faithful to the authors' generators, behind one registry.

``make(name, seed, **params) -> TabularMDP``; ``names()`` lists every accepted name. The generator
modules (``envs.random_mdp``, ``envs.frozen_lake``, ...) hold the builders and their helpers.

Base names and their parameters:

- ``random_mdp`` (n_states=None, n_actions=None): :func:`.random_mdp.random_mdp`;
- ``frozen_lake`` (size=5): :func:`.frozen_lake.frozen_lake`;
- ``four_rooms`` (room_size=4, n_doors=None | int | "random"): :func:`.four_rooms.four_rooms`;
- ``four_rooms_minigrid``: :func:`.four_rooms_minigrid.four_rooms_minigrid`;
- ``cyber_mtd`` (seed = version 0..9): :func:`.cyber_mtd.cyber_mtd`;
- ``cyber_mtd_paper`` (seed = AD network 0..9, noise=0.0): :func:`.cyber_mtd.cyber_mtd_paper`;
- ``open_grid`` (side=10, slip=0.2, horizon=200, gamma=0.99, n_bumps=8): :func:`.open_grid.open_grid`,
  an open grid of any size with a sparse (CSR) P (not a paper environment: the scaling benchmark's).

Paper aliases (the keys of ``targets.yaml``): ``frozen_lake_5x5``, ``frozen_lake_10x10``,
``four_rooms_9x9`` (room_size 4), ``four_rooms_13x13`` (room_size 6), ``cyber_security``
(= ``cyber_mtd``); ``random_mdp`` is its own alias.

Continuous-state tasks have their own type and registry: ``make_task(name, seed) -> ContinuousTask``
and ``task_names()`` (:mod:`.tasks`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..mdp import TabularMDP
from . import cyber_mtd, four_rooms, four_rooms_minigrid, frozen_lake, open_grid, random_mdp
from .four_rooms_minigrid import render_four_rooms
from .tasks import ContinuousTask, make_task, task_names

__all__ = ["ALIASES", "BASE_NAMES", "ContinuousTask", "make", "make_task", "names", "render_four_rooms", "task_names"]

_BUILDERS: dict[str, tuple[Callable[..., TabularMDP], tuple[str, ...]]] = {
    "random_mdp": (random_mdp.random_mdp, ("n_states", "n_actions")),
    "frozen_lake": (frozen_lake.frozen_lake, ("size",)),
    "four_rooms": (four_rooms.four_rooms, ("room_size", "n_doors")),
    "four_rooms_minigrid": (four_rooms_minigrid.four_rooms_minigrid, ()),
    "cyber_mtd": (cyber_mtd.cyber_mtd, ("noise", "weights", "horizon")),
    "cyber_mtd_paper": (cyber_mtd.cyber_mtd_paper, ("noise", "weights")),
    "open_grid": (open_grid.open_grid, ("side", "slip", "horizon", "gamma", "n_bumps")),
}
BASE_NAMES = tuple(_BUILDERS)

# alias -> (base name, fixed parameters)
ALIASES: dict[str, tuple[str, dict[str, Any]]] = {
    "frozen_lake_5x5": ("frozen_lake", {"size": 5}),
    "frozen_lake_10x10": ("frozen_lake", {"size": 10}),
    "four_rooms_9x9": ("four_rooms", {"room_size": 4}),
    "four_rooms_13x13": ("four_rooms", {"room_size": 6}),
    "cyber_security": ("cyber_mtd", {}),
}


def names() -> list[str]:
    """Every name ``make`` accepts: the base names, then the paper aliases."""
    return list(BASE_NAMES) + list(ALIASES)


def make(name: str, seed: int, **params: Any) -> TabularMDP:
    """Build environment ``name`` for ``seed`` (the version / network index for the cyber MDPs).

    Raises ValueError for an unknown name, an unknown or conflicting parameter, or a value out of
    range (each message lists what is allowed).
    """
    if name in ALIASES:
        base, fixed = ALIASES[name]
        for k, v in fixed.items():
            if k in params and params[k] != v:
                raise ValueError(f"{k}: {params[k]!r} conflicts with environment {name!r}, which fixes {k}={v!r}")
        params = {**params, **fixed}
    elif name in _BUILDERS:
        base = name
    else:
        raise ValueError(f"environment name: {name!r} is unknown; known: {', '.join(names())}")
    builder, allowed = _BUILDERS[base]
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ValueError(
            f"params: {unknown} not accepted by {name!r}; allowed: {list(allowed) if allowed else 'none'}"
        )
    return builder(seed, **params)
