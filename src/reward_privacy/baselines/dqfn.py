"""DQFN: DQN with functional noise (Wang & Hegde), the differential-privacy baseline of Table 1 / Fig 2.

stable-baselines3's own DQN (``original_code.md`` section 7): MlpPolicy [64, 64] on the 50 RBF state
features, lr 1e-4, 2e5 steps, learning_starts 5e4, hard target update every 1e4 steps (tau 1),
train_freq 4, batch 32, epsilon 1.0 -> 0.05 over the first 10%, max_grad_norm 10, Huber loss, and
gamma 0.99 (the authors' SB3 default, not the environment's gamma). The only change to SB3's
``DQN.train`` is the noise: in every TD update a functional noise vector ``n(s) in R^A``
(:class:`~reward_privacy.baselines.gp_noise.FunctionalNoise`, a GP over the state index with kernel
``sigma^2 exp(-|x - y|)``) is added to ``Q_target(s2, .)`` before the max and to ``Q(s, .)`` before
gathering the action. The GP's buffer of sampled states is reset at every episode end (a fresh noise
function per episode). Any number of actions (the authors hard-coded 4).

The environment is :class:`reward_privacy.gym.TabularEnv` with the features as observations and
fixed-length episodes (``truncated`` at H, so SB3 bootstraps through the time limit; there are no
terminal states). The authors' evaluation callback shared the training environment and corrupted a
transition every 1000 steps; here the training curve is the exact return of the greedy policy,
computed from the model without touching the environment. The replay buffer holds
``min(1e6, total_timesteps)`` transitions: the same as 1e6, since it never fills.

Seeded end to end: SB3's seed (environment, action space, torch), a torch RNG fork, and a numpy
Generator for the noise; the global numpy / python / torch random states are restored afterwards.
"""

from __future__ import annotations

import dataclasses
import random
import time
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import BaseCallback

from .. import solvers
from ..gym import TabularEnv
from ..mdp import TabularMDP
from ..progress import bar
from .gp_noise import FunctionalNoise

__all__ = ["DQFNResult", "NoisyDQN", "greedy_policy", "train"]


@dataclasses.dataclass(frozen=True)
class DQFNResult:
    """A trained DQFN policy and its exact evaluation in the MDP (finite horizon, env gamma).

    policy: greedy one-hot ``pi[s, a]`` (S, A), stationary.
    state_occupancy: ``rho_s`` (S,); state_action_occupancy: ``rho_sa`` (S, A) (solvers.occupancy).
    expected_return: ``rho_sa . R`` (E_dp, unnormalised).
    curve: (n, 2) rows ``[timestep, exact return of the greedy policy at that step]``.
    diagnostics: sigma, seed, timesteps, n_updates, wall_s, normalised_return, ...
    """

    policy: np.ndarray
    state_occupancy: np.ndarray
    state_action_occupancy: np.ndarray
    expected_return: float
    curve: np.ndarray
    diagnostics: dict[str, Any] = dataclasses.field(default_factory=dict)


