# %% [markdown]
# # Observer strength
# The same private policies (MEIR and MM with the tau-KL anti-reward) against the paper's MCE-IRL
# (`mce_paper`), an exactly solved one-hot MCE-IRL (`mce_exact`), IQ-Learn with 10 demonstrations and the
# deception-aware IRL^max / IRL^random. How much of MM's privacy survives a stronger observer?

# %% tags=["parameters"]
summary_csv = "results/aggregate/strength_summary.csv"
curves_csv = "results/aggregate/strength_curves.csv"

# %%
import matplotlib.pyplot as plt
import pandas as pd

s = pd.read_csv(summary_csv)
for metric in ("pearson_abs", "epic", "rollout"):
    t = s[s["metric"] == metric].pivot_table(index=["env", "algorithm"], columns="observer", values="mean")
    print(f"\n{metric} (mean over seeds and r >= 0.1)")
    print(t.round(3).to_string())

# %%
c = pd.read_csv(curves_csv)
c = c[c["metric"] == "rollout"]
envs = sorted(c["env"].unique())
fig, axes = plt.subplots(1, len(envs), figsize=(3.5 * len(envs), 3), squeeze=False)
for ax, env in zip(axes[0], envs):
    for (algo, obs), g in c[c["env"] == env].groupby(["algorithm", "observer"]):
        ax.plot(g["r"], g["mean"], label=f"{obs} on {algo}", ls="-" if algo == "meir" else "--")
    ax.plot([0, 1], [0, 1], ":", color="grey")
    ax.set_title(env)
    ax.set_xlabel("r")
axes[0][0].set_ylabel("observer's normalised true return")
axes[0][-1].legend(fontsize=6)
plt.show()
