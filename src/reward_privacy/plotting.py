"""One figure style for the workbench: Agg backend, seaborn theme, byte-stable PDF and PNG.

``savefig(fig, stem)`` writes ``stem.pdf`` and ``stem.png`` atomically with fixed metadata (no creation
date, fixed producer), so regenerating a figure from the same table gives the same bytes.

Figure builders that take tables (DataFrames) and return a Figure: ``replication_scatter`` (paper vs ours
per published cell, coloured by verdict), ``observer_strength_figure``; the continuous tasks' ``continuous_return_panel`` (return vs r with intervals and the E_min line) and
``point_map_panel`` (a state-visitation histogram on the point-mass map: walls, reward bumps' centres);
grid drawing for Figure 3:
``grid_decor`` (walls, doors, rooms of a grid MDP) and ``occupancy_panel``; ``figure_legend`` (one legend
for all panels, labels deduplicated).
"""

from __future__ import annotations

import dataclasses
import io
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import seaborn as sns  # noqa: E402

from reward_privacy.mdp import atomic_write_bytes  # noqa: E402

__all__ = [
    "PALETTE",
    "DOOR_COLOR",
    "VERDICT_COLORS",
    "WALL_COLOR",
    "GridDecor",
    "band",
    "figure_legend",
    "grid_decor",
    "observer_strength_figure",
    "constraint_level",
    "continuous_return_panel",
    "point_map_panel",
    "occupancy_figure",
    "occupancy_panel",
    "replication_scatter",
    "savefig",
    "setup",
    "threshold_diagonal",
]

PALETTE = {
    "meir": "#1f77b4",
    "mm": "#d62728",
    "dqfn": "#2ca02c",
    "observer": "#9467bd",
    "threshold": "#555555",
}

_PDF_META = {"CreationDate": None, "ModDate": None, "Producer": "reward-privacy", "Creator": "reward-privacy"}
_PNG_META = {"Software": "reward-privacy"}


def setup() -> None:
    """Apply the project style (seaborn whitegrid, paper context, fixed fonts and hash salt)."""
    sns.set_theme(context="paper", style="whitegrid", font="DejaVu Sans")
    plt.rcParams.update({
        "figure.dpi": 100,
        "savefig.dpi": 150,
        "svg.hashsalt": "reward-privacy",
        "pdf.fonttype": 42,
        "axes.titlesize": 9,
        "axes.labelsize": 8,
        "legend.fontsize": 7,
        "xtick.labelsize": 7,
        "ytick.labelsize": 7,
    })


def savefig(fig: plt.Figure, stem: str | os.PathLike, formats: Sequence[str] = ("pdf", "png")) -> list[Path]:
    """Save ``fig`` as ``stem.<fmt>`` for each format, atomically, with deterministic metadata."""
    stem = Path(stem)
    out = []
    for fmt in formats:
        if fmt not in ("pdf", "png"):
            raise ValueError(f"formats: {fmt!r} is not supported; expected 'pdf' or 'png'")
        buf = io.BytesIO()
        meta = _PDF_META if fmt == "pdf" else _PNG_META
        fig.savefig(buf, format=fmt, metadata=meta, bbox_inches="tight")
        path = stem.with_name(stem.name + "." + fmt)
        atomic_write_bytes(path, buf.getvalue())
        out.append(path)
    plt.close(fig)
    return out


def threshold_diagonal(ax: plt.Axes, lo: float = 0.0, hi: float = 1.0) -> None:
    """The paper's 'Reward Threshold' line y = x over [lo, hi]."""
    ax.plot([lo, hi], [lo, hi], ls="--", lw=1.0, color=PALETTE["threshold"], label="Reward threshold")


def band(ax: plt.Axes, x: np.ndarray, mean: np.ndarray, low: np.ndarray, high: np.ndarray, *,
         label: str, color: str | None = None, ls: str = "-", marker: str | None = "o") -> None:
    """A mean curve with a shaded [low, high] band (for example a 95% bootstrap interval)."""
    x = np.asarray(x, dtype=float)
    line, = ax.plot(x, mean, ls=ls, marker=marker, ms=3, lw=1.3, color=color, label=label)
    ax.fill_between(x, low, high, color=line.get_color(), alpha=0.2, lw=0)


