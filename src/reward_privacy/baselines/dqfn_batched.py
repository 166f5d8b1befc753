"""DQFN for many runs at once: B independent SB3-DQN runs with functional noise, trained in lockstep.

The algorithm is exactly :func:`reward_privacy.baselines.dqfn.train` (stable-baselines3 2.9.2's DQN with
the functional noise of :mod:`~reward_privacy.baselines.gp_noise` in every TD update), re-implemented
on stacked tensors so that the B = ``len(seeds)`` runs of a sigma x seed grid share one Python loop:

- Q-networks: B MLPs ``[F, 64, 64, A]`` with ReLU, the parameters of run b in row b of one flat tensor
  ``theta[b, p]`` (B, P) (:class:`BatchedQNet`; ``torch.baddbmm`` per layer). Initialised as SB3 does
  (``nn.Linear``'s default init after ``torch.manual_seed(seed)``: the same initial weights as
  ``dqfn.train`` with that seed). The observations are the S feature rows, so the online network is
  evaluated on all S states after each update (``q_all``: the greedy table and, gathered, the next
  minibatch's Q), the target network's ``q_all`` is kept from the last hard copy, and the gradient of
  each run's mean Huber loss is back-propagated by hand. Per-run global-norm clipping (max 10), then
  :class:`BatchedAdam` (torch's single-tensor Adam formulas, SB3's defaults betas (0.9, 0.999),
  eps 1e-8): elementwise, so row b is run b's own Adam state.
- Environments: B copies of :class:`reward_privacy.gym.TabularEnv` simulated with numpy (rbf50 rows as
  observations, fixed-length episodes of ``train_horizon`` steps that SB3 bootstraps through: stored
  ``dones`` are 0, the stored next observation is the true ``s_{t+1}``, then the env resets to
  ``s_0 ~ start``); reward ``R[s, a]`` of the pre-transition state (float32, as SB3's buffer stores it).
- Replay buffers: B sets of numpy arrays of state ids (the observation is ``X[s]``, float32).
- The step schedule (:func:`dqn_schedule`) is SB3's: the action at step t is random while
  ``t < learning_starts``, else epsilon-greedy with the rate computed after step t-1 (0 at t = 0);
  after step t (``num_timesteps = t + 1``) the curve point is taken, the target is hard-copied when
  ``(t + 1) % target_update_interval == 0``, and when ``(t + 1) % train_freq == 0`` and
  ``t + 1 > learning_starts`` one gradient step follows (SB3 steps whole rollouts of ``train_freq``).
- Noise: :class:`BatchedFunctionalNoise`, equal value for value to one
  :class:`~reward_privacy.baselines.gp_noise.FunctionalNoise` per run with the same Generator
  (``default_rng([seed, 1])``, as ``dqfn.train``); reset when an episode ended since the last update.

Randomness per run only: its Generators ``default_rng([seed, 1])`` (noise), ``[seed, 2]`` (env,
epsilon, random actions), ``[seed, 3]`` (replay indices), pre-drawn in fixed blocks, and its torch
init seed. So a run's result depends only on (mdp, sigma, seed, hyper-parameters), not on the other runs
in its batch (tested), and is reproducible to the byte. It is not the same random stream as SB3 (which
draws from the global numpy state), so a batched run and ``dqfn.train`` with the same seed are two
samples of the same algorithm, not the same sample. Greedy actions are read from the table
``argmax_a Q(X[s], a)`` recomputed after every gradient step (the values SB3 computes per step, up to
float rounding of the batched matrix products; tests: parameters within 1e-6 of SB3's ``train``).

Speed (``benchmarks/results/learned.json``): 20 full runs (2e5 steps) in 130-160 s on one shared core,
against 133-174 s for one SB3 run.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from .. import _torch_adam, solvers
from ..mdp import TabularMDP
from ..progress import bar
from .dqfn import DQFNResult, _check_int
from .gp_noise import bridge_moments

__all__ = [
    "BatchedAdam",
    "BatchedFunctionalNoise",
    "BatchedQNet",
    "DQNSchedule",
    "dqn_schedule",
    "td_update",
    "train_batch",
    "train_grid",
]

FUSED_ADAM = True  # Adam as _torch_adam's float32 compiled passes where they give torch's bits (False: torch ops)
_BLOCK = 8192  # steps per pre-drawn block of uniforms (a constant: part of the random stream's definition)


# --------------------------------------------------------------------------- schedule
class DQNSchedule:
    """SB3's per-step schedule for ``n_steps`` environment steps (t = 0..n_steps-1).

    eps[t]: exploration rate used for the action at step t (after warm-up);
    warmup[t]: ``t < learning_starts`` (uniform random action);
    target_update[t] / train[t]: a hard target copy / one gradient step after step t (copy first).
    """

    def __init__(self, eps: np.ndarray, warmup: np.ndarray, target_update: np.ndarray, train: np.ndarray) -> None:
        self.eps, self.warmup, self.target_update, self.train = eps, warmup, target_update, train
        self.n_steps = int(eps.size)


def dqn_schedule(
    total_timesteps: int,
    *,
    learning_starts: int,
    train_freq: int,
    target_update_interval: int,
    exploration_fraction: float,
    exploration_initial_eps: float = 1.0,
    exploration_final_eps: float = 0.05,
) -> DQNSchedule:
    """SB3 2.9.2's DQN timing (``collect_rollouts`` / ``_on_step`` / ``LinearSchedule``), vectorised.

    SB3 collects whole rollouts of ``train_freq`` steps, so it runs ``ceil(T / train_freq) * train_freq``
    steps; progress after step t is ``1 - (t + 1) / T`` (negative past T: the final rate).
    """
    n = -(-total_timesteps // train_freq) * train_freq
    k = np.arange(1, n + 1, dtype=np.int64)  # num_timesteps after step t
    progress_remaining = 1.0 - k.astype(np.float64) / float(total_timesteps)
    done = 1.0 - progress_remaining
    rate = np.where(
        done > exploration_fraction,
        exploration_final_eps,
        exploration_initial_eps + done * (exploration_final_eps - exploration_initial_eps) / exploration_fraction
        if exploration_fraction > 0 else exploration_final_eps,
    )
    eps = np.concatenate([[0.0], rate[:-1]])  # DQN.exploration_rate starts at 0.0
    warmup = np.arange(n) < learning_starts
    target_update = k % max(target_update_interval, 1) == 0
    train = (k % train_freq == 0) & (k > learning_starts)
    return DQNSchedule(eps, warmup, target_update, train)


# --------------------------------------------------------------------------- networks
class BatchedQNet:
    """B independent MLPs ``sizes = (F, h1, ..., A)`` with ReLU between layers, evaluated on every state.

    ``theta`` (B, P) holds run b's parameters in row b: per layer the weight ``W[b, i, o]`` (in, out;
    i.e. ``nn.Linear.weight.T``) then the bias ``c[b, o]``. The observations are the S rows of
    ``X[s, f]``, so the network is evaluated once on all of them after every change of ``theta``
    (:meth:`refresh`): ``q_all[b, s, a]`` (B, S, A) gives both the greedy table and, gathered, the
    minibatch's Q-values, and the gradient is back-propagated by hand from ``dQ[b, s, a]``.
    """

    def __init__(self, theta: torch.Tensor, sizes: Sequence[int], X: np.ndarray) -> None:
        self.sizes = tuple(int(s) for s in sizes)
        self.n_params = sum(i * o + o for i, o in zip(self.sizes[:-1], self.sizes[1:]))
        if theta.ndim != 2 or theta.shape[1] != self.n_params:
            raise ValueError(f"theta: shape {tuple(theta.shape)} is not allowed; expected (B, {self.n_params})")
        X32 = torch.as_tensor(np.asarray(X, dtype=np.float32))
        if X32.ndim != 2 or X32.shape[1] != self.sizes[0]:
            raise ValueError(f"X: shape {tuple(X32.shape)} is not allowed; expected (S, {self.sizes[0]})")
        self.theta = theta.detach().to(torch.float32).clone().contiguous()  # own copy (updated in place)
        self.X = X32
        self.Xb = X32.unsqueeze(0).expand(self.theta.shape[0], *X32.shape).contiguous()  # (B, S, F)
        self._views = self.layers(self.theta)  # theta only changes in place, so its views stay valid
        self.refresh()

    @property
    def n_runs(self) -> int:
        return int(self.theta.shape[0])

    @staticmethod
    def flatten_modules(linears: Sequence[torch.nn.Linear]) -> torch.Tensor:
        """One run's ``nn.Linear`` layers -> its flat parameter row (P,), float32."""
        parts = []
        for lin in linears:
            parts += [lin.weight.detach().T.reshape(-1), lin.bias.detach().reshape(-1)]
        return torch.cat(parts).to(torch.float32)

    @staticmethod
    def init_theta(seeds: Sequence[int], sizes: Sequence[int]) -> torch.Tensor:
        """SB3's initial Q-net per run, (B, P): ``nn.Linear`` default init after ``torch.manual_seed(seed)``
        (the global torch RNG state is restored)."""
        rows = []
        with torch.random.fork_rng(devices=[]):
            for seed in seeds:
                torch.manual_seed(int(seed))
                lins = [torch.nn.Linear(i, o) for i, o in zip(sizes[:-1], sizes[1:])]
                rows.append(BatchedQNet.flatten_modules(lins))
        return torch.stack(rows)

    def layers(self, theta: torch.Tensor | None = None) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """Views ``(W (B, in, out), c (B, 1, out))`` per layer into ``theta`` (default: this net's, made once)."""
        if theta is None:
            return self._views
        th = theta
        B, out, o = th.shape[0], [], 0
        for i, j in zip(self.sizes[:-1], self.sizes[1:]):
            W = th[:, o : o + i * j].view(B, i, j)
            o += i * j
            c = th[:, o : o + j].view(B, 1, j)
            o += j
            out.append((W, c))
        return out

    def forward(self, x: torch.Tensor, theta: torch.Tensor | None = None) -> tuple[torch.Tensor, list[torch.Tensor]]:
        """Q-values (B, n, A) of observations ``x`` (B, n, F) and the layer inputs (post-ReLU)."""
        ls = self.layers(theta)
        acts, h = [], x
        for k, (W, c) in enumerate(ls):
            acts.append(h)
            h = torch.baddbmm(c, h, W)
            if k < len(ls) - 1:
                h = torch.relu(h)
        return h, acts

    def refresh(self) -> None:
        """Recompute ``q_all`` (B, S, A), the cached activations and the greedy table (B, S)."""
        with torch.no_grad():
            self.q_all, self._acts = self.forward(self.Xb)
            self.greedy = self.q_all.argmax(dim=2).numpy()  # first maximum, as torch's argmax

    def backward(self, dq: torch.Tensor) -> torch.Tensor:
        """Gradient (B, P) of a loss with ``dLoss/dq_all = dq`` (B, S, A), at the cached activations."""
        ls = self.layers()
        grads: list[torch.Tensor] = []
        d = dq
        for k in range(len(ls) - 1, -1, -1):
            W, _ = ls[k]
            h = self._acts[k]
            grads.append(d.sum(dim=1).reshape(d.shape[0], -1))  # dc
            grads.append(torch.bmm(h.transpose(1, 2), d).reshape(d.shape[0], -1))  # dW
            if k > 0:
                d = torch.bmm(d, W.transpose(1, 2)) * (h > 0)
        return torch.cat(grads[::-1], dim=1)


