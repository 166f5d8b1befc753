# %% [markdown]
# # Replication report
# Every published cell of Tables 1, 3 and 4 against ours, then the claims C1-C13, then the figures.
# Built by the `report_replication` rule from `paper_tables/` and `figures/` (copied to `docs/reports/`).
#
# **Scatter**: paper value (x) against ours (y) with our 95% bootstrap interval over seeds; grey band:
# the replication suite's tolerance (Pearson 0.10, EPIC 0.07). Colour: within tolerance; documented
# deviation (`tests/replication/known_deviations.yaml`, `paper_tables/DEVIATIONS.md`); protocol effect (a
# protocol switch in `paper_tables/protocol_effects.csv` moves the cell across the band); unexplained miss.

# %% tags=["parameters"]
import os

tables = ["table1_vs_dqfn", "table3_vs_meir", "table4_anti_rewards"]
deviations = os.environ.get("REPLICATION_DEVIATIONS", "tests/replication/known_deviations.yaml")
protocol = "paper_tables/protocol_effects.csv"
scatter = "figures/figA_replication.png"
claims = "paper_tables/claims.md"

# %%
from pathlib import Path

import pandas as pd
from IPython.display import Image, Markdown, display

from reward_privacy import replication

if Path(scatter).exists():
    display(Image(filename=scatter))
else:
    print(f"{scatter} is not built in this run")

# %% [markdown]
# ## Claims

# %%
claims_md = Path(claims).read_text()
head, _, details = claims_md.partition("\n## ")
display(Markdown(head))

# %% [markdown]
# ## Published cells

# %%
cells = replication.cell_table(replication.read_tables([f"paper_tables/{t}.csv" for t in tables]),
                               replication.read_deviations(deviations),
                               replication.read_protocol_effects(protocol))
counts = replication.verdict_counts(cells)
print(f"{counts['within']} of {len(cells)} published cells within tolerance (Pearson "
      f"{replication.TOLERANCE['pearson']}, EPIC {replication.TOLERANCE['epic']}); "
      + ", ".join(f"{replication.VERDICT_LABELS[v]}: {n}" for v, n in counts.items() if v != "within")
      + f"\nprotocol effects file: {protocol if Path(protocol).exists() else 'absent'}")

# %%
pd.set_option("display.max_rows", 200)
display(cells[cells["verdict"] != "within"].round(3))

# %%
display(cells.round(3))

# %% [markdown]
# ## Claims: evidence

# %%
if details:
    display(Markdown("## " + details))

# %% [markdown]
# ## Figures

# %%
for png in sorted(p for p in Path("figures").glob("*.png") if p.name != Path(scatter).name):
    display(Markdown(f"### {png.stem}"))
    display(Image(filename=str(png)))
