"""Model-free private planners with stable-baselines3: the reference, MM by Algorithm 1 and MEIR.

Continuous-state tasks (:mod:`reward_privacy.envs.tasks`):

- :func:`task_reference`: pi* by SAC on the true reward; E* (pi*'s stochastic policy) and E_hat (the
  uniform-random policy on [-1, 1]^2) estimated on the fixed evaluation episodes (``n_eval_episodes``
  from ``eval_seed``, :func:`reward_privacy.task_rollout.estimate_return`) with their standard errors.
- :func:`sac_anti_reward`: the tau-based anti-reward ``r-(s, a) = clip(-log pi*(a|s), *anti_clip)``
  from the reference actor's squashed-Gaussian log-density of the squashed action (the one the env
  receives, in [-1, 1]^2). The default ceiling ``-log(1e-8)`` (about 18.42) is the tabular code's
  1e-8 floor; the floor is needed because a squashed Gaussian's density is unbounded above.
- :func:`plan_task` with ``planner="mm"``: Algorithm 1. One SAC (fixed entropy coefficient
  ``mm_ent_coef``) trains on ``lam r + r-`` for ``mm_rounds`` rounds of ``mm_round_steps`` steps; after
  each round the policy is rolled out (``round_eval_episodes`` from ``round_eval_seed``) and lambda
  takes one projected dual-descent step (:func:`dual_update`). The replay buffer keeps ``r`` and
  ``r-`` apart and forms ``lam r + r-`` with the current lambda when it samples, so the transitions of
  earlier rounds are never scored with a stale lambda. The returned policy is, among the rounds whose
  round estimate met E_min, the one with the largest round anti-return (``mm_select="best_feasible"``,
  the default: the constrained problem's best candidate), or the latest of them (``"last_feasible"``),
  or the last round's (``"last"``); the last round's wherever none met E_min.
  By default the learner starts from pi*'s actor and critics (``mm_warm_start``) and trains on the
  normalised Lagrangian ``(lam r + r-) / (1 + lam)`` (``mm_normalise``): on ``point_rooms`` a cold
  start, or the raw ``lam r + r-``, never reached the reward bumps within the budget
  (``benchmarks/bench_mm_model_free.py``).
- :func:`plan_task` with ``planner="meir"``: maximum-entropy RL meeting E_min. MEIR's Lagrangian
  ``H(pi) + kappa (E[r] - E_min)`` has the maximiser of ``E[kappa r] + meir_ent_coef H``, run as SAC on
  the unscaled reward ``r`` with the fixed entropy coefficient ``meir_ent_coef / kappa`` (the same
  optimum; the critic's targets keep the reward's magnitude, where a reward scaled by 100 slowed SAC
  down); :func:`search_scale` finds the smallest ``kappa`` whose policy meets E_min by a
  geometric bisection on ``[meir_scale_lo, meir_scale_hi]`` (one SAC per trial, started from pi*'s
  actor and critics like MM's unless ``meir_warm_start`` is off, decided on the fixed evaluation
  episodes), assuming the return grows with ``kappa``.

Every returned policy is evaluated on the fixed episodes. It *meets* E_min when ``mean >= E_min - 2
se``; ``shortfall = max(0, E_min - 2 se - mean)`` is how far the mean lies below that threshold (0 iff
it meets). E_min comes from the fraction r as ``E_hat + r (E* - E_hat)`` (the tabular convention of
:func:`reward_privacy.planners.constraint_grid`) or is given; one above ``E* + 2 se(E*)`` is a
ValueError.

Tabular grounding (:func:`plan_tabular`): the same MM loop on a :class:`~reward_privacy.mdp.TabularMDP`
through :class:`reward_privacy.gym.TabularEnv` (Discrete actions), with PPO as the learner (SAC is
continuous-action only; PPO's categorical policy gives pi(a|s) for every state directly), the tau-KL
anti-reward table of the exact reference (``anti_rewards.tau_kl``: ``-log(pi_stoch + 1e-8)``, (S, A),
not clipped), and returns evaluated exactly from the learned pi(a|s) table (``se = 0``).
:func:`tabular_occupancy` gives that table's exact occupancy (``solvers.occupancy``, mass
``solvers.total_mass(gamma, H)``), comparable to ``planners.plan(..., method="exact")``.

Determinism: each planner call runs with one torch thread, inside a block that saves and restores
the global torch, numpy and ``random`` states (SB3 seeds all three from ``seed``); every SB3 model gets
``seed=``; evaluation policies sample from their own numpy generators. The same config and seed give
the same numbers.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import random
import time
from collections.abc import Callable, Iterator
from typing import Any

import gymnasium
import numpy as np
import torch

from .. import anti_rewards as _anti
from .. import solvers
from ..envs.tasks import ContinuousTask, make_task
from ..gym import TabularEnv
from ..mdp import TabularMDP
from ..task_rollout import ReturnEstimate, discounted_returns, estimate_return, rollouts
from .reference import Reference, constraint_grid, reference

__all__ = [
    "ANTI_CEIL",
    "MODEL_FREE_PLANNERS",
    "AntiRewardFn",
    "LagrangianReward",
    "LamHolder",
    "ModelFreeConfig",
    "ModelFreePlan",
    "SacPolicy",
    "ScaleSearch",
    "TaskReference",
    "check_e_min",
    "dual_update",
    "e_min_from_fraction",
    "load_reference",
    "plan_tabular",
    "plan_task",
    "sac_anti_reward",
    "save_reference",
    "search_scale",
    "shortfall",
    "tabular_occupancy",
    "task_reference",
]

MODEL_FREE_PLANNERS = ("mm", "meir")
ANTI_CEIL = -math.log(1e-8)  # 18.42...: -log of the tabular code's 1e-8 floor
MM_SELECT = ("last", "last_feasible", "best_feasible")


# ------------------------------------------------------------------------------------------ config
@dataclasses.dataclass(frozen=True)
class ModelFreeConfig:
    """Budgets and hyper-parameters of the model-free planners (steps are env steps = SAC updates).

    reference_steps: SAC steps of pi* on the true reward (``ent_coef="auto"``).
    mm_rounds, mm_round_steps: Algorithm 1's outer rounds and the SAC steps of each (one SAC, trained on).
    mm_ent_coef: MM's fixed SAC entropy coefficient (small: MM's objective has no entropy term).
    lam_init: lambda of the first round; dual_step: eta of :func:`dual_update` (lambda units per unit of
        normalised constraint gap, the gap divided by ``|E* - E_hat|``).
    mm_select: ``"best_feasible"``, ``"last_feasible"`` or ``"last"`` (see the module docstring).
    mm_warm_start: start MM's SAC from the reference's actor and critics (a feasible start that visits
        the reward, for the dual descent to lower lambda from; off: a fresh SAC).
    mm_normalise: train on ``(lam r + r-) / (1 + lam)`` instead of ``lam r + r-`` (:class:`LamHolder`).
    meir_warm_start: start each MEIR trial's SAC from the reference's actor and critics.
    warm_learning_starts: ``learning_starts`` of a warm-started SAC (its critics are fitted already; the
        cold default ``sac_learning_starts`` would fill the buffer with uniform actions first).
    anti_clip: (low, high) range of ``r- = -log pi*(a|s)``.
    meir_steps: SAC steps of each MEIR trial; meir_ent_coef: the entropy weight at scale 1 (a trial at
        scale kappa runs SAC with ``ent_coef = meir_ent_coef / kappa`` on the true reward);
    meir_scale_lo, meir_scale_hi, meir_bisect: the reward-scale search (2 + meir_bisect trials at most).
    sac_*: SAC hyper-parameters shared by all SAC learners (net_arch: hidden sizes of actor and critics).
    n_eval_episodes, eval_seed: the fixed evaluation episodes of every returned policy (and of E*, E_hat).
    round_eval_episodes, round_eval_seed: the per-round rollouts of the dual update.
    ppo_*: the tabular grounding's PPO (``ppo_n_steps`` per rollout; round steps must be a multiple).
    """

    reference_steps: int = 30_000
    mm_rounds: int = 5
    mm_round_steps: int = 5_000
    mm_ent_coef: float = 0.05
    lam_init: float = 30.0
    dual_step: float = 20.0
    mm_select: str = "best_feasible"
    mm_warm_start: bool = True
    mm_normalise: bool = True
    meir_warm_start: bool = True
    warm_learning_starts: int = 0
    anti_clip: tuple[float, float] = (-5.0, ANTI_CEIL)
    meir_steps: int = 8_000
    meir_ent_coef: float = 1.0
    meir_scale_lo: float = 0.3
    meir_scale_hi: float = 30.0
    meir_bisect: int = 2
    sac_learning_rate: float = 3e-4
    sac_buffer_size: int = 200_000
    sac_learning_starts: int = 1_000
    sac_batch_size: int = 256
    sac_tau: float = 0.005
    sac_net_arch: tuple[int, ...] = (64, 64)
    n_eval_episodes: int = 100
    eval_seed: int = 1_000_000
    round_eval_episodes: int = 30
    round_eval_seed: int = 2_000_000
    ppo_n_steps: int = 600
    ppo_batch_size: int = 150
    ppo_n_epochs: int = 10
    ppo_learning_rate: float = 3e-4
    ppo_ent_coef: float = 0.01

    def __post_init__(self) -> None:
        for f in ("reference_steps", "mm_round_steps", "meir_steps", "sac_learning_starts", "meir_bisect",
                  "warm_learning_starts",
                  "eval_seed", "round_eval_seed"):
            _check_int(f, getattr(self, f), 0)
        for f in ("mm_rounds", "sac_buffer_size", "sac_batch_size", "n_eval_episodes", "round_eval_episodes",
                  "ppo_n_steps", "ppo_batch_size", "ppo_n_epochs"):
            _check_int(f, getattr(self, f), 1)
        for f in ("mm_ent_coef", "lam_init", "dual_step", "sac_learning_rate", "sac_tau", "ppo_learning_rate",
                  "ppo_ent_coef", "meir_ent_coef"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{f}: {v!r} is not allowed; expected a finite number >= 0")
        for f in ("sac_learning_rate", "ppo_learning_rate", "sac_tau", "meir_ent_coef"):
            if not getattr(self, f) > 0:
                raise ValueError(f"{f}: {getattr(self, f)!r} is not allowed; expected a number > 0")
        if not (0 < self.meir_scale_lo <= self.meir_scale_hi and math.isfinite(self.meir_scale_hi)):
            raise ValueError(f"meir_scale_lo, meir_scale_hi: ({self.meir_scale_lo!r}, {self.meir_scale_hi!r}) "
                             "are not allowed; expected 0 < lo <= hi < inf")
        clip = tuple(self.anti_clip) if isinstance(self.anti_clip, (tuple, list)) else ()
        ok = len(clip) == 2 and all(isinstance(c, (int, float)) and math.isfinite(c) for c in clip)
        if not (ok and clip[0] < clip[1]):
            raise ValueError(f"anti_clip: {self.anti_clip!r} is not allowed; expected (low, high), finite, low < high")
        for f in ("mm_warm_start", "mm_normalise", "meir_warm_start"):
            if not isinstance(getattr(self, f), bool):
                raise ValueError(f"{f}: {getattr(self, f)!r} is not allowed; expected true or false")
        if self.mm_select not in MM_SELECT:
            raise ValueError(f"mm_select: {self.mm_select!r} is unknown; expected one of {MM_SELECT}")
        if not self.sac_net_arch or any(not isinstance(h, int) or h < 1 for h in self.sac_net_arch):
            raise ValueError(f"sac_net_arch: {self.sac_net_arch!r} is not allowed; expected a tuple of ints >= 1")
        if self.ppo_n_steps % self.ppo_batch_size:
            raise ValueError(f"ppo_batch_size: {self.ppo_batch_size!r} does not divide ppo_n_steps "
                             f"{self.ppo_n_steps!r}; expected a divisor")

    def replace(self, **changes: Any) -> ModelFreeConfig:
        """A copy with ``changes`` (unknown names are a ValueError)."""
        names = {f.name for f in dataclasses.fields(self)}
        bad = sorted(set(changes) - names)
        if bad:
            raise ValueError(f"config field(s) {bad} are unknown; known: {sorted(names)}")
        for k in ("anti_clip", "sac_net_arch"):
            if k in changes:
                changes[k] = tuple(changes[k])
        return dataclasses.replace(self, **changes)


def _check_int(field: str, v: Any, low: int) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or int(v) < low:
        raise ValueError(f"{field}: {v!r} is not allowed; expected an int >= {low}")


# ------------------------------------------------------------------------------------------ results
@dataclasses.dataclass(frozen=True)
class TaskReference:
    """pi* (SAC on the true reward) and E*, E_hat on the fixed evaluation episodes."""

    task: str
    seed: int
    model: Any
    e_star: ReturnEstimate
    e_hat: ReturnEstimate
    steps: int
    cpu_seconds: float


@dataclasses.dataclass(frozen=True)
class ModelFreePlan:
    """A model-free private policy and its check against E_min.

    planner: ``"mm"`` or ``"meir"``; task, seed; model: the SB3 model (its actor is the returned
    policy's); policy: ``act(obs) -> action`` sampling from the model's stochastic policy (own numpy
    generator, seed ``eval_seed``); policy_table: pi(a|s) (S, A) on the tabular path, else None;
    estimate: the return on the fixed evaluation episodes (exact, se = 0, on the tabular path);
    e_min; meets: ``mean >= e_min - 2 se``; shortfall: ``max(0, e_min - 2 se - mean)``; lam: MM's
    lambda of the returned policy or MEIR's reward scale; lam_trace: lambda before each round (MM) or
    the scales tried (MEIR); steps: learner steps by phase; cpu_seconds: ``time.process_time`` of the
    call; diagnostics: per-round returns, anti-returns, selected round, etc.
    """

    planner: str
    task: str
    seed: int
    model: Any
    policy: Callable[[np.ndarray], np.ndarray] | None
    policy_table: np.ndarray | None
    estimate: ReturnEstimate
    e_min: float
    meets: bool
    shortfall: float
    lam: float
    lam_trace: tuple[float, ...]
    steps: dict[str, int]
    cpu_seconds: float
    diagnostics: dict[str, Any]

    def summary(self) -> dict[str, Any]:
        """The JSON-able fields (no model, no policy)."""
        return {"planner": self.planner, "task": self.task, "seed": self.seed, "return_mean": self.estimate.mean,
                "return_se": self.estimate.se, "n_episodes": self.estimate.n, "e_min": self.e_min,
                "meets": self.meets, "shortfall": self.shortfall, "lam": self.lam,
                "lam_trace": list(self.lam_trace), "steps": dict(self.steps), "cpu_seconds": self.cpu_seconds,
                "diagnostics": self.diagnostics}


# ------------------------------------------------------------------------------------------ pure pieces
def dual_update(lam: float, e_round: float, e_min: float, step: float, scale: float) -> float:
    """One projected dual-descent step of Algorithm 1: ``max(0, lam - step (e_round - e_min) / scale)``.

    The Lagrangian of ``max E[r-] s.t. E[r] >= E_min`` is ``E[r-] + lam (E[r] - E_min)``; the dual is
    minimised over ``lam >= 0`` and its gradient at the primal maximiser is ``E[r] - E_min``: lambda
    rises while the return falls short and falls (to 0 at most) while the constraint is slack.
    """
    if not scale > 0:
        raise ValueError(f"scale: {scale!r} is not allowed; expected a number > 0")
    return max(0.0, float(lam) - float(step) * (float(e_round) - float(e_min)) / float(scale))


def shortfall(est: ReturnEstimate, e_min: float, n_se: float = 2.0) -> float:
    """``max(0, e_min - n_se se - mean)``: 0 exactly when ``est.meets(e_min)``."""
    return max(0.0, float(e_min) - n_se * float(est.se) - float(est.mean))


def e_min_from_fraction(fraction: float, e_star: float, e_hat: float) -> float:
    """``E_hat + r (E* - E_hat)`` for a fraction ``r`` in [0, 1]."""
    if isinstance(fraction, bool) or not isinstance(fraction, (int, float)) or not 0.0 <= fraction <= 1.0:
        raise ValueError(f"fraction: {fraction!r} is not allowed; expected a number in [0, 1]")
    return float(e_hat) + float(fraction) * (float(e_star) - float(e_hat))


def check_e_min(e_min: float, e_star: ReturnEstimate) -> None:
    """ValueError unless ``e_min`` is finite and at most ``E* + 2 se(E*)``."""
    if not (isinstance(e_min, (int, float)) and math.isfinite(e_min)):
        raise ValueError(f"e_min: {e_min!r} is not allowed; expected a finite number")
    top = e_star.mean + 2.0 * (e_star.se if math.isfinite(e_star.se) else 0.0)
    if e_min > top + 1e-9 * max(1.0, abs(top)):
        raise ValueError(f"e_min: {e_min!r} is above E* + 2 se = {top:.6g} (E* = {e_star.mean:.6g}, "
                         f"se = {e_star.se:.3g}); expected e_min <= {top:.6g}")


@dataclasses.dataclass(frozen=True)
class ScaleSearch:
    """The outcome of :func:`search_scale`: the scale returned, whether it met E_min, the trials in order."""

    scale: float
    met: bool
    trials: tuple[tuple[float, bool], ...]


def search_scale(meets: Callable[[float], bool], lo: float, hi: float, n_bisect: int) -> ScaleSearch:
    """The smallest scale in ``[lo, hi]`` at which ``meets(scale)`` holds, for ``meets`` monotone.

    Tries ``hi`` first (if it fails, returns ``hi`` with ``met=False``: no scale in range meets), then
    ``lo`` (returned if it meets), then ``n_bisect`` geometric bisections keeping ``meets(hi)`` true and
    ``meets(lo)`` false; returns the smallest scale found to meet. At most ``2 + n_bisect`` calls.
    """
    if not (0 < lo <= hi and math.isfinite(hi)):
        raise ValueError(f"lo, hi: ({lo!r}, {hi!r}) are not allowed; expected 0 < lo <= hi < inf")
    _check_int("n_bisect", n_bisect, 0)
    trials: list[tuple[float, bool]] = []

    def call(x: float) -> bool:
        ok = bool(meets(float(x)))
        trials.append((float(x), ok))
        return ok

    if not call(hi):
        return ScaleSearch(float(hi), False, tuple(trials))
    if lo == hi or call(lo):
        return ScaleSearch(float(lo), True, tuple(trials))
    a, b = float(lo), float(hi)
    for _ in range(int(n_bisect)):
        m = math.sqrt(a * b)
        if call(m):
            b = m
        else:
            a = m
    return ScaleSearch(b, True, tuple(trials))


# ------------------------------------------------------------------------------------------ reward plumbing
class LamHolder:
    """The mutable lambda the reward wrapper and the replay buffer read (it changes between rounds).

    ``combine(r, r-)`` is the learner's reward: ``lam r + r-``, or ``(lam r + r-) / (1 + lam)`` when
    ``normalise`` (the same maximiser for every lambda; the critics' targets keep one scale while
    lambda moves, instead of growing with it).
    """

    def __init__(self, lam: float, normalise: bool = False) -> None:
        self.lam = float(lam)
        self.normalise = bool(normalise)

    def combine(self, r: Any, rm: Any) -> Any:
        out = self.lam * r + rm
        return out / (1.0 + self.lam) if self.normalise else out


class AntiRewardFn:
    """``r-(s, a)``: ``__call__(obs, action) -> float`` for one step, ``batch(obs (N, D), acts (N, Da))``."""

    def __call__(self, obs: Any, action: Any) -> float:
        return float(self.batch(np.asarray(obs)[None], np.asarray(action)[None])[0])

    def batch(self, obs: np.ndarray, acts: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError


class _SacAntiReward(AntiRewardFn):
    def __init__(self, model: Any, clip: tuple[float, float]) -> None:
        from stable_baselines3.common.distributions import SquashedDiagGaussianDistribution

        self.actor = model.actor
        self.clip = (float(clip[0]), float(clip[1]))
        self.dist = SquashedDiagGaussianDistribution(int(np.prod(model.action_space.shape)))

    def log_prob(self, obs: np.ndarray, acts: np.ndarray) -> np.ndarray:
        """``log pi*(a|s)`` of squashed actions in [-1, 1] (unclipped)."""
        o = torch.as_tensor(np.asarray(obs, dtype=np.float32).reshape(len(obs), -1))
        a = torch.as_tensor(np.asarray(acts, dtype=np.float32).reshape(len(acts), -1))
        with torch.no_grad():
            mean, log_std, _ = self.actor.get_action_dist_params(o)
            lp = self.dist.proba_distribution(mean, log_std).log_prob(a)
        return lp.numpy().astype(np.float64)

    def batch(self, obs: np.ndarray, acts: np.ndarray) -> np.ndarray:
        return np.clip(-self.log_prob(obs, acts), *self.clip)


class _TableAntiReward(AntiRewardFn):
    def __init__(self, table: np.ndarray) -> None:
        self.table = np.asarray(table, dtype=np.float64)

    def batch(self, obs: np.ndarray, acts: np.ndarray) -> np.ndarray:
        return self.table[np.asarray(obs, dtype=np.int64).reshape(-1), np.asarray(acts, dtype=np.int64).reshape(-1)]


class _ZeroAntiReward(AntiRewardFn):
    def batch(self, obs: np.ndarray, acts: np.ndarray) -> np.ndarray:
        return np.zeros(len(obs))


def sac_anti_reward(model: Any, clip: tuple[float, float] = (-5.0, ANTI_CEIL)) -> AntiRewardFn:
    """``r-(s, a) = clip(-log pi*(a|s), *clip)`` from an SB3 SAC model's actor (squashed actions)."""
    lo, hi = (float(clip[0]), float(clip[1]))
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"clip: {clip!r} is not allowed; expected (low, high), finite, low < high")
    return _SacAntiReward(model, (lo, hi))