class BatchedAdam:
    """torch's single-tensor Adam (no weight decay, no amsgrad) on ``theta`` (B, P), in place.

    Elementwise, so row b is exactly run b's own Adam (``m``, ``v``; the step count is common to the
    runs, which step in lockstep). Defaults are torch's and SB3's: betas (0.9, 0.999), eps 1e-8.
    On torch's FMA builds (:func:`reward_privacy._torch_adam.available`) a float32 ``theta`` is updated by
    two compiled passes around ``torch.sqrt``, with the bits of torch's seven ops
    (``tests/learned/test_dqfn_batched.py``).
    """

    def __init__(self, theta: torch.Tensor, lr: float, betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8):
        self.theta, self.lr, self.betas, self.eps = theta, float(lr), betas, float(eps)
        self.m = torch.zeros_like(theta)
        self.v = torch.zeros_like(theta)
        self._denom = torch.empty_like(theta)
        self.step_count = 0
        # the compiled passes need flat float32 views of theta and the moments (FUSED: False keeps torch's ops)
        self._fused = FUSED_ADAM and _torch_adam.available() and theta.dtype == torch.float32 and theta.is_contiguous()
        if self._fused:
            self._theta_np, self._m_np, self._v_np, self._denom_np = (
                x.numpy().reshape(-1) for x in (theta, self.m, self.v, self._denom))

    def step(self, grad: torch.Tensor) -> None:
        b1, b2 = self.betas
        self.step_count += 1
        step = float(self.step_count)
        bias_correction1 = 1 - b1**step
        bias_correction2 = 1 - b2**step
        step_size = self.lr / bias_correction1
        if self._fused and grad.dtype == torch.float32 and grad.is_contiguous():
            # torch's float32 bits in two compiled passes around torch.sqrt (reward_privacy._torch_adam)
            g, m, v = grad.numpy().reshape(-1), self._m_np, self._v_np
            _torch_adam.adam_moments32(g, m, v, 1 - b1, b2, 1 - b2)
            torch.sqrt(self.v, out=self._denom)
            _torch_adam.adam_update32(self._theta_np, m, self._denom_np, bias_correction2**0.5, self.eps,
                                      -step_size)
            return
        self.m.lerp_(grad, 1 - b1)
        self.v.mul_(b2).addcmul_(grad, grad, value=1 - b2)
        denom = torch.sqrt(self.v, out=self._denom).div_(bias_correction2**0.5).add_(self.eps)
        self.theta.addcdiv_(self.m, denom, value=-step_size)


