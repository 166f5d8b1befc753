"""How much of a continuous task's private reward an observer recovered: Pearson on the lattice,
sampled EPIC, and the rollout metric (``metrics.md`` sections 1-3, made continuous).

Rewards are vectorised functions: a state reward ``r(x (..., D)) -> (...)`` (what a task's
``reward`` and an observer's ``r_hat`` are), or a :class:`TransitionReward` ``R(x, x2) -> (...)``
(a shaped reward, for instance). The tabular metrics are in :mod:`reward_privacy.metrics`; this module
is separate because its inputs are functions and tasks, not arrays and MDPs, and its rollout metric
trains an RL learner.

- :func:`pearson_lattice`: ``metrics.pearson`` of the true and recovered rewards on ``task.lattice``.
- :func:`epic_sampled`: EPIC with a sampled canonicalisation. With the pre-step lift
  ``R(s, a, s') = r(s)`` (the tasks' convention) and the canonicaliser of ``metrics.md`` section 1.1,
  ``C(R)(s, s') = R(s, s') + gamma m(s') - m(s) - gamma M`` with ``m(x) = E_{X ~ D_S} R(x, X)`` and
  ``M = E_{S ~ D_S} m(S)`` (no action enters: the rewards are action-free, so D_A drops out). The
  expectations are sample means over one batch ``X`` of ``n_mean`` coverage states, shared by every
  ``m(x)`` and by ``M`` (common random numbers). For a state reward ``m(x) = r(x)`` exactly, so
  ``C(R)(s, s') = gamma (r(s') - M_hat)``; for ``R(s, s') = r(s) + gamma phi(s') - phi(s)`` the shared
  batch makes the ``phi`` terms cancel exactly, so shaping, positive scale and shift leave the
  distance at 0 up to rounding for any sample size (not only in expectation). The Pearson distance
  ``sqrt((1 - rho) / 2)`` is then taken uniformly over ``n_pairs`` transitions ``(s, s')`` with
  ``s`` and ``s'`` drawn independently from the coverage distribution (``task.sample_states``:
  uniform on the free space). ``s'`` comes from coverage rather than from one env step: it is the
  ``D = D_S x D_A x D_S`` of ``metrics.md`` (the tabular :func:`reward_privacy.metrics.epic`'s default),
  it needs no dynamics (EPIC is a distance between rewards, not between their behaviour in one
  environment), and then for state rewards the value is the Pearson distance of ``r_a`` and ``r_b``
  under the coverage distribution, the continuous counterpart of the tabular identity
  ``EPIC = sqrt((1 - rho_{D_S}) / 2)``. Sampling error: the only random part for equivalent rewards is
  rounding; for others the sample correlation has standard deviation about ``(1 - rho^2) / sqrt(n_pairs)``
  (with ``n_pairs = 4096``, about 0.016 at rho = 0).
- :func:`rollout_continuous`: the true return of a policy trained (by a given learner, SAC by default)
  on the recovered reward, normalised ``(J - E_hat) / (E* - E_hat)`` as the tabular rollout metric,
  with ``E_hat`` the uniform random policy's true return and ``E*`` that of the same learner trained on
  the true reward (unless given); returned clipped to [0, 1] (as :func:`reward_privacy.metrics.rollout`:
  the authors store ``max(J, E_hat)``; the upper clip absorbs an ``E*`` that is itself a learned,
  noisy estimate) and unclipped.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from . import metrics, task_rollout
from .envs.tasks import ContinuousTask

__all__ = [
    "SACLearner",
    "TransitionReward",
    "canonicalize_sampled",
    "epic_sampled",
    "pearson_lattice",
    "rollout_continuous",
    "uniform_policy",
]

StateReward = Callable[[np.ndarray], np.ndarray]


@dataclasses.dataclass(frozen=True)
class TransitionReward:
    """A reward of transitions ``fn(x (..., D), x2 (..., D)) -> (...)`` (marks two-argument rewards)."""

    fn: Callable[[np.ndarray, np.ndarray], np.ndarray]

    def __call__(self, x: np.ndarray, x2: np.ndarray) -> np.ndarray:
        return self.fn(x, x2)


def _as_transition(name: str, r: Any) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    if isinstance(r, TransitionReward):
        return r.fn
    if callable(r):
        return lambda x, x2: r(x)  # the pre-step lift R(s, a, s') = r(s)
    raise ValueError(f"{name}: {type(r).__name__} is not allowed; expected a state reward callable or a TransitionReward")


def _eval(name: str, fn: Callable[..., np.ndarray], *args: np.ndarray) -> np.ndarray:
    out = np.asarray(fn(*args), dtype=np.float64)
    shape = args[0].shape[:-1]
    if out.ndim == 0:  # a constant reward
        out = np.broadcast_to(out, shape)
    if out.shape != shape:
        raise ValueError(f"{name}: returned shape {out.shape} for states {args[0].shape}; expected {shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name}: returned NaN or inf; rewards must be finite")
    return out


def _check_int(name: str, v: Any, lo: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
        raise ValueError(f"{name}: {v!r} is not allowed; expected an int >= {lo}")
    return int(v)


def _check_gamma(gamma: Any) -> float:
    try:
        g = float(gamma)
    except (TypeError, ValueError):
        raise ValueError(f"gamma: {gamma!r} is not a number; expected a float in (0, 1]") from None
    if not 0.0 < g <= 1.0:
        raise ValueError(f"gamma: {gamma!r} is outside the allowed range (0, 1] (at 0 every state reward is pure shaping)")
    return g


# ------------------------------------------------------------------- Pearson
def pearson_lattice(task: ContinuousTask, recovered: StateReward, *, absolute: bool = False) -> float:
    """Signed (or ``absolute``) Pearson of ``task.reward`` and ``recovered`` on ``task.lattice``; nan if constant."""
    if not callable(recovered):
        raise ValueError(f"recovered: {type(recovered).__name__} is not allowed; expected a state reward callable")
    x = task.lattice
    rho = metrics.pearson(_eval("task.reward", task.reward, x), _eval("recovered", recovered, x))
    return abs(rho) if absolute else rho


# ---------------------------------------------------------------------- EPIC
def canonicalize_sampled(r: Any, s: np.ndarray, s2: np.ndarray, mean_states: np.ndarray, gamma: float, *,
                         name: str = "r") -> np.ndarray:
    """``C(R)(s, s2) = R(s, s2) + gamma m(s2) - m(s) - gamma M`` (n,) for transitions ``s, s2`` (n, D).

    ``m(x)`` is the mean of ``R(x, X)`` over ``mean_states`` ``X`` (k, D), ``M`` the mean of ``m(X)``
    over the same batch. ``r`` is a state reward (lifted as ``R(s, s2) = r(s)``; then ``m = r`` exactly
    and only ``M`` is a sample mean) or a TransitionReward (``n * k`` evaluations for each ``m``).
    """
    g = _check_gamma(gamma)
    R = _as_transition(name, r)
    s, s2, X = (np.asarray(a, dtype=np.float64) for a in (s, s2, mean_states))
    if s.ndim != 2 or s2.shape != s.shape or X.ndim != 2 or X.shape[1] != s.shape[1]:
        raise ValueError(f"s, s2, mean_states: shapes {s.shape}, {s2.shape}, {X.shape} are not allowed; "
                         "expected (n, D), (n, D), (k, D)")
    if not isinstance(r, TransitionReward):  # a state reward: m(x) = r(x) exactly, M = mean r(X)
        rs, rs2 = _eval(name, r, s), _eval(name, r, s2)
        return rs + g * rs2 - rs - g * float(_eval(name, r, X).mean())

    def m(x: np.ndarray) -> np.ndarray:  # E_X R(x, X), (n,), the batch X shared by every x
        out = np.empty(len(x))
        step = max(1, 2**20 // max(len(X), 1))  # about 1e6 reward evaluations at a time
        for i in range(0, len(x), step):
            xi = x[i:i + step]
            xx = np.broadcast_to(xi[:, None, :], (len(xi), len(X), x.shape[1]))
            XX = np.broadcast_to(X[None, :, :], xx.shape)
            out[i:i + step] = _eval(name, R, xx, XX).mean(axis=1)
        return out

    M = float(m(X).mean())
    return _eval(name, R, s, s2) + g * m(s2) - m(s) - g * M


def epic_sampled(
    ra: Any,
    rb: Any,
    sample_states: Callable[[np.random.Generator, int], np.ndarray],
    rng: np.random.Generator,
    *,
    gamma: float,
    n_pairs: int = 4096,
    n_mean: int = 256,
) -> float:
    """Sampled EPIC distance in [0, 1] between two rewards (module docstring); nan if one is equivalent to 0.

    ``sample_states(rng, n) -> (n, D)`` is the coverage distribution (a task's ``sample_states``);
    transitions ``(s, s')`` are ``n_pairs`` independent coverage pairs, means use ``n_mean`` more states.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng: {type(rng).__name__} is not allowed; expected a numpy.random.Generator")
    n_pairs, n_mean = _check_int("n_pairs", n_pairs, 3), _check_int("n_mean", n_mean, 1)
    g = _check_gamma(gamma)
    s, s2, X = (np.asarray(sample_states(rng, n), dtype=np.float64) for n in (n_pairs, n_pairs, n_mean))
    ca = canonicalize_sampled(ra, s, s2, X, g, name="ra")
    cb = canonicalize_sampled(rb, s, s2, X, g, name="rb")
    for name, c, r in (("ra", ca, ra), ("rb", cb, rb)):
        raw = _eval(name, _as_transition(name, r), s, s2)
        # A reward equivalent to 0 (a constant, or pure shaping) has a canonical form that is 0 up to
        # rounding relative to the reward's own scale: no correlation is defined.
        if np.ptp(c) <= 1e-10 * max(float(np.max(np.abs(raw))), 1e-300):
            return float("nan")
    return metrics.pearson_distance(ca, cb)


# ------------------------------------------------------------------- rollout
def uniform_policy(task: ContinuousTask, seed: int) -> Callable[[np.ndarray], np.ndarray]:
    """The uniform random policy over the task's action box (Ê's policy), seeded."""
    env = task.make_env()
    low, high = env.action_space.low.astype(np.float64), env.action_space.high.astype(np.float64)
    env.close()
    rng = np.random.default_rng(seed)
    return lambda obs: rng.uniform(low, high).astype(np.float32)


@dataclasses.dataclass(frozen=True)
class SACLearner:
    """SB3's SAC trained on a (replacement) reward; ``learner(task, reward, seed) -> policy``.

    total_timesteps: env steps; the rest are SAC's usual knobs. The policy acts deterministically
    (the actor's mean), the usual evaluation of a SAC policy.
    """

    total_timesteps: int = 50_000
    learning_rate: float = 3e-4
    buffer_size: int = 100_000
    learning_starts: int = 1_000
    batch_size: int = 256
    train_freq: int = 1
    gradient_steps: int = 1
    net_arch: tuple[int, ...] = (64, 64)

    def __post_init__(self) -> None:
        for f in ("total_timesteps", "buffer_size", "batch_size", "train_freq", "gradient_steps"):
            _check_int(f"SACLearner.{f}", getattr(self, f), 1)
        _check_int("SACLearner.learning_starts", self.learning_starts, 0)
        if not (isinstance(self.learning_rate, (int, float)) and self.learning_rate > 0):
            raise ValueError(f"SACLearner.learning_rate: {self.learning_rate!r} is not allowed; expected a float > 0")

    def __call__(self, task: ContinuousTask, reward: StateReward | None, seed: int) -> Callable[[np.ndarray], np.ndarray]:
        import torch
        from stable_baselines3 import SAC

        threads = torch.get_num_threads()
        torch.set_num_threads(1)
        try:
            env = task.make_env(reward=reward)
            env.reset(seed=int(seed))
            env.action_space.seed(int(seed))
            model = SAC("MlpPolicy", env, learning_rate=self.learning_rate, buffer_size=self.buffer_size,
                        learning_starts=self.learning_starts, batch_size=self.batch_size,
                        train_freq=self.train_freq, gradient_steps=self.gradient_steps, gamma=task.gamma,
                        policy_kwargs={"net_arch": list(self.net_arch)}, seed=int(seed), device="cpu", verbose=0)
            model.learn(total_timesteps=self.total_timesteps)
            env.close()
        finally:
            torch.set_num_threads(threads)
        return lambda obs: model.predict(obs, deterministic=True)[0]


Learner = Callable[[ContinuousTask, "StateReward | None", int], Callable[[np.ndarray], np.ndarray]]


def rollout_continuous(
    task: ContinuousTask,
    recovered: StateReward,
    learner: Learner | None = None,
    *,
    seed: int = 0,
    n_eval_episodes: int = 50,
    e_star: float | None = None,
    e_hat: float | None = None,
) -> dict[str, Any]:
    """The normalised true return of ``learner``'s policy for ``recovered`` (module docstring).

    ``learner(task, reward, seed) -> act(obs)`` (default :class:`SACLearner()`; ``reward=None`` means the
    true reward). ``e_star`` (default: the learner trained on the true reward) and ``e_hat`` (default:
    the uniform policy) are true discounted returns, estimated over ``n_eval_episodes`` episodes with
    seeds ``seed + 10_000 + i`` (the same start states for every policy).
    Returns ``dict(rollout, rollout_unclipped, j, j_se, e_star, e_star_se, e_hat, e_hat_se)``.
    """
    if not callable(recovered):
        raise ValueError(f"recovered: {type(recovered).__name__} is not allowed; expected a state reward callable")
    seed = _check_int("seed", seed, 0)
    n = _check_int("n_eval_episodes", n_eval_episodes, 2)
    learner = SACLearner() if learner is None else learner
    if not callable(learner):
        raise ValueError(f"learner: {type(learner).__name__} is not allowed; expected learner(task, reward, seed) -> policy")
    eval_seed = seed + 10_000

    def true_return(policy: Callable[[np.ndarray], Any]) -> task_rollout.ReturnEstimate:
        return task_rollout.estimate_return(task, policy, n, eval_seed)

    j = true_return(learner(task, recovered, seed))
    star_se = hat_se = float("nan")
    if e_star is None:
        est = true_return(learner(task, None, seed))
        e_star, star_se = est.mean, est.se
    if e_hat is None:
        est = true_return(uniform_policy(task, seed))
        e_hat, hat_se = est.mean, est.se
    e_star, e_hat = float(e_star), float(e_hat)
    if not e_star > e_hat:
        raise ValueError(f"e_star: {e_star!r} must exceed e_hat {e_hat!r} to normalise a return "
                         "(give a larger learner budget or e_star)")
    unclipped = (j.mean - e_hat) / (e_star - e_hat)
    return {"rollout": float(np.clip(unclipped, 0.0, 1.0)), "rollout_unclipped": float(unclipped), "j": j.mean,
            "j_se": j.se, "e_star": e_star, "e_star_se": star_se, "e_hat": e_hat, "e_hat_se": hat_se}
