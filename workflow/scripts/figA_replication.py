"""Rule figA_replication: every published cell of Tables 1, 3, 4 as paper value against ours, coloured by verdict."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy import plotting, replication  # noqa: E402


def main(sm) -> None:
    plotting.setup()
    tables = replication.read_tables(list(sm.input.tables))
    cells = replication.cell_table(tables, replication.read_deviations(sm.input.deviations),
                                   replication.read_protocol_effects(sm.input.protocol))
    print(f"[figA_replication] {len(cells)} cells: {replication.verdict_counts(cells)}", file=sys.stderr)
    fig = plotting.replication_scatter(cells, replication.TOLERANCE, labels=replication.VERDICT_LABELS)
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])


main(snakemake)  # noqa: F821