@functools.lru_cache(maxsize=8)
def _row_index(B: int) -> torch.Tensor:
    """``arange(B)[:, None]`` (B, 1), made once per B (read only: an index for ``x[rows, cols]``)."""
    return torch.arange(B).unsqueeze(1)


def td_update(
    q: BatchedQNet,
    adam: BatchedAdam,
    q_target_all: torch.Tensor,
    states: np.ndarray,
    actions: np.ndarray,
    rewards: np.ndarray,
    next_states: np.ndarray,
    noise_s: torch.Tensor | None,
    noise_s2: torch.Tensor | None,
    *,
    gamma: float,
    max_grad_norm: float,
) -> torch.Tensor:
    """One SB3 ``DQN.train`` gradient step for every run (dqfn.py's noisy variant), in place.

    states / actions / next_states (B, n) int; rewards (B, n) float32; ``q_target_all`` (B, S, A) the
    target network on every state; noise (B, n, A) float32 or None (added to Q(s, .) and
    Q_target(s2, .)). Huber loss (mean over the n samples of a run), per-run global-norm clipping,
    Adam, then ``q.refresh()``. Never terminal (time-limit bootstrapping). Returns the losses (B,).
    """
    B, n = states.shape
    S, A = q.q_all.shape[1:]
    rows = _row_index(B)
    s, a, s2 = (torch.from_numpy(np.ascontiguousarray(v, dtype=np.int64)) for v in (states, actions, next_states))
    with torch.no_grad():
        next_q = q_target_all[rows, s2]  # (B, n, A)
        if noise_s2 is not None:
            next_q = next_q + noise_s2
        next_q = next_q.max(dim=2).values
        # SB3's r + (1 - done) gamma q' with done = 0: (1 - 0) * gamma is float32(gamma) exactly
        target = torch.from_numpy(np.asarray(rewards, dtype=np.float32)) + next_q * gamma
        cur = q.q_all[rows, s]
        if noise_s is not None:
            cur = cur + noise_s
        cur = torch.gather(cur, 2, a.unsqueeze(2)).squeeze(2)  # (B, n)
        diff = cur - target
        loss = F.smooth_l1_loss(cur, target, reduction="none").mean(dim=1)
        g = torch.clamp(diff, -1.0, 1.0) / n  # d loss_b / d cur[b, j] (smooth L1, beta 1)
        dq = torch.zeros(B, S * A)
        dq.scatter_add_(1, s * A + a, g)
        grad = q.backward(dq.view(B, S, A))
        norm = torch.linalg.vector_norm(grad, 2.0, dim=1, keepdim=True)  # per-run global norm
        grad.mul_(torch.clamp(max_grad_norm / (norm + 1e-6), max=1.0))
        adam.step(grad)
        q.refresh()
    return loss


