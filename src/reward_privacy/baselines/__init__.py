"""Baselines the paper compares against: DQFN, differentially private Q-learning with functional noise.

Layer: ``baselines`` sits beside ``planners`` and ``observers`` and imports only ``mdp``, ``solvers``,
``envs``, ``rollout`` (and the optional ``reward_privacy.gym`` environment). Submodules are imported
lazily so that ``import reward_privacy.baselines`` does not load torch / stable-baselines3.
"""

from __future__ import annotations

__all__ = ["dqfn", "dqfn_batched", "gp_noise"]
