# %% [markdown]
# # Observer strength
# The same private policies (MEIR and MM with the tau-KL anti-reward) against the paper's MCE-IRL
# (`mce_paper`), an exactly solved one-hot MCE-IRL (`mce_exact`), IQ-Learn with 10 demonstrations and the
# deception-aware IRL^max / IRL^random. How much of MM's privacy survives a stronger observer?
#
# Table: `paper_tables/observer_strength.csv` (mean over seeds and r >= 0.1, 95% bootstrap interval over
# seeds; `fit_converged`: share of observer fits that met their stopping rule, where reported).
# Built by the `report_observer_strength` rule (copied to `docs/reports/`).

# %% tags=["parameters"]
table_csv = "paper_tables/observer_strength.csv"
figure_png = "figures/figA_observer_strength.png"
curves_csv = "results/aggregate/strength_curves.csv"

# %%
import matplotlib.pyplot as plt
import pandas as pd
from IPython.display import Image, Markdown, display

from reward_privacy import replication
from reward_privacy.io_utils import table_markdown

table = pd.read_csv(table_csv, keep_default_na=False, na_values=[""])
display(Image(filename=figure_png))
display(Markdown(table_markdown(replication.observer_strength_markdown(table))))

# %%
# one print per cell: the kernel may split several prints into separate outputs, which changes the HTML
lines = []
for metric in replication.STRENGTH_METRICS:
    t = table.pivot_table(index=["env", "algorithm"], columns="observer", values=metric, sort=False)
    lines += [f"{metric} (mean over seeds and r >= 0.1)", t.round(3).to_string(), ""]
print("\n".join(lines))

# %% [markdown]
# ## Observer's return against the constraint

# %%
c = pd.read_csv(curves_csv, keep_default_na=False, na_values=[""])
c = c[c["metric"] == "rollout"]
envs = sorted(c["env"].unique())
fig, axes = plt.subplots(1, max(len(envs), 1), figsize=(3.5 * max(len(envs), 1), 3), squeeze=False)
for ax, env in zip(axes[0], envs):
    for (algo, obs), g in c[c["env"] == env].groupby(["algorithm", "observer"]):
        ax.plot(g["r"], g["mean"], label=f"{obs} on {algo}", ls="-" if algo == "meir" else "--")
    ax.plot([0, 1], [0, 1], ":", color="grey")
    ax.set_title(env)
    ax.set_xlabel("r")
axes[0][0].set_ylabel("observer's normalised true return")
axes[0][-1].legend(fontsize=6)
plt.show()