class NoisyDQN(DQN):
    """SB3 DQN whose TD update adds functional noise ``n(s)`` to Q and Q_target (see module doc).

    ``features`` (S, F) are the observation rows, used to map a replay observation back to its state.
    """

    def __init__(self, *args: Any, noise: FunctionalNoise, features: np.ndarray, **kwargs: Any) -> None:
        self.noise = noise
        self._feat = torch.as_tensor(np.asarray(features, dtype=np.float32))
        self._noise_episode = 0
        super().__init__(*args, **kwargs)

    def _state_index(self, obs: torch.Tensor) -> np.ndarray:
        """Observation rows (n, F) -> state ids (n,), by the nearest feature row (exact match)."""
        d = torch.cdist(obs.float().reshape(obs.shape[0], -1), self._feat)
        return d.argmin(dim=1).cpu().numpy()

    def _noise_for(self, next_obs: torch.Tensor, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        if self._episode_num != self._noise_episode:  # an episode ended since the last update
            self.noise.reset()
            self._noise_episode = self._episode_num
        s2 = self._state_index(next_obs)
        s = self._state_index(obs)
        n_all = self.noise.sample(np.concatenate([s2, s]))  # draws s2 then s, each conditioned on all before
        n_all = torch.as_tensor(n_all, dtype=torch.float32, device=self.device)
        return n_all[: s2.size], n_all[s2.size :]

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """SB3 2.x ``DQN.train`` with ``+ n(s2)`` on the target Q and ``+ n(s)`` on the current Q."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        losses = []
        for _ in range(gradient_steps):
            replay_data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = replay_data.discounts if getattr(replay_data, "discounts", None) is not None else self.gamma
            use_noise = self.noise.sigma > 0
            if use_noise:
                n2, n1 = self._noise_for(replay_data.next_observations, replay_data.observations)
            with torch.no_grad():
                next_q_values = self.q_net_target(replay_data.next_observations)
                if use_noise:
                    next_q_values = next_q_values + n2
                next_q_values, _ = next_q_values.max(dim=1)
                next_q_values = next_q_values.reshape(-1, 1)
                target_q_values = replay_data.rewards + (1 - replay_data.dones) * discounts * next_q_values
            current_q_values = self.q_net(replay_data.observations)
            if use_noise:
                current_q_values = current_q_values + n1
            current_q_values = torch.gather(current_q_values, dim=1, index=replay_data.actions.long())
            loss = F.smooth_l1_loss(current_q_values, target_q_values)
            losses.append(loss.item())
            self.policy.optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/loss", np.mean(losses))


def greedy_policy(model: DQN, features: np.ndarray) -> np.ndarray:
    """Deterministic greedy one-hot policy (S, A) from the Q-network on every state's features (no noise)."""
    with torch.no_grad():
        q = model.q_net(torch.as_tensor(np.asarray(features, dtype=np.float32), device=model.device))
    a = q.argmax(dim=1).cpu().numpy()
    pi = np.zeros((features.shape[0], int(q.shape[1])))
    pi[np.arange(features.shape[0]), a] = 1.0
    return pi


def _exact_return(mdp: TabularMDP, pi: np.ndarray) -> tuple[solvers.Occupancy, float]:
    occ = solvers.occupancy(mdp, pi, stationary=True)
    return occ, solvers.expected_return(occ.state_action, mdp.reward_sa)


class _CurveCallback(BaseCallback):
    """Every ``every`` steps: the exact return of the current greedy policy (no env interaction)."""

    def __init__(self, mdp: TabularMDP, features: np.ndarray, every: int) -> None:
        super().__init__()
        self.mdp, self.features, self.every = mdp, features, every
        self.points: list[tuple[float, float]] = []

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every == 0:
            _, E = _exact_return(self.mdp, greedy_policy(self.model, self.features))
            self.points.append((float(self.num_timesteps), float(E)))
        return True


class _ProgressCallback(BaseCallback):
    """Advances a progress bar by one per environment step (reads nothing, draws nothing)."""

    def __init__(self, pbar: Any) -> None:
        super().__init__()
        self.pbar = pbar

    def _on_step(self) -> bool:
        self.pbar.update(1)
        return True


def _check_int(name: str, v: Any, lo: int) -> int:
    if isinstance(v, bool) or int(v) != v or int(v) < lo:
        raise ValueError(f"{name}: {v!r} is not allowed; expected an int >= {lo}")
    return int(v)


def train(
    mdp: TabularMDP,
    *,
    sigma: float,
    seed: int,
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
    progress: bool = False,
) -> DQFNResult:
    """Train DQFN on ``mdp`` with noise scale ``sigma`` (0: plain DQN) and evaluate its greedy policy exactly.

    Defaults are the authors' (``original_code.md`` section 7). ``train_horizon`` shortens the
    training episodes (default: ``mdp.horizon``; truncation is bootstrapped, so it only changes how
    often an episode restarts from ``start``); the evaluation always uses the MDP's horizon H.
    ``progress`` shows a bar of the environment steps on standard error (SB3's own bar stays off).
    Returns :class:`DQFNResult`.
    """
    if mdp.horizon is None:
        raise ValueError(f"horizon: None for MDP {mdp.name!r}; DQFN needs fixed-length episodes")
    if not (np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma: {sigma!r} is not allowed; expected a finite float >= 0")
    seed = _check_int("seed", seed, 0)
    total_timesteps = _check_int("total_timesteps", total_timesteps, 1)
    learning_starts = _check_int("learning_starts", learning_starts, 0)
    target_update_interval = _check_int("target_update_interval", target_update_interval, 1)
    curve_every = _check_int("curve_every", curve_every, 1)
    if train_horizon is not None:
        train_horizon = _check_int("train_horizon", train_horizon, 1)
    if not (0.0 <= gamma <= 1.0):
        raise ValueError(f"gamma: {gamma!r} is outside the allowed range [0, 1]")
    X = mdp.features(features)
    if len(np.unique(X.astype(np.float32), axis=0)) != mdp.n_states:
        raise ValueError(f"features: {features!r} rows are not distinct for S = {mdp.n_states}; states unidentifiable")

    py_state, np_state = random.getstate(), np.random.get_state()
    n_threads = torch.get_num_threads()
    torch.set_num_threads(1)  # tiny networks: one thread is fastest; restored below
    t0 = time.perf_counter()
    try:
        with torch.random.fork_rng(devices=[]):
            env = TabularEnv(mdp, X, horizon=train_horizon)
            noise = FunctionalNoise(float(sigma), mdp.n_actions, np.random.default_rng([seed, 1]))
            model = NoisyDQN(
                "MlpPolicy",
                env,
                noise=noise,
                features=X,
                learning_rate=learning_rate,
                buffer_size=min(1_000_000, total_timesteps),
                learning_starts=learning_starts,
                batch_size=batch_size,
                tau=1.0,
                gamma=gamma,
                train_freq=train_freq,
                gradient_steps=1,
                target_update_interval=target_update_interval,
                exploration_fraction=exploration_fraction,
                exploration_initial_eps=1.0,
                exploration_final_eps=exploration_final_eps,
                max_grad_norm=10.0,
                policy_kwargs={"net_arch": list(net_arch)},
                seed=seed,
                device="cpu",
                verbose=0,
            )
            cb = _CurveCallback(mdp, X, curve_every)
            with bar(total_timesteps, f"DQFN sigma={float(sigma):g} seed={seed}", progress, unit="step") as pbar:
                callback: Any = [cb, _ProgressCallback(pbar)] if progress else cb
                model.learn(total_timesteps=total_timesteps, callback=callback, progress_bar=False)
            pi = greedy_policy(model, X)
            n_updates = int(model._n_updates)
    finally:
        random.setstate(py_state)
        np.random.set_state(np_state)
        torch.set_num_threads(n_threads)
    wall = time.perf_counter() - t0
    occ, E = _exact_return(mdp, pi)
    curve = np.asarray(cb.points if cb.points else [(float(total_timesteps), E)], dtype=np.float64)
    e_star, e_hat = solvers.optimal_return(mdp), solvers.baseline_return(mdp)
    diag = {
        "sigma": float(sigma),
        "seed": seed,
        "total_timesteps": total_timesteps,
        "n_updates": n_updates,
        "gamma_dqn": float(gamma),
        "train_horizon": int(train_horizon or mdp.horizon),
        "wall_s": float(wall),
        "e_star": float(e_star),
        "e_hat": float(e_hat),
        "normalised_return": float((E - e_hat) / (e_star - e_hat)) if e_star != e_hat else float("nan"),
    }
    return DQFNResult(pi, occ.state, occ.state_action, float(E), curve, diag)