def figure_legend(fig: plt.Figure, axes: Sequence[plt.Axes], *, ncol: int = 5, y: float = -0.12) -> None:
    """One legend below the figure with the labels of all ``axes`` (first occurrence of each label kept)."""
    seen: dict[str, object] = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(lab, h)
    if seen:
        fig.legend(list(seen.values()), list(seen), loc="lower center", ncol=min(len(seen), ncol),
                   bbox_to_anchor=(0.5, y))


# ------------------------------------------------------------------ replication scatter
VERDICT_COLORS = {
    "within": "#2ca02c",
    "documented": "#ff7f0e",
    "protocol": "#9467bd",
    "unexplained": "#d62728",
}
_TABLE_MARKERS = {"table1_vs_dqfn": "s", "table3_vs_meir": "o", "table4_anti_rewards": "^"}
_METRIC_TITLES = {"pearson": "Pearson (Table 1 signed, Tables 3-4 |rho|)", "epic": "EPIC distance"}


def replication_scatter(cells, tolerance: Mapping[str, float], *,
                        labels: Mapping[str, str] | None = None) -> plt.Figure:
    """Paper value (x) against ours (y), one panel per metric of ``tolerance``.

    Args:
        cells: ``replication.cell_table`` output (columns table, metric, paper, ours, ci_low, ci_high, verdict).
        tolerance: metric -> half-width of the band drawn around y = x.
        labels: verdict -> legend text (default: the verdict names).

    Error bars: our 95% interval; colour: verdict; marker: table. Cells without a value are not drawn.
    """
    labels = dict(labels or {})
    metrics = list(tolerance)
    fig, axes = plt.subplots(1, len(metrics), figsize=(3.6 * len(metrics), 3.6), squeeze=False)
    for ax, metric in zip(axes[0], metrics, strict=True):
        d = cells[(cells["metric"] == metric) & np.isfinite(cells["ours"].astype(float))]
        tol = float(tolerance[metric])
        vals = np.concatenate([d["paper"], d["ours"], d["ci_low"], d["ci_high"]]).astype(float) if len(d) else [0, 1]
        vals = np.asarray(vals)[np.isfinite(vals)]
        lo, hi = min(0.0, float(vals.min()) - 0.05), max(1.0 if metric == "pearson" else 0.8, float(vals.max()) + 0.05)
        xs = np.array([lo, hi])
        ax.fill_between(xs, xs - tol, xs + tol, color="#999999", alpha=0.2, lw=0, label=f"tolerance +/- {tol:g}")
        ax.plot(xs, xs, ls="--", lw=0.8, color=PALETTE["threshold"])
        for verdict, color in VERDICT_COLORS.items():
            for table, marker in _TABLE_MARKERS.items():
                g = d[(d["verdict"] == verdict) & (d["table"] == table)]
                if g.empty:
                    continue
                y = g["ours"].to_numpy(float)
                err = np.vstack([y - g["ci_low"].to_numpy(float), g["ci_high"].to_numpy(float) - y])
                ax.errorbar(g["paper"], y, yerr=np.clip(np.nan_to_num(err), 0, None), fmt=marker, ms=3.5,
                            color=color, ecolor=color, elinewidth=0.7, capsize=0, alpha=0.9, lw=0)
        n_in = int((d["verdict"] == "within").sum())
        ax.set_title(f"{_METRIC_TITLES.get(metric, metric)}: {n_in} of {len(d)} within")
        ax.set_xlabel("paper")
        ax.set_ylabel("ours (mean, 95% interval)")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_aspect("equal")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    drawn = np.isfinite(cells["ours"].astype(float))
    counts = cells.loc[drawn, "verdict"].value_counts()
    handles = [Line2D([], [], ls="", marker="o", color=c, label=f"{labels.get(v, v)} ({int(counts.get(v, 0))})")
               for v, c in VERDICT_COLORS.items()]
    if not drawn.all():
        handles.append(Line2D([], [], ls="", label=f"not drawn: {int((~drawn).sum())} cells without a value"))
    handles += [Line2D([], [], ls="", marker=m, color="#444444", label=t.split("_")[0].replace("table", "Table "))
                for t, m in _TABLE_MARKERS.items() if (cells["table"] == t).any()]
    handles.append(Patch(color="#999999", alpha=0.4, label="tolerance band"))
    fig.legend(handles=handles, loc="lower center", ncol=4, bbox_to_anchor=(0.5, -0.1))
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------ grid worlds (Figure 3)
@dataclasses.dataclass(frozen=True)
class GridDecor:
    """What a grid MDP's map shows besides a heat map.

    Attributes:
        wall: (rows, cols) bool, True on wall cells.
        door: (rows, cols) bool, True on free cells in a mostly-wall row or column (openings).
        room: (rows, cols) int, room label 0..k-1 of each free non-door cell, -1 elsewhere.
        room_means: (k,) mean state reward over each room's cells.
        room_centres: (k, 2) (row, col) centroid of each room.
    """

    wall: np.ndarray
    door: np.ndarray
    room: np.ndarray
    room_means: np.ndarray
    room_centres: np.ndarray


