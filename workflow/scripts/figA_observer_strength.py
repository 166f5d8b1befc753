"""Rule figA_observer_strength: MEIR and MM (tau-KL) against each observer, from paper_tables/observer_strength.csv."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import pandas as pd  # noqa: E402

from reward_privacy import plotting, replication  # noqa: E402

NAMES = {"meir": "MEIR", "mm_tau_kl": "MM (tau-KL)", "mce_paper": "MCE-IRL (paper)", "mce_exact": "MCE-IRL (exact)",
         "iq_learn": "IQ-Learn (10 demos)", "irl_max": "IRL^max", "irl_random": "IRL^random"}


def main(sm) -> None:
    plotting.setup()
    table = pd.read_csv(sm.input.table)
    obs = [o for o in replication.STRENGTH_OBSERVERS if o in set(table["observer"])]
    fig = plotting.observer_strength_figure(table, observers=obs, names=NAMES)
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])


main(snakemake)  # noqa: F821
