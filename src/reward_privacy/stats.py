"""Seeded percentile-bootstrap confidence intervals over seeds (own implementation, numpy Generator).

The unit of resampling is the seed: ``values[k]`` is one seed's summary (for the paper's tables, the mean
over the constraint grid r in {0.1, ..., 1.0} of that seed's runs). ``bootstrap_ci`` resamples seeds with
replacement ``n_boot`` times and returns the mean and the (alpha/2, 1 - alpha/2) percentiles of the
resampled means. Same inputs and seed -> same numbers (no global RNG state is touched).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CI", "bootstrap_ci", "seed_means"]


@dataclass(frozen=True)
class CI:
    """A mean with its bootstrap interval; ``n`` = number of seeds it came from."""

    mean: float
    low: float
    high: float
    n: int


def bootstrap_ci(values: np.ndarray, *, n_boot: int = 10_000, confidence: float = 0.95, seed: int = 0) -> CI:
    """Percentile bootstrap of the mean of ``values`` (K,) over its K entries (seeds).

    NaN entries are dropped first. K = 0 gives NaNs; K = 1 gives a zero-width interval at the value.
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence: {confidence!r} must lie in (0, 1)")
    if int(n_boot) < 1:
        raise ValueError(f"n_boot: {n_boot!r} must be a positive integer")
    v = v[np.isfinite(v)]
    k = v.size
    if k == 0:
        return CI(float("nan"), float("nan"), float("nan"), 0)
    mean = float(v.mean())
    if k == 1:
        return CI(mean, mean, mean, 1)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, k, size=(int(n_boot), k))  # idx[b, j]: the seed drawn j-th in resample b
    boot = v[idx].mean(axis=1)  # (n_boot,)
    alpha = 1.0 - confidence
    low, high = np.quantile(boot, [alpha / 2.0, 1.0 - alpha / 2.0])
    return CI(mean, float(low), float(high), k)


def seed_means(per_run: np.ndarray) -> np.ndarray:
    """Mean over the last axis (constraint points) of a (K, R) array of per-run values -> (K,)."""
    a = np.asarray(per_run, dtype=np.float64)
    if a.ndim != 2:
        raise ValueError(f"per_run: shape {a.shape} must be (seeds, points)")
    return np.nanmean(a, axis=1)