def grid_decor(P: np.ndarray, start: np.ndarray, reward: np.ndarray, grid_shape: tuple[int, int]) -> GridDecor:
    """Walls, doors and rooms of a grid MDP from its model alone.

    Args:
        P: (S, A, S) transitions; start: (S,); reward: (S,) state reward; grid_shape: (rows, cols), S = rows*cols.

    A wall is a cell with zero start probability that no other cell can move into; a door is a free cell
    on a wall line (a row or column with at least max(2, half the largest line's count) walls); rooms are
    the 4-connected components of the remaining free cells (none when there are no walls: a Frozen Lake
    gets an empty decoration).
    """
    from scipy import ndimage

    rows, cols = (int(v) for v in grid_shape)
    S = rows * cols
    P = np.asarray(P, dtype=float)
    if P.shape[0] != S or np.shape(start) != (S,) or np.shape(reward) != (S,):
        raise ValueError(f"grid_decor: P {P.shape}, start {np.shape(start)}, reward {np.shape(reward)} do not "
                         f"match grid {rows}x{cols} ({S} states)")
    inflow = P.sum(axis=1)  # (S, S): mass from s into s2 over actions
    np.fill_diagonal(inflow, 0.0)
    wall = ((np.asarray(start) == 0) & (inflow.sum(axis=0) == 0)).reshape(rows, cols)
    if not wall.any():
        return GridDecor(wall, np.zeros_like(wall), np.full((rows, cols), -1), np.zeros(0), np.zeros((0, 2)))
    row_w, col_w = wall.sum(axis=1), wall.sum(axis=0)
    need = max(2.0, 0.5 * max(row_w.max(), col_w.max()))
    wall_line = (row_w >= need)[:, None] | (col_w >= need)[None, :]
    door = ~wall & wall_line
    lab, k = ndimage.label(~wall & ~door)
    room = lab - 1
    r = np.asarray(reward, dtype=float).reshape(rows, cols)
    means = np.array([r[room == i].mean() for i in range(k)])
    centres = np.array([np.argwhere(room == i).mean(axis=0) for i in range(k)]).reshape(k, 2)
    return GridDecor(wall, door, room, means, centres)


WALL_COLOR = "#222222"
DOOR_COLOR = "#1f77b4"


def occupancy_panel(ax: plt.Axes, grid: np.ndarray, decor: GridDecor | None = None, *, vmax: float | None = None,
                    cmap: str = "YlOrRd", annotate_rooms: bool = True):
    """Draw a (rows, cols) state quantity as a heat map: walls dark, doors outlined, room means written.

    Returns the image (for a colour bar).
    """
    import matplotlib.colors as mcolors
    from matplotlib.patches import Rectangle

    g = np.asarray(grid, dtype=float)
    wall = np.zeros(g.shape, dtype=bool) if decor is None else decor.wall
    cm = matplotlib.colormaps[cmap].with_extremes(bad=WALL_COLOR)
    im = ax.imshow(np.ma.masked_array(g, mask=wall), cmap=cm, norm=mcolors.Normalize(0.0, vmax),
                   interpolation="nearest")
    if decor is not None:
        for i, j in np.argwhere(decor.door):
            ax.add_patch(Rectangle((j - 0.45, i - 0.45), 0.9, 0.9, fill=False, ec=DOOR_COLOR, lw=1.4, ls="-"))
        if annotate_rooms:
            for m, (ci, cj) in zip(decor.room_means, decor.room_centres, strict=True):
                ax.text(cj, ci, f"{m:+.2f}", ha="center", va="center", fontsize=6, color="black",
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75})
    ax.set_xticks([])
    ax.set_yticks([])
    ax.grid(False)
    return im


# ------------------------------------------------------------------ observer strength
_STRENGTH_LABELS = {"pearson_abs": "|Pearson|", "epic": "EPIC", "rollout": "observer's return (normalised)",
                    "fit_converged": "share of fits converged"}