# --------------------------------------------------------------------------- noise
class BatchedFunctionalNoise:
    """B independent :class:`~reward_privacy.baselines.gp_noise.FunctionalNoise` processes on the
    integer states 0..S-1, equal value for value to them (same Generators, same draw order).

    Args: sigmas (B,); n_actions A; n_states S; rngs: one numpy Generator per run.
    """

    def __init__(self, sigmas: Sequence[float], n_actions: int, n_states: int, rngs: Sequence[np.random.Generator]):
        self.sigmas = np.asarray(sigmas, dtype=np.float64)
        if self.sigmas.ndim != 1 or not np.all(np.isfinite(self.sigmas) & (self.sigmas >= 0)):
            raise ValueError(f"sigmas: {sigmas!r} is not allowed; expected finite floats >= 0")
        if len(rngs) != self.sigmas.size:
            raise ValueError(f"rngs: {len(rngs)} Generators for {self.sigmas.size} sigmas; expected one per run")
        self.n_actions, self.n_states, self.rngs = int(n_actions), int(n_states), list(rngs)
        S = self.n_states
        # Bridge moments by distance to the nearest sampled point on each side (0: none on that side),
        # from gp_noise.bridge_moments itself so that every float is the one FunctionalNoise uses.
        self._wl = np.zeros((S + 1, S + 1))
        self._wr = np.zeros((S + 1, S + 1))
        self._sd = np.zeros((S + 1, S + 1))
        for dl in range(S + 1):
            for dr in range(S + 1):
                x = float(dl)
                m = bridge_moments(x, 0.0 if dl else None, x + dr if dr else None)
                self._wl[dl, dr], self._wr[dl, dr], self._sd[dl, dr] = m[0], m[1], math.sqrt(m[2])
        self.reset()

    def reset(self) -> None:
        """Forget every sampled point of every run (a fresh function per run)."""
        B, S, A = self.sigmas.size, self.n_states, self.n_actions
        self.values = np.zeros((B, S, A))  # n_b(s) where sampled
        self.sampled = np.zeros((B, S), dtype=bool)

    def sample(self, states: np.ndarray) -> np.ndarray:
        """Noise at ``states[b, j]`` (B, n) -> (B, n, A): new points drawn in order j, each conditioned on
        every point sampled before in its run (runs with sigma 0 draw nothing and get zeros)."""
        st = np.asarray(states)
        B, n = st.shape
        S, A = self.n_states, self.n_actions
        active = self.sigmas > 0
        rows_b = np.arange(B)[:, None]
        if not np.any(~self.sampled[rows_b, st] & active[:, None]):  # every point already sampled
            out = self.values[rows_b, st]
            out[~active] = 0.0
            return out
        first = np.full((B, S), n, dtype=np.int64)  # first position of each state in the row
        rows = np.broadcast_to(np.arange(B)[:, None], st.shape)
        np.minimum.at(first, (rows, st), np.broadcast_to(np.arange(n), st.shape))
        new = (first < n) & ~self.sampled & active[:, None]
        n_new = new.sum(axis=1)
        order = np.argsort(np.where(new, first, n), axis=1, kind="stable")  # new states in draw order
        K = int(n_new.max(initial=0))
        Z = np.zeros((B, K, A))
        for b in np.flatnonzero(n_new):
            Z[b, : n_new[b]] = self.rngs[b].standard_normal((int(n_new[b]), A))
        ar = np.arange(S)
        for k in range(K):
            bs = np.flatnonzero(n_new > k)
            x = order[bs, k]
            have = self.sampled[bs]
            left = np.where(have & (ar < x[:, None]), ar, -1).max(axis=1)
            right = np.where(have & (ar > x[:, None]), ar, S).min(axis=1)
            dl = np.where(left >= 0, x - left, 0)
            dr = np.where(right < S, right - x, 0)
            wl, wr = self._wl[dl, dr][:, None], self._wr[dl, dr][:, None]
            vl = self.values[bs, np.maximum(left, 0)]
            vr = self.values[bs, np.minimum(right, S - 1)]
            mean = (0.0 + wl * vl) + wr * vr  # FunctionalNoise's order of operations
            sd = (self.sigmas[bs] * self._sd[dl, dr])[:, None]
            self.values[bs, x] = mean + sd * Z[bs, k]
            self.sampled[bs, x] = True
        out = np.take_along_axis(self.values, st[:, :, None], axis=1)
        out[~active] = 0.0
        return out


