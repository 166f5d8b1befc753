"""Rule claims: each claim C1-C13 decided by the pre-registered rules of ``reward_privacy.claims``.

Inputs: the per-run tables ``results/aggregate/{experiment}_runs.csv`` of every experiment, DQFN's
``dqfn_runs.csv`` and Figure 2's ``dqfn_noise_curve.csv``. Outputs: ``claims.json`` (every check's numbers)
and ``claims.md`` (each claim's rule in words before its numbers), both written atomically.
"""
import sys
from pathlib import Path

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import pandas as pd  # noqa: E402

from reward_privacy import claims  # noqa: E402
from reward_privacy.io_utils import write_json, write_text  # noqa: E402


def load(path) -> pd.DataFrame:
    """A long CSV with '' (not 'NA'/'None') as the only missing value (plan-only runs have observer '')."""
    return pd.read_csv(path, keep_default_na=False, na_values=[""])


def main(sm) -> None:
    tables = {Path(p).name[: -len("_runs.csv")]: load(p) for p in sm.input.runs}
    tables["dqfn"] = load(sm.input.dqfn)
    tables["dqfn_curve"] = load(sm.input.dqfn_curve)
    settings = claims.settings_from_config(sm.params.cfg)
    results = claims.evaluate(tables, settings)
    write_json(sm.output.json, claims.to_dict(results))
    write_text(sm.output.md, claims.render_markdown(results, settings))
    for r in results:
        print(f"[claims] {r.id}: {r.verdict}", file=sys.stderr)


main(snakemake)  # noqa: F821