def observer_strength_figure(table, *, metrics: Sequence[str] = ("pearson_abs", "epic", "rollout"),
                             observers: Sequence[str] | None = None,
                             algorithm_colors: Mapping[str, str] | None = None,
                             names: Mapping[str, str] | None = None) -> plt.Figure:
    """Rows: metrics (plus fit convergence where any is present); columns: envs; x: observer; one point
    per algorithm with its 95% interval.

    Args:
        table: ``replication.observer_strength_table`` output.
    """
    names = dict(names or {})
    colors = dict(algorithm_colors or {"meir": PALETTE["meir"], "mm_tau_kl": PALETTE["mm"]})
    rows = list(metrics) + (["fit_converged"] if np.isfinite(table["fit_converged"].astype(float)).any() else [])
    envs = sorted(table["env"].unique()) or [""]
    obs = list(observers) if observers is not None else list(dict.fromkeys(table["observer"]))
    algos = list(dict.fromkeys(table["algorithm"]))
    fig, axes = plt.subplots(len(rows), len(envs), figsize=(3.0 * len(envs) + 0.6, 2.0 * len(rows)), squeeze=False,
                             sharex=True)
    x = np.arange(len(obs))
    width = 0.5 / max(len(algos), 1)
    for j, env in enumerate(envs):
        d = table[table["env"] == env]
        for i, m in enumerate(rows):
            ax = axes[i][j]
            for k, algo in enumerate(algos):
                g = d[d["algorithm"] == algo].set_index("observer").reindex(obs)
                y = g[m].to_numpy(float)
                err = np.vstack([y - g[f"{m}_ci_low"].to_numpy(float), g[f"{m}_ci_high"].to_numpy(float) - y])
                ax.errorbar(x + (k - (len(algos) - 1) / 2) * width, y, yerr=np.clip(np.nan_to_num(err), 0, None),
                            fmt="o", ms=3.5, capsize=2, lw=0, elinewidth=0.9, color=colors.get(algo),
                            label=names.get(algo, algo))
            if m in ("rollout", "fit_converged", "pearson_abs"):
                ax.set_ylim(-0.05, 1.05)
            elif m == "epic":
                ax.set_ylim(bottom=0.0)
            if i == 0:
                ax.set_title(env)
            if j == 0:
                ax.set_ylabel(_STRENGTH_LABELS.get(m, m))
            ax.set_xticks(x)
            ax.set_xlim(-0.6, len(obs) - 0.4)
            ax.set_xticklabels([names.get(o, o) for o in obs], rotation=35, ha="right", rotation_mode="anchor")
    figure_legend(fig, [a for r in axes for a in r], y=-0.04)
    fig.tight_layout()
    return fig


def constraint_level(e_min: float, e_star: float, e_hat: float) -> float:
    """r = (E_min - E_hat) / (E* - E_hat), the constraint as a fraction of the attainable range (NaN if empty)."""
    span = float(e_star) - float(e_hat)
    return (float(e_min) - float(e_hat)) / span if span > 0 else float("nan")


def occupancy_figure(occ, decor: GridDecor | None = None, meta: Mapping | None = None, *,
                     names: Mapping[str, str] | None = None, env_label: str = "") -> plt.Figure:
    """Figure 3: one occupancy map per algorithm on a shared colour scale, with a colour bar.

    Args:
        occ: long table (algorithm, row, col, occupancy), as ``results/aggregate/fig3_occupancy.csv``.
        decor: ``grid_decor`` of the MDP (walls dark, doors outlined, room mean rewards written).
        meta: the dqfn_compare JSON (e_min, e_star, e_hat, sigma, seed, rows, clipped): the constraint
            level goes in the title and each policy's return in its panel title.
        names: algorithm -> panel title.
    """
    names = dict(names or {})
    algos = list(dict.fromkeys(occ["algorithm"]))
    shape = (int(occ["row"].max()) + 1, int(occ["col"].max()) + 1)
    vmax = float(occ["occupancy"].max()) or 1.0
    fig, axes = plt.subplots(1, len(algos), figsize=(2.5 * len(algos) + 0.8, 3.3), squeeze=False,
                             layout="constrained")
    im = None
    e = meta or {}
    scale = (float(e["e_star"]), float(e["e_hat"])) if {"e_star", "e_hat"} <= set(e) else None
    for ax, name in zip(axes[0], algos, strict=True):
        g = occ[occ["algorithm"] == name]
        grid = np.zeros(shape)
        grid[g["row"].to_numpy(int), g["col"].to_numpy(int)] = g["occupancy"].to_numpy(float)
        im = occupancy_panel(ax, grid, decor, vmax=vmax)
        title = names.get(name, name)
        ret = e.get("rows", {}).get(name, {}).get("policy_return")
        if ret is not None and scale is not None:
            title += f"\nreturn {ret:.3g} (r = {constraint_level(ret, *scale):.2f})"
        if name in e.get("clipped", {}):
            title += "\n(E_dp infeasible: at its lowest E_min)"
        ax.set_title(title, fontsize=8)
    cb = fig.colorbar(im, ax=list(axes[0]), fraction=0.025, pad=0.02, shrink=0.8)
    cb.set_label("state occupancy (discounted visits)", fontsize=7)
    head = env_label or "state occupancy"
    if scale is not None and "e_min" in e:
        r = constraint_level(float(e["e_min"]), *scale)
        head += f": E_min = E_dp = {float(e['e_min']):.3g} (r = {r:.2f})"
        bits = [f"{k} {e[k]}" for k in ("sigma", "seed") if k in e]
        if bits:
            head += " [DQFN " + ", ".join(bits) + "]"
    if decor is not None and len(decor.room_means):
        fig.text(0.5, -0.02, "walls dark, doors outlined in blue; numbers: mean true reward over each room's cells",
                 ha="center", va="top", fontsize=7)
    fig.suptitle(head, fontsize=9)
    return fig


