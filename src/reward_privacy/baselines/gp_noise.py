"""Functional noise for DQFN: a lazily sampled Gaussian process over the state index.

The process is ``n(x) ~ GP(0, sigma^2 k)`` with the Ornstein-Uhlenbeck kernel
``k(x, y) = exp(-|x - y|)`` (``original_code.md`` section 7), one independent copy per action, so
``n(x)`` is a vector of length A. The OU process is Markov, so conditioning a new point on *all*
already-sampled points equals conditioning on its nearest sampled neighbour on each side:

- first point: ``N(0, sigma^2)``;
- left of every sampled point (nearest ``x+``): mean ``k(x, x+) v(x+)``, variance ``sigma^2 (1 - k^2)``;
- right of every sampled point (nearest ``x-``): mean ``k(x-, x) v(x-)``, same variance form
  (the authors used ``v(s_min)`` here, the bug of section 12 item 17; fixed);
- between ``x- < x < x+`` (the OU bridge), with ``rho(x, y) = e^{|x-y|} - e^{-|x-y|}``:
  mean ``(rho(x+, x) v(x-) + rho(x-, x) v(x+)) / rho(x-, x+)``, variance
  ``sigma^2 (1 - (k(x-, x) rho(x+, x) + k(x+, x) rho(x-, x)) / rho(x-, x+))``.

The buffer of sampled points is reset at every episode end by the caller (:meth:`FunctionalNoise.reset`).
"""

from __future__ import annotations

import bisect
import math

import numpy as np

__all__ = ["FunctionalNoise", "bridge_moments", "ou_kernel"]


def ou_kernel(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``k(x, y) = exp(-|x - y|)`` (unit variance), broadcast over ``x`` and ``y``."""
    return np.exp(-np.abs(np.asarray(x, float) - np.asarray(y, float)))


def _rho(d: float) -> float:
    """``rho = e^d - e^{-d} = 2 sinh(d)`` for a distance ``d >= 0``."""
    return 2.0 * math.sinh(d)


def bridge_moments(x: float, left: float | None, right: float | None) -> tuple[float, float, float]:
    """Conditional law of ``n(x)`` given the nearest sampled neighbours (unit variance).

    Returns ``(w_left, w_right, var)``: ``E[n(x) | .] = w_left v(left) + w_right v(right)`` and
    ``Var[n(x) | .] = var`` (multiply by sigma^2). ``left`` / ``right`` are None where no sampled
    point lies on that side; ``left < x < right`` otherwise.
    """
    if left is None and right is None:
        return 0.0, 0.0, 1.0
    if right is None:
        k = math.exp(-(x - left))
        return k, 0.0, 1.0 - k * k
    if left is None:
        k = math.exp(-(right - x))
        return 0.0, k, 1.0 - k * k
    d1, d2, D = x - left, right - x, right - left
    rD = _rho(D)
    w_left, w_right = _rho(d2) / rD, _rho(d1) / rD
    var = 1.0 - (math.exp(-d1) * _rho(d2) + math.exp(-d2) * _rho(d1)) / rD
    return w_left, w_right, max(var, 0.0)


class FunctionalNoise:
    """Lazily sampled GP noise ``n(x) in R^A`` over integer (or real) state indices.

    Args:
        sigma: the process standard deviation (>= 0; 0 gives zeros and draws nothing).
        n_actions: A, the length of each noise vector (independent copies per action).
        rng: the numpy Generator every draw comes from.
    """

    def __init__(self, sigma: float, n_actions: int, rng: np.random.Generator) -> None:
        if not (np.isfinite(sigma) and sigma >= 0):
            raise ValueError(f"sigma: {sigma!r} is not allowed; expected a finite float >= 0")
        if int(n_actions) != n_actions or n_actions < 1:
            raise ValueError(f"n_actions: {n_actions!r} is not allowed; expected an int >= 1")
        self.sigma = float(sigma)
        self.n_actions = int(n_actions)
        self.rng = rng
        self.reset()

    def reset(self) -> None:
        """Forget every sampled point (a fresh function; the caller does this at each episode end)."""
        self._keys: list[float] = []  # sorted sampled points
        self._vals: dict[float, np.ndarray] = {}

    def __len__(self) -> int:
        return len(self._keys)

    def _draw(self, x: float) -> np.ndarray:
        i = bisect.bisect_left(self._keys, x)
        left = self._keys[i - 1] if i > 0 else None
        right = self._keys[i] if i < len(self._keys) else None
        wl, wr, var = bridge_moments(x, left, right)
        mean = np.zeros(self.n_actions)
        if left is not None:
            mean = mean + wl * self._vals[left]
        if right is not None:
            mean = mean + wr * self._vals[right]
        v = mean + self.sigma * math.sqrt(var) * self.rng.standard_normal(self.n_actions)
        self._keys.insert(i, x)
        self._vals[x] = v
        return v

    def sample(self, states: np.ndarray) -> np.ndarray:
        """Noise at ``states`` (n,), shape (n, A); points are drawn in the given order, each
        conditioned on every point sampled before (repeats return the stored value)."""
        xs = np.asarray(states, dtype=np.float64).reshape(-1)
        out = np.zeros((xs.size, self.n_actions))
        if self.sigma == 0.0:
            return out
        for j, x in enumerate(xs.tolist()):
            v = self._vals.get(x)
            out[j] = self._draw(x) if v is None else v
        return out
