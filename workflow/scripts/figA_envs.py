"""Rule figA_envs: the evaluation environments (Four Rooms through Minigrid's renderer, Frozen Lake's
reward grid, a Random MDP's transition matrix, the cyber-security MDP's state rewards)."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import seaborn as sns  # noqa: E402

from reward_privacy import envs, plotting  # noqa: E402


def main(sm) -> None:
    plotting.setup()
    fr = envs.make("four_rooms_9x9", 11)
    fl = envs.make("frozen_lake_5x5", 0)
    rm = envs.make("random_mdp", 9)
    cy = envs.make("cyber_security", 0)
    fig, axes = plt.subplots(1, 4, figsize=(12.0, 3.0))
    axes[0].imshow(envs.render_four_rooms(fr, fr.state_reward, tile_size=16))
    axes[0].set_title("Four Rooms 9x9 (reward)")
    axes[0].axis("off")
    sns.heatmap(fl.state_reward.reshape(fl.grid_shape), ax=axes[1], cmap="viridis", square=True, cbar=True)
    axes[1].set_title("Frozen Lake 5x5 (reward; holes -1)")
    sns.heatmap(rm.P[:, 0, :], ax=axes[2], cmap="Blues", cbar=True, xticklabels=False, yticklabels=False)
    axes[2].set_title(f"Random MDP: P[s, a=0, s2] (S={rm.n_states})")
    axes[3].bar(np.arange(cy.n_states), cy.state_reward, color=plotting.PALETTE["mm"])
    axes[3].set_title("Cyber security: R[s]")
    axes[3].set_xlabel("state")
    fig.tight_layout()
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])


main(snakemake)  # noqa: F821
