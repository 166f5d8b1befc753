"""Rule beyond_table: the continuous table (per task, planner, r), its per-run CSV, the grounding table and
the paired MM-against-MEIR privacy table."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy import beyond  # noqa: E402
from reward_privacy.io_utils import read_json, write_csv, write_text  # noqa: E402


def main(sm) -> None:
    runs = beyond.continuous_runs([read_json(f) for f in sm.input.plans], [read_json(f) for f in sm.input.observed])
    table = beyond.continuous_table(runs)
    write_csv(sm.output.runs, runs)
    write_csv(sm.output[0], table)
    write_text(sm.output[1], beyond.continuous_markdown(table, runs))
    g = beyond.grounding_table([read_json(f) for f in sm.input.grounding])
    write_csv(sm.output[2], g)
    write_text(sm.output[3], beyond.grounding_markdown(g))
    paired = beyond.paired_privacy(runs)
    write_csv(sm.output[4], paired)
    write_text(sm.output[5], beyond.paired_privacy_markdown(paired))
    print(f"[beyond_table] {len(runs)} runs, {len(table)} rows; {len(g)} grounding rows", file=sys.stderr)


main(snakemake)  # noqa: F821
