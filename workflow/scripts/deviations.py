"""Rule deviations: paper_tables/DEVIATIONS.md, every published cell outside the tolerance with its reason.

Reasons come from tests/replication/known_deviations.yaml (established: quoted numbers recomputed from
committed files by reward_privacy.evidence; argued: no committed number backs them).
"""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy import evidence, replication  # noqa: E402
from reward_privacy.io_utils import write_text  # noqa: E402


def main(sm) -> None:
    tables = replication.read_tables({t: getattr(sm.input, t) for t in replication.TABLES})
    devs = replication.read_deviations(sm.input.deviations)
    cells = replication.cell_table(tables, devs, replication.read_protocol_effects(sm.input.effects))
    write_text(sm.output.md, evidence.render_deviations(cells, devs, replication.TOLERANCE))


main(snakemake)  # noqa: F821
