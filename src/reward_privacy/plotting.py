"""One figure style for the workbench: Agg backend, seaborn theme, byte-stable PDF and PNG.

``savefig(fig, stem)`` writes ``stem.pdf`` and ``stem.png`` atomically with fixed metadata (no creation
date, fixed producer), so regenerating a figure from the same table gives the same bytes.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import seaborn as sns  # noqa: E402

from reward_privacy.mdp import atomic_write_bytes  # noqa: E402

__all__ = ["PALETTE", "band", "savefig", "setup", "threshold_diagonal"]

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
