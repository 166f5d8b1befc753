# %% [markdown]
# # Replication report
# Paper vs ours, per published cell (Tables 1, 3, 4) and per claim (C1-C13), with the figures.
# Built by the `report_replication` rule from `paper_tables/` and `figures/`.

# %% tags=["parameters"]
tables = ["table1_vs_dqfn", "table3_vs_meir", "table4_anti_rewards"]
tol = {"pearson": 0.10, "epic": 0.07}

# %%
from pathlib import Path

import pandas as pd
from IPython.display import Image, Markdown, display

frames = []
for t in tables:
    df = pd.read_csv(f"paper_tables/{t}.csv")
    df.insert(0, "table", t)
    frames.append(df)
cells = pd.concat(frames, ignore_index=True)
pub = cells.dropna(subset=["paper"]).copy()
pub["diff"] = pub["mean"] - pub["paper"]
pub["within"] = pub["diff"].abs() <= pub["metric"].map(tol)
print(f"{int(pub['within'].sum())} of {len(pub)} published cells within tolerance "
      f"(Pearson {tol['pearson']}, EPIC {tol['epic']})")

# %%
display(pub.round(3))

# %% [markdown]
# ## Claims

# %%
display(Markdown(Path("paper_tables/claims.md").read_text()))

# %% [markdown]
# ## Figures

# %%
for png in sorted(Path("figures").glob("*.png")):
    display(Markdown(f"### {png.stem}"))
    display(Image(filename=str(png)))