# ------------------------------------------------------------------ continuous tasks (figB)
def continuous_return_panel(ax: plt.Axes, table, task: str, planners: Sequence[str] = ("mm", "meir")) -> None:
    """Normalised return ``(E - E_hat) / (E* - E_hat)`` vs r of ``task``'s rows of the continuous table:
    mean and interval over seeds per planner; E_min is the diagonal (normalised, E_min = r)."""
    t = table[table["task"] == task].sort_values("r")
    for planner in planners:
        d = t[t["planner"] == planner]
        if len(d):
            band(ax, d["r"].to_numpy(), d["return_norm_mean"].to_numpy(), d["return_norm_low"].to_numpy(),
                 d["return_norm_high"].to_numpy(), label=planner.upper(), color=PALETTE.get(planner))
    threshold_diagonal(ax)
    ax.lines[-1].set_label("E_min")
    ax.set_xlabel("r")
    ax.set_ylabel("normalised true return")
    ax.set_title(task)


def point_map_panel(ax: plt.Axes, counts: np.ndarray, x0_edges: np.ndarray, x1_edges: np.ndarray, *,
                    vertical: np.ndarray, horizontal: np.ndarray, centres: np.ndarray, title: str = "",
                    vmax: float | None = None, cmap: str = "YlOrRd"):
    """A state-visitation histogram (x0 bins, x1 bins) on the point-mass map: walls as segments
    (``vertical[k] = (x0, lo, hi)``, ``horizontal[k] = (x1, lo, hi)``), bump centres as crosses.
    The colour scale is a square-root one (``PowerNorm(0.5)``), so a policy that spreads out stays visible
    beside one that parks. Returns the image (for a colour bar)."""
    import matplotlib.colors as mcolors

    c = np.asarray(counts, dtype=float)
    frac = c / c.sum() if c.sum() > 0 else c
    im = ax.imshow(frac.T, origin="lower", extent=(x0_edges[0], x0_edges[-1], x1_edges[0], x1_edges[-1]),
                   cmap=cmap, norm=mcolors.PowerNorm(0.5, vmin=0.0, vmax=vmax), interpolation="nearest",
                   aspect="equal")
    for x, lo, hi in np.asarray(vertical, dtype=float).reshape(-1, 3):
        ax.plot([x, x], [lo, hi], color=WALL_COLOR, lw=2.0)
    for y, lo, hi in np.asarray(horizontal, dtype=float).reshape(-1, 3):
        ax.plot([lo, hi], [y, y], color=WALL_COLOR, lw=2.0)
    cen = np.asarray(centres, dtype=float).reshape(-1, 2)
    ax.scatter(cen[:, 0], cen[:, 1], marker="x", s=30, color=PALETTE["observer"], label="reward bump centre", zorder=3)
    ax.set_xlim(x0_edges[0], x0_edges[-1])
    ax.set_ylim(x1_edges[0], x1_edges[-1])
    ax.set_xticks([])
    ax.set_yticks([])
    ax.grid(False)
    if title:
        ax.set_title(title)
    return im
