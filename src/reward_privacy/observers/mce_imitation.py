"""imitation's own ``MCEIRL`` on a seals ``TabularModelPOMDP``: the reference for :mod:`.mce_paper`.

The authors' setting (``original_code.md`` section 6.1): observations = the 50 RBF features,
``BasicRewardNet(hid_sizes=[256], use_action=False, use_next_state=False, use_done=False)``, Adam
lr 0.01, ``discount = mdp.gamma``, ``linf_eps = 1e-3``, ``grad_l2_eps = 1e-4``, ``max_iter = 1000``,
the demonstration given as a state occupancy (an empirical one, H+1 observations, for trajectories:
the same formula as imitation's ``_set_demo_from_trajectories``).

imitation (1.0.1 and HEAD) plans inside ``mce_occupancy_measures`` with ``mce_partition_fh(env,
reward=reward)``, dropping ``discount``; the authors patched their copy. We do not edit the installed
package: :func:`fixed_discount` temporarily rebinds that module function to one that passes the
discount on (``discount_fix=False`` runs upstream as is).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import numpy as np
import torch

from ..mdp import TabularMDP
from ..progress import bar
from ..rollout import Trajectories
from .base import ObserverResult, demo_occupancy

__all__ = ["DEFAULTS", "fixed_discount", "make_env", "make_reward_net", "observe", "train"]

DEFAULTS: dict[str, Any] = {
    "lr": 0.01,
    "max_iter": 1000,
    "linf_eps": 1e-3,
    "grad_l2_eps": 1e-4,
    "hidden": 256,
    "dtype": "float32",
    "discount_fix": True,
}


def make_env(mdp: TabularMDP) -> Any:
    """A seals ``TabularModelPOMDP`` of ``mdp`` whose observations are the rbf50 features."""
    from seals import base_envs

    if mdp.horizon is None:
        raise ValueError(f"horizon: None for MDP {mdp.name!r}; imitation's MCEIRL is finite-horizon")
    return base_envs.TabularModelPOMDP(
        transition_matrix=np.asarray(mdp.P),
        observation_matrix=mdp.features("rbf50"),
        reward_matrix=np.asarray(mdp.state_reward),
        horizon=int(mdp.horizon),
        initial_state_dist=np.asarray(mdp.start),
    )


def make_reward_net(env: Any, seed: int, hidden: int = 256, dtype: str = "float32") -> Any:
    """imitation's ``BasicRewardNet`` (state-only MLP F-hidden-1), initialised under ``torch.manual_seed(seed)``."""
    from imitation.rewards import reward_nets

    if dtype not in ("float32", "float64"):
        raise ValueError(f"dtype: {dtype!r} is not allowed; expected 'float32' or 'float64'")
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        net = reward_nets.BasicRewardNet(
            env.observation_space, env.action_space, hid_sizes=[int(hidden)],
            use_action=False, use_next_state=False, use_done=False,
        )
    return net.double() if dtype == "float64" else net


@contextlib.contextmanager
def fixed_discount() -> Iterator[None]:
    """Within the block, imitation's ``mce_occupancy_measures`` plans with the discount it is given."""
    from imitation.algorithms import mce_irl

    original = mce_irl.mce_occupancy_measures

    def occupancy_with_discount(env: Any, *, reward: Any = None, pi: Any = None, discount: float = 1.0) -> Any:
        if pi is None:  # upstream calls mce_partition_fh(env, reward=reward): the discount is lost
            _, _, pi = mce_irl.mce_partition_fh(env, reward=reward, discount=discount)
        return original(env, reward=reward, pi=pi, discount=discount)

    mce_irl.mce_occupancy_measures = occupancy_with_discount
    try:
        yield
    finally:
        mce_irl.mce_occupancy_measures = original


def train(
    mdp: TabularMDP, demo: np.ndarray, *, seed: int = 0, reward_net: Any = None, progress: bool = False,
    **params: Any,
) -> tuple[np.ndarray, Any, dict[str, Any]]:
    """Run imitation's ``MCEIRL`` on the demonstration occupancy ``demo`` (S,).

    Returns ``(recovered reward (S,), the trained reward net, diagnostics)``. The recovered reward
    is the last iteration's prediction before its optimizer step (the authors' patched ``train``),
    recorded here by wrapping ``_train_step``. ``progress`` shows a bar of the iterations on
    standard error.
    """
    from imitation.algorithms import mce_irl

    cfg = {**DEFAULTS, **params}
    unknown = sorted(set(cfg) - set(DEFAULTS))
    if unknown:
        raise ValueError(f"params: {unknown} unknown for mce_imitation; allowed {sorted(DEFAULTS)}")
    env = make_env(mdp)
    net = make_reward_net(env, seed, cfg["hidden"], cfg["dtype"]) if reward_net is None else reward_net
    algo = mce_irl.MCEIRL(
        np.asarray(demo, dtype=np.float64), env, net, rng=np.random.default_rng(seed),
        optimizer_kwargs={"lr": float(cfg["lr"])}, discount=float(mdp.gamma),
        linf_eps=float(cfg["linf_eps"]), grad_l2_eps=float(cfg["grad_l2_eps"]), log_interval=None,
    )
    record: dict[str, Any] = {"n_iter": 0}
    step = algo._train_step
    pbar = bar(int(cfg["max_iter"]), "MCE-IRL (imitation)", progress)

    def recording_step(obs_mat: torch.Tensor) -> tuple[np.ndarray, np.ndarray]:
        predicted_r_np, visitations = step(obs_mat)
        record["reward"] = np.asarray(predicted_r_np, dtype=np.float64).copy()
        record["linf"] = float(np.max(np.abs(algo.demo_state_om - visitations)))
        record["n_iter"] += 1
        pbar.update(1)
        return predicted_r_np, visitations

    algo._train_step = recording_step  # type: ignore[method-assign]
    ctx = fixed_discount() if cfg["discount_fix"] else contextlib.nullcontext()
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # tiny products: extra threads only contend with other processes
    try:
        with pbar, ctx, torch.random.fork_rng(devices=[]):
            algo.train(max_iter=int(cfg["max_iter"]))
    finally:
        torch.set_num_threads(threads)
    n_iter = int(record["n_iter"])
    diag = {"n_iter": n_iter, "linf": record["linf"],
            "converged": bool(n_iter < int(cfg["max_iter"]) or record["linf"] <= cfg["linf_eps"])}
    return record["reward"], net, diag


def observe(
    mdp: TabularMDP,
    *,
    state_occupancy: np.ndarray | None = None,
    trajectories: Trajectories | None = None,
    seed: int = 0,
    progress: bool = False,
    **params: Any,
) -> ObserverResult:
    """One imitation MCEIRL run on the true state occupancy (S,) or on trajectories (``progress``: a bar)."""
    demo = demo_occupancy(mdp, state_occupancy, trajectories, terms="H+1")
    r, _, diag = train(mdp, demo, seed=seed, progress=progress, **params)
    return ObserverResult("mce_imitation", r, r.copy(), diag)
