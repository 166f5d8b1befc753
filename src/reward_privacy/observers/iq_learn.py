"""IQ-Learn observer: inverse soft-Q learning from demonstrations (chi^2 divergence, ``value_expert``).

The offline form on expert data (the authors' learner never used its replay samples either,
``original_code.md`` section 6.2). A soft Q-network ``Q(s, .)`` (a 64-64 ReLU MLP on the state
features, or a table) with temperature ``alpha`` and soft value ``V(s) = alpha logsumexp(Q(s, .)/alpha)``
minimises, on expert transitions ``(s, a, s2)``,

    L = -E[Q(s, a) - y] + E[V(s) - y] + 1/(4 alpha) E[(Q(s, a) - y)^2],   y = gamma (1 - d) V(s2),

with Adam (lr 1e-4), minibatches of 64. Episodes are truncated at H and have no terminal states, so
``d = 0`` on every transition (the transition out of step H-1 is kept and bootstrapped). Gradients
flow through ``y`` (no target network, as the authors). The two bugs of section 12 item 7 are fixed:
the whole expert batch is used (not 2 samples), and the recovered reward is computed with the model,

    r(s, a) = Q(s, a) - gamma sum_s2 P[s, a, s2] V(s2)      (S, A),

whose state reward is ``mean_a r(s, a)``. The default number of updates, 4688, is the authors'
count ((2e5 - 5e4) steps / (8 envs x train_freq 4)).

Speed: :func:`fit_batch` trains B independent runs (own init, own demonstrations, own minibatches)
at once with batched matrix products; the grid of Figure 4 is B = 22 runs per (env, seed).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import torch

from ..mdp import TabularMDP
from ..progress import NullBar, bar
from ..rollout import Trajectories
from .base import ObserverResult

__all__ = ["fit", "fit_batch", "N_UPDATES_AUTHORS"]

N_UPDATES_AUTHORS = 4688
MODELS = ("mlp", "tabular")


def _transitions(mdp: TabularMDP, trajectories: Any, field: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flatten ``Trajectories(states (n, H+1), actions (n, H))`` into (s, a, s2) arrays of length n*H."""
    try:
        states = np.asarray(trajectories.states)
        actions = np.asarray(trajectories.actions)
    except AttributeError:
        raise ValueError(
            f"{field}: {type(trajectories).__name__} has no states/actions; expected Trajectories("
            "states (n, H+1), actions (n, H))"
        ) from None
    if states.ndim != 2 or actions.ndim != 2 or states.shape != (actions.shape[0], actions.shape[1] + 1):
        raise ValueError(
            f"{field}: states {states.shape} / actions {actions.shape}; expected (n, H+1) and (n, H)"
        )
    if states.shape[0] < 1 or actions.shape[1] < 1:
        raise ValueError(f"{field}: {states.shape[0]} trajectories of {actions.shape[1]} steps; need >= 1 of >= 1")
    S, A = mdp.n_states, mdp.n_actions
    if states.min() < 0 or states.max() >= S or actions.min() < 0 or actions.max() >= A:
        raise ValueError(f"{field}: state ids must lie in [0, {S}) and actions in [0, {A})")
    return states[:, :-1].reshape(-1), actions.reshape(-1), states[:, 1:].reshape(-1)


def _init_mlp(B: int, sizes: Sequence[int], gens: list[torch.Generator]) -> list[torch.Tensor]:
    """Batched Linear layers, each run initialised like ``torch.nn.Linear`` from its own generator.

    Returns [W1 (B, in, out), b1 (B, 1, out), W2, b2, ...] leaf tensors (float32).
    """
    params: list[torch.Tensor] = []
    for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
        bound = 1.0 / np.sqrt(fan_in)
        W = torch.stack([(torch.rand(fan_in, fan_out, generator=g) * 2 - 1) * bound for g in gens])
        b = torch.stack([(torch.rand(1, fan_out, generator=g) * 2 - 1) * bound for g in gens])
        params += [W.requires_grad_(), b.requires_grad_()]
    return params


def _mlp(params: list[torch.Tensor], x: torch.Tensor) -> torch.Tensor:
    """Batched ReLU MLP: x (B, N, F) -> (B, N, A)."""
    h = x
    n = len(params) // 2
    for i in range(n):
        h = torch.baddbmm(params[2 * i + 1], h, params[2 * i])
        if i < n - 1:
            h = torch.relu(h)
    return h