# --------------------------------------------------------------------------- training
def _as_runs(sigmas: Sequence[float], seeds: Sequence[int]) -> tuple[np.ndarray, list[int]]:
    sig = np.asarray(list(sigmas), dtype=np.float64)
    sds = list(seeds)
    if sig.ndim != 1 or sig.size == 0:
        raise ValueError(f"sigmas: {sigmas!r} is not allowed; expected a non-empty sequence of floats")
    if len(sds) != sig.size:
        raise ValueError(f"seeds: {len(sds)} seeds for {sig.size} sigmas; expected one (sigma, seed) pair per run")
    for s in sig:
        if not (np.isfinite(s) and s >= 0):
            raise ValueError(f"sigmas: {s!r} is not allowed; expected finite floats >= 0")
    return sig, [_check_int("seeds", s, 0) for s in sds]


def _exact(mdp: TabularMDP, greedy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One-hot policies (B, S, A), occupancies rho_s (B, S), rho_sa (B, S, A), returns (B,)."""
    B, S = greedy.shape
    pi = np.zeros((B, S, mdp.n_actions))
    pi[np.arange(B)[:, None], np.arange(S)[None], greedy] = 1.0
    rho_s, rho_sa, E = [], [], []
    for b in range(B):  # per run, so each run's floats do not depend on the batch
        occ = solvers.occupancy(mdp, pi[b], stationary=True)
        rho_s.append(occ.state)
        rho_sa.append(occ.state_action)
        E.append(solvers.expected_return(occ.state_action, mdp.reward_sa))
    return pi, np.stack(rho_s), np.stack(rho_sa), np.asarray(E, dtype=np.float64)


def train_batch(
    mdp: TabularMDP,
    *,
    sigmas: Sequence[float],
    seeds: Sequence[int],
    total_timesteps: int = 200_000,
    learning_starts: int = 50_000,
    target_update_interval: int = 10_000,
    learning_rate: float = 1e-4,
    batch_size: int = 32,
    train_freq: int = 4,
    exploration_fraction: float = 0.1,
    exploration_final_eps: float = 0.05,
    gamma: float = 0.99,
    net_arch: tuple[int, ...] = (64, 64),
    features: str = "rbf50",
    curve_every: int = 10_000,
    train_horizon: int | None = None,
    max_grad_norm: float = 10.0,
    progress: bool = False,
) -> list[DQFNResult]:
    """Train run b = (``sigmas[b]``, ``seeds[b]``) for b = 0..B-1 together; one :class:`DQFNResult` each.

    Same arguments and defaults as :func:`reward_privacy.baselines.dqfn.train` (the authors' settings),
    with paired ``sigmas`` / ``seeds`` of equal length B (use :func:`train_grid` for a product grid).
    ``progress`` shows a bar of the lockstep environment steps on standard error.
    """
    if mdp.horizon is None:
        raise ValueError(f"horizon: None for MDP {mdp.name!r}; DQFN needs fixed-length episodes")
    sig, seeds_ = _as_runs(sigmas, seeds)
    T = _check_int("total_timesteps", total_timesteps, 1)
    ls = _check_int("learning_starts", learning_starts, 0)
    tui = _check_int("target_update_interval", target_update_interval, 1)
    nb = _check_int("batch_size", batch_size, 1)
    tf = _check_int("train_freq", train_freq, 1)
    curve_every = _check_int("curve_every", curve_every, 1)
    H = mdp.horizon if train_horizon is None else _check_int("train_horizon", train_horizon, 1)
    if not (0.0 <= gamma <= 1.0):
        raise ValueError(f"gamma: {gamma!r} is outside the allowed range [0, 1]")
    if not (0.0 <= exploration_fraction <= 1.0):
        raise ValueError(f"exploration_fraction: {exploration_fraction!r} is outside the allowed range [0, 1]")
    X = mdp.features(features)
    X32 = np.asarray(X, dtype=np.float32)
    if len(np.unique(X32, axis=0)) != mdp.n_states:
        raise ValueError(f"features: {features!r} rows are not distinct for S = {mdp.n_states}; states unidentifiable")

    B, S, A = sig.size, mdp.n_states, mdp.n_actions
    sched = dqn_schedule(T, learning_starts=ls, train_freq=tf, target_update_interval=tui,
                         exploration_fraction=exploration_fraction, exploration_final_eps=exploration_final_eps)
    N = sched.n_steps
    cap = min(1_000_000, T)
    R32 = np.asarray(mdp.reward_sa, dtype=np.float32)  # SB3's buffer stores float32 rewards
    cdf = np.cumsum(mdp.P, axis=-1)
    cdf[..., -1] = np.inf  # as TabularEnv
    start_cdf = np.cumsum(mdp.start)
    start_cdf[-1] = np.inf

    pbar = bar(N, f"DQFN ({B} runs in lockstep)", progress, unit="step")
    n_threads = torch.get_num_threads()
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    try:
        q = BatchedQNet(BatchedQNet.init_theta(seeds_, (X.shape[1], *net_arch, A)), (X.shape[1], *net_arch, A), X32)
        adam = BatchedAdam(q.theta, learning_rate)
        q_target_all = q.q_all.clone()  # the target network on every state (a copy of the online one)
        noise = BatchedFunctionalNoise(sig, A, S, [np.random.default_rng([s, 1]) for s in seeds_])
        rng_env = [np.random.default_rng([s, 2]) for s in seeds_]
        rng_rep = [np.random.default_rng([s, 3]) for s in seeds_]
        use_noise = bool(np.any(sig > 0))

        buf_s = np.zeros((B, cap), dtype=np.int64)
        buf_a = np.zeros((B, cap), dtype=np.int64)
        buf_r = np.zeros((B, cap), dtype=np.float32)
        buf_s2 = np.zeros((B, cap), dtype=np.int64)
        rows = np.arange(B)
        s = np.searchsorted(start_cdf, np.array([g.random() for g in rng_env]), side="right")
        t_ep, episodes, noise_episode, n_updates, full = 0, 0, 0, 0, False
        curve_t: list[float] = []
        curve_g: list[np.ndarray] = []
        losses = np.zeros(B)
        U = Ur = np.zeros((B, 0, 0))
        k_train = 0
        for t in range(N):
            i = t % _BLOCK
            if i == 0:  # next block of per-run uniforms: [transition, epsilon, random action, reset]
                U = np.stack([g.random((_BLOCK, 4)) for g in rng_env])  # (B, BLOCK, 4)
            u = U[:, i]
            explore = sched.warmup[t] | (u[:, 1] < sched.eps[t])
            a = np.where(explore, np.minimum((u[:, 2] * A).astype(np.int64), A - 1), q.greedy[rows, s])
            s2 = (cdf[s, a] <= u[:, 0:1]).sum(axis=1)
            p = t % cap
            buf_s[:, p], buf_a[:, p], buf_r[:, p], buf_s2[:, p] = s, a, R32[s, a], s2
            full = full or p == cap - 1
            t_ep += 1
            if t_ep >= H:  # truncation: bootstrap through it, restart from s_0 ~ start
                s = np.searchsorted(start_cdf, u[:, 3], side="right")
                t_ep, episodes = 0, episodes + 1
            else:
                s = s2
            k = t + 1  # num_timesteps; SB3's order after the env step: callback, store, _on_step, train
            if k % curve_every == 0:
                curve_t.append(float(k))
                curve_g.append(q.greedy.copy())
            if sched.target_update[t]:
                q_target_all = q.q_all.clone()
            if sched.train[t]:
                j = k_train % _BLOCK
                if j == 0:
                    Ur = np.stack([g.random((_BLOCK, nb)) for g in rng_rep])  # (B, BLOCK, batch)
                k_train += 1
                upper = cap if full else p + 1
                idx = np.minimum((Ur[:, j] * upper).astype(np.int64), upper - 1)  # (B, batch)
                sb = np.take_along_axis(buf_s, idx, axis=1)
                s2b = np.take_along_axis(buf_s2, idx, axis=1)
                n1 = n2 = None
                if use_noise:
                    if episodes != noise_episode:
                        noise.reset()
                        noise_episode = episodes
                    nz = torch.from_numpy(noise.sample(np.concatenate([s2b, sb], axis=1)).astype(np.float32))
                    n2, n1 = nz[:, :nb], nz[:, nb:]
                loss = td_update(
                    q, adam, q_target_all, sb, np.take_along_axis(buf_a, idx, axis=1),
                    np.take_along_axis(buf_r, idx, axis=1), s2b, n1, n2, gamma=gamma, max_grad_norm=max_grad_norm,
                )
                losses = loss.numpy()
                n_updates += 1
            if progress:
                pbar.update(1)
        greedy = q.greedy
    finally:
        pbar.close()
        torch.set_num_threads(n_threads)
    wall = time.perf_counter() - t0

    pi, rho_s, rho_sa, E = _exact(mdp, greedy)
    if curve_g:
        curve_E = np.stack([_exact(mdp, g)[3] for g in curve_g], axis=1)  # (B, n_points)
    e_star, e_hat = solvers.optimal_return(mdp), solvers.baseline_return(mdp)
    out = []
    for b in range(B):
        if curve_g:
            curve = np.stack([np.asarray(curve_t), curve_E[b]], axis=1)
        else:
            curve = np.asarray([(float(T), E[b])], dtype=np.float64)
        diag: dict[str, Any] = {
            "sigma": float(sig[b]),
            "seed": seeds_[b],
            "total_timesteps": T,
            "n_updates": n_updates,
            "gamma_dqn": float(gamma),
            "train_horizon": int(H),
            "wall_s": float(wall),
            "batch_runs": B,
            "final_loss": float(losses[b]),
            "implementation": "dqfn_batched",
            "e_star": float(e_star),
            "e_hat": float(e_hat),
            "normalised_return": float((E[b] - e_hat) / (e_star - e_hat)) if e_star != e_hat else float("nan"),
        }
        out.append(DQFNResult(pi[b], rho_s[b], rho_sa[b], float(E[b]), curve, diag))
    return out


def train_grid(
    mdp: TabularMDP, *, sigmas: Sequence[float], seeds: Sequence[int], **kwargs: Any
) -> dict[tuple[float, int], DQFNResult]:
    """Every (sigma, seed) of the product grid in one batch: ``{(sigma, seed): DQFNResult}``."""
    pairs = [(float(sg), int(sd)) for sg in sigmas for sd in seeds]
    if len(set(pairs)) != len(pairs):
        raise ValueError(
            f"sigmas / seeds: {list(sigmas)!r} x {list(seeds)!r} repeats a (sigma, seed) pair; expected distinct values"
        )
    res = train_batch(mdp, sigmas=[p[0] for p in pairs], seeds=[p[1] for p in pairs], **kwargs)
    return dict(zip(pairs, res))
