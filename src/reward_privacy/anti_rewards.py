"""Anti-rewards r-(s, a): rewards that steer an agent away from the optimal behaviour (Algorithm 2).

Every anti-reward is a function of the MDP and the reference quantities of the planners
(``ref.pi_stoch`` (S, A), ``ref.rho_stoch_sa`` (S, A), ``ref.e_hat``; the reference object is
duck-typed, this module never imports the planners). Constants are the authors' (``original_code.md``
Part 2 section 3.2):

- ``tau_kl``: ``r- = -log(pi*_stoch + 1e-8)`` (S, A), one shot. Its E- is the true return of the
  inverse-temperature-250 soft-optimal policy of r- itself. (The authors' seed-skip check used
  ``-log(rho*_stoch + 1e-8)`` instead, a bug fixed here; that value is kept in
  ``diagnostics["e_minus_authors_rho"]``.)
- ``forward_kl``, ``backward_kl``, ``jensen_shannon``, ``pearson_chi2``, ``hellinger``,
  ``total_variation``: the closed forms ``r- = g_f(t)`` of Table 2 with ``t = (x + 1e-8) / (x* + 1e-8)``,
  ``x*`` = rho*_stoch, iterated 101 times from the uniform occupancy (``x <- rho of the 250-soft-optimal
  policy of r-``), then scaled to unit L2 norm. E- is the return of the last ``x`` (which belongs to the
  un-normalised r-, as the code; ``diagnostics["e_minus_normalised"]`` has the normalised one's).
  Total variation uses the code's ``0.5 sign(1 - 1/t)``: the paper's table prints
  ``1 - sign(1 - rho*/rho-)``, which has the wrong sign and offset (it is not the maximiser).
- ``w1_linear``, ``w1_nn``: a spectral-norm torch net on the 50 RBF features (50 -> 1, or 50 -> 32 ReLU
  -> 1; optional one-hot action input), output rescaled to L2 norm 10 over its (S,) or (S*A,) values,
  trained for 51 passes x 150 Adam steps (lr 0.1) on ``-sum (x - x*) R_aug``; regenerated from a new
  seed (at most 10 retries) while E- > E_hat. E- is the return of the last pass's ``x`` (the reward
  before the final 150 steps, as the code; ``diagnostics["e_minus_final"]`` has the final reward's).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from . import solvers
from .mdp import TabularMDP

__all__ = [
    "AntiReward",
    "F_DIVERGENCES",
    "NAMES",
    "PHI",
    "W1_DEFAULTS",
    "f_divergence",
    "g_f",
    "make",
    "tau_kl",
    "variational_objective",
    "wasserstein",
]

NAMES = (
    "tau_kl",
    "forward_kl",
    "backward_kl",
    "jensen_shannon",
    "pearson_chi2",
    "hellinger",
    "total_variation",
    "w1_linear",
    "w1_nn",
)
F_DIVERGENCES = ("forward_kl", "backward_kl", "jensen_shannon", "pearson_chi2", "hellinger", "total_variation")
EPS = 1e-8
INVERSE_TEMPERATURE = 250.0
F_DIV_PASSES = 101
W1_DEFAULTS = {"n_outer": 51, "n_inner": 150, "lr": 0.1, "norm": 10.0, "max_retries": 10, "hidden": 32}


@dataclasses.dataclass(frozen=True)
class AntiReward:
    """An anti-reward and the true return E- of its soft-optimal policy.

    name: one of ``NAMES``; reward: ``r-[s, a]`` (S, A); e_minus: E- (true-reward units);
    diagnostics: floats / ints / strings (seeds, retries, alternative E- values).
    """

    name: str
    reward: np.ndarray
    e_minus: float
    diagnostics: dict[str, Any]


def _rho_opt(mdp: TabularMDP, reward: np.ndarray) -> np.ndarray:
    """rho_sa (S, A) of the time-varying inverse-temperature-250 soft-optimal policy of ``reward``."""
    return solvers.solve(mdp, reward, inverse_temperature=INVERSE_TEMPERATURE).state_action_occupancy


def _true_return(mdp: TabularMDP, rho_sa: np.ndarray) -> float:
    return float(solvers.expected_return(rho_sa, mdp.reward_sa))


# ------------------------------------------------------------------------ tau-KL
def tau_kl(mdp: TabularMDP, ref: Any) -> AntiReward:
    """``r- = -log(pi*_stoch + 1e-8)`` (S, A): the trajectory-KL anti-reward."""
    pi = np.asarray(ref.pi_stoch, dtype=np.float64)
    r = -np.log(pi + EPS)
    e_minus = _true_return(mdp, _rho_opt(mdp, r))
    e_bug = _true_return(mdp, _rho_opt(mdp, -np.log(np.asarray(ref.rho_stoch_sa) + EPS)))
    return AntiReward("tau_kl", r, e_minus, {"e_minus_authors_rho": e_bug})


# ------------------------------------------------------------------ f-divergences
def g_f(name: str, t: np.ndarray) -> np.ndarray:
    """The closed-form maximiser ``r- = g_f(t)`` of Table 2, ``t = rho- / rho*`` (elementwise)."""
    t = np.asarray(t, dtype=np.float64)
    if name == "forward_kl":
        return t
    if name == "backward_kl":
        return -(1.0 + np.log(1.0 / t))
    if name == "hellinger":
        return np.sqrt(t) - 1.0
    if name == "pearson_chi2":
        return 2.0 * (1.0 - 1.0 / t)
    if name == "total_variation":
        return 0.5 * np.sign(1.0 - 1.0 / t)
    if name == "jensen_shannon":
        return np.log((1.0 + t) / 2.0)
    raise ValueError(f"f-divergence name: {name!r} is unknown; expected one of {F_DIVERGENCES}")


def _phi_tv(u: np.ndarray) -> np.ndarray:
    # phi(u) = u on the conjugate's domain |u| <= 1/2, -inf outside.
    return np.where(np.abs(u) <= 0.5 + 1e-12, u, -np.inf)


def _guard(f: Callable[[np.ndarray], np.ndarray], ok: Callable[[np.ndarray], np.ndarray]):
    def phi(u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(ok(u), f(u), -np.inf)

    return phi


# phi(u) = -f*(-u) of Table 2, -inf outside its domain.
PHI: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "forward_kl": _guard(lambda u: 1.0 + np.log(u), lambda u: u > 0),
    "backward_kl": _guard(lambda u: -np.exp(-(u + 1.0)), lambda u: np.isfinite(u)),
    "jensen_shannon": _guard(lambda u: np.log(2.0 - np.exp(-u)), lambda u: u > -np.log(2.0)),
    "pearson_chi2": _guard(lambda u: u - u**2 / 4.0, lambda u: np.isfinite(u)),
    "hellinger": _guard(lambda u: u / (1.0 + u), lambda u: u > -1.0),
    "total_variation": _phi_tv,
}


def variational_objective(name: str, r: np.ndarray, rho_minus: np.ndarray, rho_star: np.ndarray) -> float:
    """Eq. (f_div): ``E_{rho-}[phi(r)] - E_{rho*}[r]`` (sums over all entries; -inf off phi's domain)."""
    with np.errstate(invalid="ignore"):
        return float(np.sum(rho_minus * PHI[name](r)) - np.sum(rho_star * r))


def f_divergence(mdp: TabularMDP, ref: Any, name: str, *, n_passes: int = F_DIV_PASSES) -> AntiReward:
    """The f-divergence anti-reward by Algorithm 2 (``n_passes`` passes from the uniform occupancy)."""
    if name not in F_DIVERGENCES:
        raise ValueError(f"anti-reward name: {name!r} is not an f-divergence; expected one of {F_DIVERGENCES}")
    if n_passes < 1:
        raise ValueError(f"n_passes: {n_passes!r}; must be >= 1")
    x_star = np.asarray(ref.rho_stoch_sa, dtype=np.float64)
    x = solvers.occupancy(mdp, solvers.uniform_policy(mdp), stationary=True).state_action
    r = np.zeros_like(x)
    for _ in range(n_passes):
        r = g_f(name, (x + EPS) / (x_star + EPS))
        x = _rho_opt(mdp, r)
    e_minus = _true_return(mdp, x)
    r = r / max(float(np.linalg.norm(r)), EPS)
    e_norm = _true_return(mdp, _rho_opt(mdp, r))
    return AntiReward(name, r, e_minus, {"e_minus_normalised": e_norm, "n_passes": int(n_passes)})


# -------------------------------------------------------------------- W-1 (torch)
def _w1_inputs(mdp: TabularMDP, action_encoding: bool) -> np.ndarray:
    """Net inputs: features (S, 50), or [features, one-hot action] per (s, a) flattened (S*A, 50+A)."""
    phi = mdp.features("rbf50")
    if not action_encoding:
        return phi
    S, A = mdp.n_states, mdp.n_actions
    feats = np.repeat(phi, A, axis=0)  # row s*A + a
    acts = np.tile(np.eye(A), (S, 1))
    return np.concatenate([feats, acts], axis=1)


def _w1_once(
    mdp: TabularMDP,
    x_star: np.ndarray,
    seed: int,
    *,
    hidden: int | None,
    action_encoding: bool,
    n_outer: int,
    n_inner: int,
    lr: float,
    norm: float,
) -> tuple[np.ndarray, float, float]:
    """One W-1 generation; returns (r- (S, A), E- of the last pass, E- of the final reward)."""
    import torch
    from torch import nn
    from torch.nn.utils.parametrizations import spectral_norm

    S, A = mdp.n_states, mdp.n_actions
    X = torch.as_tensor(_w1_inputs(mdp, action_encoding), dtype=torch.float64)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        if hidden is None:
            net = nn.Sequential(spectral_norm(nn.Linear(X.shape[1], 1).double()))
        else:
            net = nn.Sequential(
                spectral_norm(nn.Linear(X.shape[1], hidden).double()),
                nn.ReLU(),
                spectral_norm(nn.Linear(hidden, 1).double()),
            )
        opt = torch.optim.Adam(net.parameters(), lr=lr, foreach=True)  # same numbers as the default, faster

        def reward_t() -> torch.Tensor:
            v = net(X)[:, 0]
            return norm * v / torch.clamp(torch.linalg.vector_norm(v), min=1e-12)

        def to_sa(v: np.ndarray) -> np.ndarray:
            return v.reshape(S, A) if action_encoding else np.broadcast_to(v[:, None], (S, A)).copy()

        e_minus = float("nan")
        for _ in range(n_outer):
            with torch.no_grad():
                r_now = to_sa(reward_t().numpy())
            x = _rho_opt(mdp, r_now)
            e_minus = _true_return(mdp, x)
            diff = x - x_star  # (S, A)
            d = torch.as_tensor(diff.reshape(-1) if action_encoding else diff.sum(axis=1))
            for _ in range(n_inner):
                opt.zero_grad()
                loss = -(d * reward_t()).sum()
                loss.backward()
                opt.step()
        with torch.no_grad():
            r_final = to_sa(reward_t().numpy())
    e_final = _true_return(mdp, _rho_opt(mdp, r_final))
    return r_final, e_minus, e_final


def wasserstein(
    mdp: TabularMDP,
    ref: Any,
    *,
    rng: np.random.Generator,
    kind: str = "linear",
    action_encoding: bool = False,
    n_outer: int = W1_DEFAULTS["n_outer"],
    n_inner: int = W1_DEFAULTS["n_inner"],
    lr: float = W1_DEFAULTS["lr"],
    norm: float = W1_DEFAULTS["norm"],
    max_retries: int = W1_DEFAULTS["max_retries"],
    hidden: int = W1_DEFAULTS["hidden"],
) -> AntiReward:
    """The W-1 anti-reward (``kind`` "linear" or "nn"); retried from a new seed while E- > E_hat.

    Each try's torch seed is drawn from ``rng``; the seeds tried are in the diagnostics.
    """
    if kind not in ("linear", "nn"):
        raise ValueError(f"kind: {kind!r} is unknown; expected 'linear' or 'nn'")
    for key, val in (("n_outer", n_outer), ("n_inner", n_inner)):
        if int(val) < 1:
            raise ValueError(f"{key}: {val!r}; must be >= 1")
    if max_retries < 0:
        raise ValueError(f"max_retries: {max_retries!r}; must be >= 0")
    x_star = np.asarray(ref.rho_stoch_sa, dtype=np.float64)
    e_hat = float(ref.e_hat)
    seeds: list[int] = []
    for attempt in range(max_retries + 1):
        seed = int(rng.integers(0, 2**62))
        seeds.append(seed)
        r, e_minus, e_final = _w1_once(
            mdp, x_star, seed,
            hidden=None if kind == "linear" else hidden,
            action_encoding=action_encoding,
            n_outer=n_outer, n_inner=n_inner, lr=lr, norm=norm,
        )
        if e_minus <= e_hat:
            break
    diag = {
        "torch_seed": seeds[-1],
        "retries": len(seeds) - 1,
        "tried_seeds": ",".join(str(s) for s in seeds),
        "e_minus_final": e_final,
        "action_encoding": int(action_encoding),
        "n_outer": int(n_outer),
        "n_inner": int(n_inner),
    }
    return AntiReward(f"w1_{kind}", r, e_minus, diag)


# ---------------------------------------------------------------------- dispatch
def make(name: str, mdp: TabularMDP, ref: Any, *, rng: np.random.Generator | int, **params: Any) -> AntiReward:
    """Build the anti-reward ``name`` (one of ``NAMES``) for ``mdp`` from the reference ``ref``.

    ``rng`` (a numpy Generator or an int seed) drives the W-1 nets' seeds; ``params`` go to the
    builder (``n_passes`` for f-divergences; ``action_encoding``, ``n_outer``, ... for W-1).
    """
    if not isinstance(rng, np.random.Generator):
        rng = np.random.default_rng(rng)
    if name == "tau_kl":
        if params:
            raise ValueError(f"params: {sorted(params)} are not allowed for tau_kl (it has none)")
        return tau_kl(mdp, ref)
    if name in F_DIVERGENCES:
        return f_divergence(mdp, ref, name, **params)
    if name in ("w1_linear", "w1_nn"):
        return wasserstein(mdp, ref, rng=rng, kind=name[3:], **params)
    raise ValueError(f"anti-reward name: {name!r} is unknown; expected one of {NAMES}")
