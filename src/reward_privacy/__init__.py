"""reward-privacy: keep an agent's reward function private from inverse-RL observers.

Layers: ``mdp`` and ``solvers`` at the bottom; ``envs``, ``anti_rewards``, ``planners``, ``observers``,
``metrics``, ``baselines`` on them; ``cli`` (and the Snakemake ``workflow/``) on top.
"""

from .mdp import TabularMDP, load_npz, save_npz, state_features

__version__ = "0.1.0"
__all__ = ["TabularMDP", "__version__", "load_npz", "save_npz", "state_features"]
