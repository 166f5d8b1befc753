"""The binary search on lambda of Algorithm 3, scalar and batched (lockstep over a grid of E_min).

The authors' constants (``original_code.md`` section 3.1): ``l = 0``, ``r = lam_max = 250``, first
``lam = 125``; after each evaluation ``g = E(lam) - E_min``; stop when ``|g| < tol`` (1e-4) or after
``n_iter`` evaluations; else ``l = lam`` if ``E < E_min`` else ``r = lam`` and ``lam = (l + r) / 2``.
The returned lambda is the last evaluated one, with the quantities computed at it.

One exact shortcut: once ``(l + r) / 2`` rounds to the current lambda (float64 exhaustion, ~50 steps)
every later evaluation would repeat the same lambda with the same outcome, so the search stops there;
the result is bit-identical to running all ``n_iter`` evaluations.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

LAM_MAX = 250.0
TOL = 1e-4


@dataclasses.dataclass(frozen=True)
class SearchResult:
    """lam: last evaluated lambda; value: what ``evaluate`` returned there (E first); lams: every lambda
    evaluated, in order; converged: |g| < tol reached; stalled: float64 fixed point reached."""

    lam: float
    value: tuple[Any, ...]
    lams: tuple[float, ...]
    converged: bool
    stalled: bool

    @property
    def e(self) -> float:
        return float(self.value[0])


def bisect_scalar(
    evaluate: Callable[[float], tuple[Any, ...]],
    e_min: float,
    *,
    n_iter: int,
    tol: float = TOL,
    lam_max: float = LAM_MAX,
) -> SearchResult:
    """Algorithm 3 for one E_min. ``evaluate(lam) -> (E, ...)``."""
    lo, hi, lam = 0.0, float(lam_max), float(lam_max) / 2.0
    lams: list[float] = []
    value: tuple[Any, ...] = ()
    converged = stalled = False
    for _ in range(int(n_iter)):
        value = evaluate(lam)
        lams.append(lam)
        g = float(value[0]) - e_min
        if abs(g) < tol:
            converged = True
            break
        if g < 0:
            lo = lam
        else:
            hi = lam
        new = (lo + hi) / 2.0
        if new == lam:
            stalled = True
            break
        lam = new
    return SearchResult(lams[-1], value, tuple(lams), converged, stalled)


def bisect_batch(
    evaluate: Callable[[np.ndarray], tuple[np.ndarray, ...]],
    e_mins: np.ndarray,
    *,
    n_iter: int,
    tol: float = TOL,
    lam_max: float = LAM_MAX,
) -> list[SearchResult]:
    """Algorithm 3 for B values of E_min in lockstep: one batched ``evaluate(lams (b,)) -> (E (b,), ...)``
    call per iteration over the points still searching. Each point's lambda sequence is the scalar one."""
    e_mins = np.asarray(e_mins, dtype=np.float64).reshape(-1)
    B = e_mins.size
    lo = np.zeros(B)
    hi = np.full(B, float(lam_max))
    lam = np.full(B, float(lam_max) / 2.0)
    active = np.ones(B, dtype=bool)
    lams: list[list[float]] = [[] for _ in range(B)]
    values: list[tuple[Any, ...]] = [()] * B
    converged = np.zeros(B, dtype=bool)
    stalled = np.zeros(B, dtype=bool)
    for _ in range(int(n_iter)):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        out = evaluate(lam[idx])
        E = np.asarray(out[0], dtype=np.float64)
        for k, i in enumerate(idx):
            values[i] = tuple(o[k] for o in out)
            lams[i].append(float(lam[i]))
        g = E - e_mins[idx]
        done = np.abs(g) < tol
        converged[idx[done]] = True
        below = g < 0
        lo[idx] = np.where(below, lam[idx], lo[idx])
        hi[idx] = np.where(below, hi[idx], lam[idx])
        new = (lo[idx] + hi[idx]) / 2.0
        stall = (new == lam[idx]) & ~done
        stalled[idx[stall]] = True
        lam[idx] = np.where(done, lam[idx], new)
        active[idx[done | stall]] = False
    return [
        SearchResult(lams[i][-1], values[i], tuple(lams[i]), bool(converged[i]), bool(stalled[i]))
        for i in range(B)
    ]
