"""Rule docs_report: copy a rendered report into docs/reports/ with stable cell ids (byte-stable HTML)."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from pathlib import Path  # noqa: E402

from reward_privacy.io_utils import write_text  # noqa: E402
from reward_privacy.reports import stable_cell_ids  # noqa: E402


def main(sm) -> None:
    write_text(sm.output[0], stable_cell_ids(Path(sm.input.html).read_text(encoding="utf-8")))


main(snakemake)  # noqa: F821
