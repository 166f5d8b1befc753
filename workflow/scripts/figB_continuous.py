"""Rule figB: figures/figB_continuous.{pdf,png}: return vs r per task (MM, MEIR, E_min); the private
policies' state visitation (MM and MEIR at the figure's r and seed) on the task's map."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from reward_privacy import plotting  # noqa: E402
from reward_privacy.envs.tasks import make_task  # noqa: E402


def main(sm) -> None:
    f = sm.params.fig
    table = pd.read_csv(sm.input.table)
    tasks = list(dict.fromkeys(table["task"]))
    plotting.setup()
    fig, axes = plt.subplots(1, len(tasks) + 2, figsize=(3.0 * (len(tasks) + 2), 3.0), constrained_layout=True)
    for ax, task in zip(axes, tasks):
        plotting.continuous_return_panel(ax, table, task)
    env = make_task(f["task"], int(f["seed"])).make_env()
    visits = {p: np.load(sm.input[p]) for p in ("mm", "meir")}
    vmax = max(float((v["counts"] / v["counts"].sum()).max()) for v in visits.values())
    for ax, p in zip(axes[len(tasks):], ("mm", "meir")):
        v = visits[p]
        im = plotting.point_map_panel(ax, v["counts"], v["x0_edges"], v["x1_edges"], vertical=env.walls.vertical,
                                      horizontal=env.walls.horizontal, centres=env.bumps.centres, vmax=vmax,
                                      title=f"{p.upper()} visitation (r = {f['fraction']:g}, seed {f['seed']})")
    fig.colorbar(im, ax=list(axes[len(tasks):]), shrink=0.8, label="fraction of visited states")
    plotting.figure_legend(fig, list(axes), ncol=4, y=-0.08)
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])
    env.close()


main(snakemake)  # noqa: F821
