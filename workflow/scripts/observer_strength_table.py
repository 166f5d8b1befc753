"""Rule observer_strength_table: the strength experiment's summary as one row per env x algorithm x observer."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import pandas as pd  # noqa: E402

from reward_privacy import replication  # noqa: E402
from reward_privacy.io_utils import table_markdown, write_csv, write_text  # noqa: E402

NOTE = ("The same private policies (MEIR, MM with the tau-KL anti-reward) observed by each observer. Mean over "
        "seeds and r in {0.1, ..., 1.0}, 95% percentile-bootstrap interval over seeds. |Pearson| and EPIC compare "
        "the recovered reward with the true one (lower |Pearson| / higher EPIC = more private); rollout = true "
        "return of the observer's optimal policy for its reward, normalised to [0, 1]; fit_converged = share of "
        "observer fits that met their stopping rule (n/a: not reported, e.g. IQ-Learn).")


def main(sm) -> None:
    table = replication.observer_strength_table(pd.read_csv(sm.input.summary, keep_default_na=False,
                                                            na_values=[""]))
    write_csv(sm.output.csv, table)
    write_text(sm.output.md, table_markdown(replication.observer_strength_markdown(table),
                                            title="observer_strength", note=NOTE))
    print(f"[observer_strength] {len(table)} rows", file=sys.stderr)


main(snakemake)  # noqa: F821
