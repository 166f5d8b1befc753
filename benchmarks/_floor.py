"""The pinned work of a Table 3 cell's MCE-IRL fits, for ``bench_vs_anchor.py``: the calls whose bits the
committed tables depend on and that no faster code can replace with the same bits, replayed alone with
the cell's own shapes and iteration counts.

Per fit (one seed's 11 runs) and per iteration ``it`` with ``B`` runs still running (the fit's
``n_iter``):

- the learner-occupancy kernel's BLAS products on a dense P (``H - 1`` products ``(S*A, S)(S, B)`` and
  ``terms - 1`` products ``(S, S*A)(S*A, B)``, through numba's ``np.dot`` as the kernel calls them);
  OpenBLAS's rounding depends on the block and tail structure of the product, so they stay its own;
- the kernel's ``exp`` and ``log`` polynomials as flat vectorised passes (``H`` passes over the
  ``S*A*B`` entries and over the ``S*B`` sums): the same operations, in the fastest layout;
- the reward net's four products (``torch.matmul`` / ``torch.bmm``, MKL's rounding) and Adam's four
  ``torch.sqrt`` calls (MKL's root, not IEEE-rounded).

Not counted (so the floor is a lower bound): the planning, the softmax's other passes (max, subtract,
sum, divide), the Q and occupancy updates, Adam's and the ReLU's compiled passes, torch's reductions and
the per-iteration Python. A bit-identical implementation that keeps these library calls spends at least
the floor, so ``anchor / floor`` bounds how far its cell can get below the anchor's. Not a benchmark itself.
"""

from __future__ import annotations

import dataclasses

import numba
import numpy as np
import torch

from reward_privacy.observers import _mce_kernel, mce_paper

DTYPE = torch.float64


@numba.njit(cache=True)
def _dense_products(Pf, PfT, V, X, H, terms):  # pragma: no cover (compiled)
    """The dense kernel's products of one call: ``H - 1`` of ``Pf V`` and ``terms - 1`` of ``PfT X``."""
    acc = 0.0
    for _ in range(H - 1):
        acc += np.dot(Pf, V)[0, 0]
    for _ in range(terms - 1):
        acc += np.dot(PfT, X)[0, 0]
    return acc


@dataclasses.dataclass(frozen=True)
class FitShape:
    """One ``mce_paper`` fit of a cell: its kernel, features ``phi`` (S, F), hidden width and per-run
    iteration counts ``n_iter`` (B,)."""

    kernel: _mce_kernel.LearnerOccupancy
    phi: torch.Tensor
    hidden: int
    n_iter: np.ndarray


def fit_shape(mdp, state_occupancies: np.ndarray, seeds: list[int]) -> FitShape:
    """Run the fit once (``mce_paper.fit_batch_info``, the defaults the cell uses) and keep its shape."""
    fit = mce_paper.fit_batch_info(mdp, state_occupancies, seeds)
    cfg = mce_paper.DEFAULTS
    kern = _mce_kernel.LearnerOccupancy(mdp.transitions, mdp.start, mdp.gamma, mdp.horizon, n_actions=mdp.n_actions)
    phi = torch.as_tensor(mdp.features(cfg["features"]), dtype=DTYPE)
    return FitShape(kern, phi, int(cfg["hidden"]), np.asarray(fit.n_iter).copy())


def _net_operands(S: int, F: int, Hd: int, B: int) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(0)
    rnd = lambda *shape: torch.rand(*shape, generator=g, dtype=DTYPE)  # noqa: E731
    return {"W1": rnd(B, Hd, F), "W2": rnd(B, 1, Hd), "h": rnd(B, S, Hd), "w": rnd(B, S), "d_pre": rnd(B, S, Hd),
            "v_W1": rnd(B, Hd, F), "v_b1": rnd(B, Hd), "v_W2": rnd(B, 1, Hd), "v_b2": rnd(B, 1)}


def replay(shapes: list[FitShape]) -> None:
    """Run the pinned calls of every fit in ``shapes`` (see the module docstring)."""
    for sh in shapes:
        k = sh.kernel
        S, A, H, terms = k.S, k.A, k.H, k.terms
        F = sh.phi.shape[1]
        ops: dict[int, dict] = {}
        for it in range(1, int(sh.n_iter.max()) + 1):
            B = int((sh.n_iter >= it).sum())
            if B not in ops:  # operands made once per batch width (the fit's arrays are live, not rebuilt)
                ops[B] = {"net": _net_operands(k.S_all, F, sh.hidden, B), "V": np.ones((S, B)),
                          "X": np.ones((S * A, B)), "x": np.full(S * A * B, -1.0), "e": np.empty(S * A * B),
                          "z": np.full(S * B, 2.0), "lz": np.empty(S * B)}
            o = ops[B]
            if k.dense:
                _dense_products(k.Pf, k.PfT, o["V"], o["X"], H, terms)
            for _ in range(H):
                _mce_kernel._exp_nonpos(o["x"], o["e"])
                _mce_kernel._log_1_to_a(o["z"], o["lz"])
            n = o["net"]
            h = torch.matmul(sh.phi, n["W1"].transpose(1, 2))
            torch.bmm(n["h"], n["W2"].transpose(1, 2))
            torch.bmm(n["w"][:, None, :], h)
            torch.matmul(n["d_pre"].transpose(1, 2), sh.phi)
            for key in ("v_W1", "v_b1", "v_W2", "v_b2"):
                torch.sqrt(n[key])