def fit_batch(
    mdp: TabularMDP,
    trajectories: Sequence[Trajectories],
    seeds: Sequence[int],
    *,
    alpha: float = 0.05,
    lr: float = 1e-4,
    batch_size: int = 64,
    n_updates: int = N_UPDATES_AUTHORS,
    hidden: Sequence[int] = (64, 64),
    model: str = "mlp",
    features: str = "rbf50",
    progress: bool = False,
) -> list[ObserverResult]:
    """B independent IQ-Learn runs on one MDP: ``trajectories[b]`` with seed ``seeds[b]``.

    Run b's network init comes from ``torch.Generator().manual_seed(seeds[b])`` and its minibatches
    from ``numpy.random.default_rng(seeds[b])``; runs share nothing but the batched arithmetic.
    ``progress`` shows a bar of the updates on standard error.
    Returns one ``ObserverResult`` per run (reward (S, A), state_reward (S,), diagnostics).
    """
    B = len(trajectories)
    if B < 1 or len(seeds) != B:
        raise ValueError(f"seeds: {len(seeds)} seeds for {B} trajectory sets; expected one seed per set, >= 1")
    if not (np.isfinite(alpha) and alpha > 0):
        raise ValueError(f"alpha: {alpha!r} is not allowed; expected a float > 0")
    if not (np.isfinite(lr) and lr > 0):
        raise ValueError(f"lr: {lr!r} is not allowed; expected a float > 0")
    if int(batch_size) != batch_size or batch_size < 1:
        raise ValueError(f"batch_size: {batch_size!r} is not allowed; expected an int >= 1")
    if int(n_updates) != n_updates or n_updates < 1:
        raise ValueError(f"n_updates: {n_updates!r} is not allowed; expected an int >= 1")
    if model not in MODELS:
        raise ValueError(f"model: {model!r} is unknown; expected one of {MODELS}")
    S, A, gamma = mdp.n_states, mdp.n_actions, float(mdp.gamma)
    data = [_transitions(mdp, tr, f"trajectories[{b}]") for b, tr in enumerate(trajectories)]
    N = data[0][0].size
    if any(d[0].size != N for d in data):
        raise ValueError("trajectories: every run needs the same number of transitions n*H")
    bs = min(int(batch_size), N)
    s_all = np.stack([d[0] for d in data])  # (B, N)
    a_all = np.stack([d[1] for d in data])
    s2_all = np.stack([d[2] for d in data])

    # Minibatch indices: per run, epochs of a fresh permutation, drop_last (as a shuffled DataLoader).
    per_epoch = N // bs
    n_epochs = -(-int(n_updates) // per_epoch)
    idx = np.empty((B, n_epochs * per_epoch * bs), dtype=np.int64)
    for b, seed in enumerate(seeds):
        rng = np.random.default_rng(int(seed))
        perms = np.stack([rng.permutation(N)[: per_epoch * bs] for _ in range(n_epochs)])
        idx[b] = perms.reshape(-1)
    idx = idx[:, : int(n_updates) * bs].reshape(B, int(n_updates), bs).transpose(1, 0, 2)  # (U, B, bs)
    rows = np.arange(B)[:, None]
    s_b = torch.from_numpy(s_all[rows, idx])  # (U, B, bs)
    a_b = torch.from_numpy(a_all[rows, idx])
    s2_b = torch.from_numpy(s2_all[rows, idx])

    gens = [torch.Generator().manual_seed(int(seed)) for seed in seeds]
    if model == "mlp":
        X = torch.as_tensor(mdp.features(features), dtype=torch.float32)  # (S, F)
        params = _init_mlp(B, [X.shape[1], *hidden, A], gens)
        XB = X.expand(B, S, X.shape[1])

        def q_all() -> torch.Tensor:  # (B, S, A)
            return _mlp(params, XB)
    else:
        params = [torch.zeros(B, S, A, requires_grad=True)]

        def q_all() -> torch.Tensor:
            return params[0]

    n_threads = torch.get_num_threads()
    torch.set_num_threads(1)  # tiny batched networks: one thread is fastest; restored below
    try:
        with bar(int(n_updates), f"IQ-Learn ({B} run{'s' * (B != 1)})", progress, unit="update") as pbar:
            losses = _optimise(params, q_all, s_b, a_b, s2_b, alpha=alpha, gamma=gamma, lr=lr, pbar=pbar)
    finally:
        torch.set_num_threads(n_threads)
    return _results(mdp, q_all, losses, seeds, alpha=alpha, gamma=gamma, lr=lr, bs=bs, model=model)


def _optimise(
    params: list[torch.Tensor],
    q_all: Callable[[], torch.Tensor],
    s_b: torch.Tensor,
    a_b: torch.Tensor,
    s2_b: torch.Tensor,
    *,
    alpha: float,
    gamma: float,
    lr: float,
    pbar: Any = None,
) -> np.ndarray:
    """Adam on the summed per-run losses over minibatches ``s_b[u, b, i]`` (U, B, bs); returns each
    run's loss per update, (U, B). ``pbar`` (a progress bar, optional) advances once per update."""
    pbar = NullBar() if pbar is None else pbar
    B = s_b.shape[1]
    opt = torch.optim.Adam(params, lr=lr, fused=True)
    bidx = torch.arange(B)[:, None]
    c_chi = 1.0 / (4.0 * alpha)
    losses = np.empty((s_b.shape[0], B))
    for u in range(s_b.shape[0]):
        Q = q_all()  # all S states at once: cheaper than gathering 2 x bs feature rows when S <= 2 bs
        V = alpha * torch.logsumexp(Q / alpha, dim=-1)  # (B, S)
        s, a, s2 = s_b[u], a_b[u], s2_b[u]
        q_sa = Q[bidx, s, a]  # (B, bs)
        y = gamma * V[bidx, s2]  # d = 0: truncation at H, no terminal states
        td = q_sa - y
        loss_b = -td.mean(-1) + (V[bidx, s] - y).mean(-1) + c_chi * (td**2).mean(-1)  # (B,)
        loss = loss_b.sum()  # runs are independent: d loss / d params_b = d loss_b / d params_b
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        losses[u] = loss_b.detach().numpy()
        pbar.update(1)
    return losses


def _results(
    mdp: TabularMDP,
    q_all: Callable[[], torch.Tensor],
    losses: np.ndarray,
    seeds: Sequence[int],
    *,
    alpha: float,
    gamma: float,
    lr: float,
    bs: int,
    model: str,
) -> list[ObserverResult]:
    """Recovered rewards r = Q - gamma P V of every run (float64)."""
    B = len(seeds)
    with torch.no_grad():
        Q = q_all().double().numpy()  # (B, S, A)
    V = alpha * _logsumexp(Q / alpha)  # (B, S)
    PV = np.einsum("sat,bt->bsa", mdp.P, V)
    reward = Q - gamma * PV
    out = []
    for b in range(B):
        diag = {
            "final_loss": float(losses[-50:, b].mean()),
            "n_updates": int(losses.shape[0]),
            "alpha": float(alpha),
            "lr": float(lr),
            "batch_size": int(bs),
            "model": model,
            "seed": int(seeds[b]),
        }
        out.append(ObserverResult(name="iq_learn", reward=reward[b], state_reward=reward[b].mean(axis=1), diagnostics=diag))
    return out


def _logsumexp(x: np.ndarray) -> np.ndarray:
    m = x.max(axis=-1, keepdims=True)
    return m[..., 0] + np.log(np.exp(x - m).sum(axis=-1))


def fit(mdp: TabularMDP, trajectories: Trajectories, *, seed: int = 0, **params: Any) -> ObserverResult:
    """One IQ-Learn run on ``trajectories`` (``Trajectories(states (n, H+1), actions (n, H))``).

    ``params`` as :func:`fit_batch` (alpha, lr, batch_size, n_updates, hidden, model, features, progress).
    Returns ``ObserverResult(name='iq_learn', reward (S, A), state_reward (S,), diagnostics)``.
    """
    if trajectories is None:
        raise ValueError("trajectories: None; IQ-Learn needs demonstrations (e.g. --demos 10)")
    return fit_batch(mdp, [trajectories], [seed], **params)[0]