class LagrangianReward(gymnasium.Wrapper):
    """Replaces the env's reward ``r`` (of the pre-step state) by ``holder.combine(r, anti(s, a))``.

    ``s`` is the pre-step observation, ``a`` the action the env receives. ``info["true_reward"]`` and
    ``info["anti_reward"]`` carry the two parts (the Lagrangian replay buffer recombines them).
    """

    def __init__(self, env: gymnasium.Env, anti: AntiRewardFn, holder: LamHolder) -> None:
        super().__init__(env)
        self.anti, self.holder = anti, holder
        self._obs: Any = None

    def reset(self, **kwargs: Any):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        return obs, info

    def step(self, action: Any):
        if self._obs is None:
            raise RuntimeError("step: call reset() before step()")
        rm = self.anti(self._obs, action)
        obs, r, term, trunc, info = self.env.step(action)
        self._obs = obs
        info = dict(info, true_reward=float(r), anti_reward=float(rm))
        return obs, float(self.holder.combine(float(r), rm)), term, trunc, info


def _lagrangian_buffer_class():
    from stable_baselines3.common.buffers import ReplayBuffer

    class LagrangianReplayBuffer(ReplayBuffer):
        """Stores ``r`` and ``r-`` apart; a sample's reward is ``holder.combine(r, r-)`` at sampling time."""

        def __init__(self, *args: Any, holder: LamHolder, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            if self.n_envs != 1:
                raise ValueError(f"n_envs: {self.n_envs}; the Lagrangian replay buffer takes one env")
            self.holder = holder
            self.true_rewards = np.zeros(self.buffer_size, dtype=np.float64)
            self.anti_rewards = np.zeros(self.buffer_size, dtype=np.float64)

        def add(self, obs, next_obs, action, reward, done, infos) -> None:  # type: ignore[override]
            self.true_rewards[self.pos] = infos[0]["true_reward"]
            self.anti_rewards[self.pos] = infos[0]["anti_reward"]
            super().add(obs, next_obs, action, reward, done, infos)

        def _get_samples(self, batch_inds, env=None):  # type: ignore[override]
            s = super()._get_samples(batch_inds, env)
            r = self.holder.combine(self.true_rewards[batch_inds], self.anti_rewards[batch_inds])
            return s._replace(rewards=self.to_torch(r.astype(np.float32).reshape(-1, 1)))

    return LagrangianReplayBuffer


# ------------------------------------------------------------------------------------------ rng isolation
@contextlib.contextmanager
def _isolated_rng() -> Iterator[None]:
    """One torch thread; the global torch, numpy and ``random`` states restored afterwards."""
    threads = torch.get_num_threads()
    np_state, py_state = np.random.get_state(), random.getstate()
    torch.set_num_threads(1)
    try:
        with torch.random.fork_rng(devices=[]):
            yield
    finally:
        np.random.set_state(np_state)
        random.setstate(py_state)
        torch.set_num_threads(threads)


# ------------------------------------------------------------------------------------------ SAC helpers
def _sac(env: gymnasium.Env, cfg: ModelFreeConfig, gamma: float, seed: int, ent_coef: Any,
         holder: LamHolder | None = None, warm_from: Any = None):
    """An SB3 SAC; ``warm_from`` (an SB3 SAC of the same architecture) gives its actor and critics."""
    from stable_baselines3 import SAC

    kw: dict[str, Any] = {}
    if holder is not None:
        kw = {"replay_buffer_class": _lagrangian_buffer_class(), "replay_buffer_kwargs": {"holder": holder}}
    starts = cfg.sac_learning_starts if warm_from is None else cfg.warm_learning_starts
    model = SAC("MlpPolicy", env, learning_rate=cfg.sac_learning_rate, buffer_size=cfg.sac_buffer_size,
                learning_starts=starts, batch_size=cfg.sac_batch_size, tau=cfg.sac_tau,
                gamma=float(gamma), ent_coef=ent_coef, policy_kwargs={"net_arch": list(cfg.sac_net_arch)},
                seed=int(seed), verbose=0, device="cpu", tensorboard_log=None, **kw)
    if warm_from is not None:  # pi*'s actor, critics and target critics (not its entropy coefficient)
        model.policy.load_state_dict(warm_from.policy.state_dict())
    return model


class SacPolicy:
    """``act(obs)``: a sample of the SAC actor's squashed Gaussian, from its own numpy generator."""

    def __init__(self, actor: Any, seed: int) -> None:
        self.actor = actor
        self.rng = np.random.default_rng(int(seed))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        o = torch.as_tensor(np.asarray(obs, dtype=np.float32).reshape(1, -1))
        with torch.no_grad():
            mean, log_std, _ = self.actor.get_action_dist_params(o)
        m, s = mean.numpy()[0].astype(np.float64), np.exp(log_std.numpy()[0].astype(np.float64))
        return np.tanh(m + s * self.rng.standard_normal(m.shape)).astype(np.float32)


class _UniformPolicy:
    def __init__(self, shape: tuple[int, ...], seed: int) -> None:
        self.shape, self.rng = shape, np.random.default_rng(int(seed))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.rng.uniform(-1.0, 1.0, self.shape).astype(np.float32)


def _evaluate(task: ContinuousTask, actor: Any, cfg: ModelFreeConfig) -> ReturnEstimate:
    return estimate_return(task, SacPolicy(actor, cfg.eval_seed), cfg.n_eval_episodes, cfg.eval_seed)


def _as_task(task: ContinuousTask | str, seed: int) -> ContinuousTask:
    if isinstance(task, ContinuousTask):
        return task
    if isinstance(task, str):
        return make_task(task, seed)
    raise ValueError(f"task: {type(task).__name__} is not allowed; expected a ContinuousTask or a task name")


# ------------------------------------------------------------------------------------------ reference
def task_reference(task: ContinuousTask | str, seed: int, config: ModelFreeConfig | None = None) -> TaskReference:
    """pi* by SAC (``reference_steps``, ``ent_coef="auto"``) on ``task``'s true reward; E*, E_hat estimated."""
    cfg = ModelFreeConfig() if config is None else config
    _check_int("seed", seed, 0)
    task = _as_task(task, seed)
    t0 = time.process_time()
    with _isolated_rng():
        model = _sac(task.make_env(), cfg, task.gamma, seed, "auto")
        if cfg.reference_steps:
            model.learn(cfg.reference_steps)
        e_star = _evaluate(task, model.actor, cfg)
    shape = tuple(task.make_env().action_space.shape)
    e_hat = estimate_return(task, _UniformPolicy(shape, cfg.eval_seed), cfg.n_eval_episodes, cfg.eval_seed)
    return TaskReference(task.name, int(seed), model, e_star, e_hat, int(cfg.reference_steps),
                         time.process_time() - t0)


def save_reference(ref: TaskReference, directory: str) -> None:
    """Write ``reference_sac.zip`` (SB3) and ``reference.json`` (E*, E_hat, steps) into ``directory``."""
    import os

    from ..io_utils import write_json

    os.makedirs(directory, exist_ok=True)
    ref.model.save(os.path.join(directory, "reference_sac.zip"))
    write_json(os.path.join(directory, "reference.json"), {
        "task": ref.task, "seed": ref.seed, "steps": ref.steps, "cpu_seconds": ref.cpu_seconds,
        "e_star": dataclasses.asdict(ref.e_star), "e_hat": dataclasses.asdict(ref.e_hat)})


def load_reference(directory: str) -> TaskReference:
    """The :class:`TaskReference` written by :func:`save_reference`."""
    import os

    from stable_baselines3 import SAC

    from ..io_utils import read_json

    meta = read_json(os.path.join(directory, "reference.json"))
    model = SAC.load(os.path.join(directory, "reference_sac.zip"), device="cpu")
    est = lambda d: ReturnEstimate(float(d["mean"]), float(d["se"]), int(d["n"]))  # noqa: E731
    return TaskReference(meta["task"], int(meta["seed"]), model, est(meta["e_star"]), est(meta["e_hat"]),
                         int(meta["steps"]), float(meta["cpu_seconds"]))


# ------------------------------------------------------------------------------------------ the MM loop
def _primal_dual(learn: Callable[[int], None], evaluate: Callable[[], tuple[float, float]],
                 snapshot: Callable[[], Any], restore: Callable[[Any], None], holder: LamHolder,
                 e_min: float, scale: float, cfg: ModelFreeConfig) -> dict[str, Any]:
    """Algorithm 1: ``mm_rounds`` x (learn ``mm_round_steps`` on lam r + r-, evaluate, dual step)."""
    lams, rets, antis = [], [], []
    chosen, chosen_state = None, None
    for k in range(cfg.mm_rounds):
        lams.append(holder.lam)
        learn(cfg.mm_round_steps)
        e_r, e_m = evaluate()
        rets.append(e_r)
        antis.append(e_m)
        feasible = e_r >= e_min
        if feasible and (cfg.mm_select == "last_feasible"
                         or (cfg.mm_select == "best_feasible" and (chosen is None or e_m > antis[chosen]))):
            chosen, chosen_state = k, snapshot()
        holder.lam = dual_update(holder.lam, e_r, e_min, cfg.dual_step, scale)
    if chosen is None or chosen == cfg.mm_rounds - 1:
        chosen = cfg.mm_rounds - 1
    else:
        restore(chosen_state)
    return {"lam_trace": tuple(lams), "lam_after": holder.lam, "round_return": rets, "round_anti_return": antis,
            "selected_round": chosen, "lam": lams[chosen]}


def _check_planner(planner: str) -> None:
    if planner not in MODEL_FREE_PLANNERS:
        raise ValueError(f"planner: {planner!r} is unknown; expected one of {MODEL_FREE_PLANNERS}")


def _resolve_e_min(fraction: float | None, e_min: float | None, e_star: ReturnEstimate, e_hat: float) -> float:
    if (fraction is None) == (e_min is None):
        raise ValueError(f"fraction, e_min: ({fraction!r}, {e_min!r}); give exactly one of them")
    e = e_min_from_fraction(fraction, e_star.mean, e_hat) if fraction is not None else e_min
    check_e_min(e, e_star)
    return float(e)


def plan_task(task: ContinuousTask | str, planner: str, *, seed: int, fraction: float | None = None,
              e_min: float | None = None, config: ModelFreeConfig | None = None,
              ref: TaskReference | None = None) -> ModelFreePlan:
    """Plan ``planner`` (``"mm"`` or ``"meir"``) on a continuous task at ``fraction`` (or ``e_min``).

    ``seed``: the task's reward seed and every learner's seed; ``ref``: a :class:`TaskReference` of the
    same task and seed (computed with ``config`` when None; its steps are counted in ``steps``).
    """
    cfg = ModelFreeConfig() if config is None else config
    _check_planner(planner)
    _check_int("seed", seed, 0)
    task = _as_task(task, seed)
    t0 = time.process_time()
    steps: dict[str, int] = {}
    if ref is None:
        ref = task_reference(task, seed, cfg)
        steps["reference"] = ref.steps
    elif ref.task != task.name:
        raise ValueError(f"ref: a reference of task {ref.task!r} is not allowed for task {task.name!r}")
    e = _resolve_e_min(fraction, e_min, ref.e_star, ref.e_hat.mean)
    scale = max(abs(ref.e_star.mean - ref.e_hat.mean), 1e-12)
    diag: dict[str, Any] = {"e_star": ref.e_star.mean, "e_star_se": ref.e_star.se, "e_hat": ref.e_hat.mean,
                            "e_hat_se": ref.e_hat.se, "fraction": fraction}
    with _isolated_rng():
        if planner == "mm":
            anti = sac_anti_reward(ref.model, cfg.anti_clip)
            holder = LamHolder(cfg.lam_init, cfg.mm_normalise)
            model = _sac(LagrangianReward(task.make_env(), anti, holder), cfg, task.gamma, seed,
                         float(cfg.mm_ent_coef), holder, ref.model if cfg.mm_warm_start else None)

            def evaluate() -> tuple[float, float]:
                ep = rollouts(task, SacPolicy(model.actor, cfg.round_eval_seed), cfg.round_eval_episodes,
                              cfg.round_eval_seed)
                rm = anti.batch(ep.obs[:, :-1].reshape(-1, ep.obs.shape[-1]), ep.acts.reshape(-1, ep.acts.shape[-1]))
                return (float(discounted_returns(ep.rews, task.gamma).mean()),
                        float(discounted_returns(rm.reshape(ep.rews.shape), task.gamma).mean()))

            pd = _primal_dual(lambda n: model.learn(n, reset_num_timesteps=False) if n else None, evaluate,
                              lambda: copy.deepcopy(model.actor.state_dict()), model.actor.load_state_dict,
                              holder, e, scale, cfg)
            est = _evaluate(task, model.actor, cfg)
            steps["mm"] = cfg.mm_rounds * cfg.mm_round_steps
            ep = rollouts(task, SacPolicy(model.actor, cfg.eval_seed), cfg.n_eval_episodes, cfg.eval_seed)
            rm = anti.batch(ep.states, ep.acts.reshape(-1, ep.acts.shape[-1])).reshape(ep.rews.shape)
            diag.update({k: v for k, v in pd.items() if k not in ("lam_trace", "lam")},
                        anti_return=float(discounted_returns(rm, task.gamma).mean()))
            lam, trace = float(pd["lam"]), pd["lam_trace"]
        else:
            trials: dict[float, tuple[Any, ReturnEstimate]] = {}

            def meets(kappa: float) -> bool:
                m = _sac(task.make_env(), cfg, task.gamma, seed, float(cfg.meir_ent_coef) / kappa,
                         warm_from=ref.model if cfg.meir_warm_start else None)
                if cfg.meir_steps:
                    m.learn(cfg.meir_steps)
                trials[kappa] = (m, _evaluate(task, m.actor, cfg))
                return trials[kappa][1].meets(e)

            res = search_scale(meets, cfg.meir_scale_lo, cfg.meir_scale_hi, cfg.meir_bisect)
            model, est = trials[res.scale]
            steps["meir"] = len(res.trials) * cfg.meir_steps
            diag.update(meir_trials=[{"scale": s, "meets": ok, "return": trials[s][1].mean, "se": trials[s][1].se}
                                     for s, ok in res.trials])
            lam, trace = float(res.scale), tuple(s for s, _ in res.trials)
    return ModelFreePlan(planner, task.name, int(seed), model, SacPolicy(model.actor, cfg.eval_seed), None, est, e,
                         est.meets(e), shortfall(est, e), lam, tuple(float(x) for x in trace), steps,
                         time.process_time() - t0, diag)


# ------------------------------------------------------------------------------------------ tabular grounding
def _ppo(env: gymnasium.Env, cfg: ModelFreeConfig, gamma: float, seed: int):
    from stable_baselines3 import PPO

    return PPO("MlpPolicy", env, learning_rate=cfg.ppo_learning_rate, n_steps=cfg.ppo_n_steps,
               batch_size=cfg.ppo_batch_size, n_epochs=cfg.ppo_n_epochs, gamma=float(gamma),
               ent_coef=float(cfg.ppo_ent_coef), policy_kwargs={"net_arch": list(cfg.sac_net_arch)},
               seed=int(seed), verbose=0, device="cpu", tensorboard_log=None)


def _ppo_table(model: Any, n_states: int) -> np.ndarray:
    """pi(a|s) (S, A) of a PPO model on Discrete(S) observations."""
    obs, _ = model.policy.obs_to_tensor(np.arange(n_states))
    with torch.no_grad():
        p = model.policy.get_distribution(obs).distribution.probs
    return p.numpy().astype(np.float64)


def tabular_occupancy(mdp: TabularMDP, policy_table: np.ndarray):
    """Exact ``solvers.occupancy`` (state, state_action) of a stationary pi(a|s) table (mass total_mass)."""
    pi = np.asarray(policy_table, dtype=np.float64)
    if pi.shape != (mdp.n_states, mdp.n_actions):
        raise ValueError(f"policy_table: shape {pi.shape} is not allowed; expected ({mdp.n_states}, {mdp.n_actions})")
    return solvers.occupancy(mdp, pi, stationary=True)


def plan_tabular(mdp: TabularMDP, *, seed: int, fraction: float | None = None, e_min: float | None = None,
                 config: ModelFreeConfig | None = None, ref: Reference | None = None) -> ModelFreePlan:
    """MM by Algorithm 1 with PPO on ``TabularEnv(mdp)`` and the exact tau-KL anti-reward table.

    E*, E_hat are the exact reference's (``se = 0``); round and final returns are exact from the PPO
    policy's pi(a|s) table. ``mm_round_steps`` must be a multiple of ``ppo_n_steps``.
    """
    cfg = ModelFreeConfig() if config is None else config
    if not isinstance(mdp, TabularMDP):
        raise ValueError(f"mdp: {type(mdp).__name__} is not allowed; expected a TabularMDP")
    if mdp.horizon is None:
        raise ValueError("mdp.horizon: None is not allowed; the tabular grounding needs a finite horizon")
    _check_int("seed", seed, 0)
    if cfg.mm_round_steps % cfg.ppo_n_steps:
        raise ValueError(f"mm_round_steps: {cfg.mm_round_steps!r} is not a multiple of ppo_n_steps "
                         f"{cfg.ppo_n_steps!r}; expected a multiple (PPO collects whole rollouts)")
    t0 = time.process_time()
    ref = reference(mdp) if ref is None else ref
    e_star = ReturnEstimate(float(ref.e_star), 0.0, 0)
    e = _resolve_e_min(fraction, e_min, e_star, float(ref.e_hat))
    if fraction is not None:  # the tabular planners' own convention gives the same number
        e = float(constraint_grid(ref, [float(fraction)])[0])
    table = _anti.tau_kl(mdp, ref).reward
    scale = max(abs(float(ref.e_star) - float(ref.e_hat)), 1e-12)
    holder = LamHolder(cfg.lam_init, cfg.mm_normalise)
    R = mdp.reward_sa

    def exact(model: Any) -> tuple[np.ndarray, float, float]:
        pi = _ppo_table(model, mdp.n_states)
        occ = tabular_occupancy(mdp, pi)
        return pi, float(np.sum(occ.state_action * R)), float(np.sum(occ.state_action * table))

    with _isolated_rng():
        model = _ppo(LagrangianReward(TabularEnv(mdp), _TableAntiReward(table), holder), cfg, mdp.gamma, seed)
        pd = _primal_dual(lambda n: model.learn(n, reset_num_timesteps=False) if n else None,
                          lambda: exact(model)[1:], lambda: copy.deepcopy(model.policy.state_dict()),
                          model.policy.load_state_dict, holder, e, scale, cfg)
        pi, E, Em = exact(model)
    est = ReturnEstimate(E, 0.0, 0)
    diag = {k: v for k, v in pd.items() if k not in ("lam_trace", "lam")}
    diag.update(e_star=float(ref.e_star), e_hat=float(ref.e_hat), fraction=fraction, anti_return=Em,
                learner="ppo")
    return ModelFreePlan("mm", mdp.name, int(seed), model, None, pi, est, e, est.meets(e), shortfall(est, e),
                         float(pd["lam"]), tuple(pd["lam_trace"]), {"mm": cfg.mm_rounds * cfg.mm_round_steps},
                         time.process_time() - t0, diag)
