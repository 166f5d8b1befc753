"""AIRL (Fu et al. 2018) on a continuous-state task: imitation's ``AIRL`` with a state-only reward.

``fit(task, demos, config=AIRLConfig(), seed=0) -> ContinuousObserverResult`` trains imitation's
:class:`imitation.algorithms.adversarial.airl.AIRL` on demonstrations given as
:class:`reward_privacy.task_rollout.Episodes` and returns the recovered state reward as a vectorised
function ``r_hat(x (..., D)) -> (...)`` plus diagnostics.

Choices:

- Reward net: ``BasicShapedRewardNet(use_state=True, use_action=False, use_next_state=False,
  use_done=False)``: ``f(s, s') = g(s) + gamma h(s') - h(s)`` with a state-only ``g`` and a potential
  ``h``. ``r_hat`` is ``g``, the base (unshaped) net, which is what AIRL's ``reward_test`` returns: the
  shaped ``f`` is a reward of transitions whose potential terms absorb the advantage (``f`` estimates
  ``A*(s, a)`` at the optimum, not a reward), it needs an ``s'`` and is not a function of the state; the
  disentangled ``g`` is the state-only reward AIRL recovers up to a constant (under deterministic
  dynamics; here the noise is small, 0.005 per axis).
- Generator: PPO (AIRL's usual choice; its Gaussian policy gives the ``log pi(a|s)`` the discriminator
  needs for every action, including the scripted demonstrators' actions on the bounds of the action
  box, where SAC's squashed Gaussian has ``atanh(+-1) = inf``).
- Demonstrations: each episode is one ``Trajectory`` with ``terminal=True``: the generator's episodes
  are cut at the same fixed horizon and SB3's ``VecEnv`` reports that cut as ``done``, so expert and
  generator transitions carry the same ``done`` flags (they enter only the potential term, never ``g``).
- Determinism: SB3's seed, ``torch.manual_seed`` (reward-net initialisation and the demo loader's
  shuffling), numpy's global generator (imitation's replay buffer samples with ``np.random``) and the
  venv's reset seeds all come from ``seed``; the global generators' states are restored afterwards,
  and torch runs with one thread while fitting. Same inputs and seed give the same recovered reward.

Compatibility with the locked stack (imitation 1.0.1, SB3 2.9, gymnasium 1.4, torch without
tensorboard) is in :func:`_import_airl`; each workaround is pinned by a test.

Nothing here knows a planner.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import random
import sys
import tempfile
import time
import types as pytypes
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from ..envs.tasks import ContinuousTask
from ..task_rollout import Episodes

__all__ = ["AIRLConfig", "ContinuousObserverResult", "episodes_to_trajectories", "fit"]


@dataclasses.dataclass(frozen=True)
class AIRLConfig:
    """AIRL's budgets and hyper-parameters (defaults: the proposed realistic fit).

    total_timesteps: generator environment steps in all (rounds = total / (n_envs * n_steps)).
    n_envs: parallel (in-process) envs of the generator; n_steps: PPO rollout length per env.
    demo_batch_size: expert transitions per discriminator batch (as many generator ones);
    gen_replay_buffer_capacity: the generator transitions the discriminator samples from (default: the
    last round's); n_disc_updates_per_round: discriminator steps per round; disc_lr: its Adam rate.
    reward_hid_sizes, potential_hid_sizes: the reward and potential MLPs' hidden widths.
    ppo_*: PPO's batch size, epochs, learning rate, entropy coefficient, discount, clip range.

    The default (about 50 CPU seconds for 10 demonstrations on point_rooms): with a weaker
    discriminator (``disc_lr=3e-4``, 8 updates a round) the discriminator stays near chance (accuracy
    0.45) and the recovered reward's maximum lands away from the demonstrated goal; with this one
    (accuracy about 0.89) it lands on the goal.
    """

    total_timesteps: int = 200_000
    n_envs: int = 8
    n_steps: int = 256
    demo_batch_size: int = 512
    gen_replay_buffer_capacity: int | None = None
    n_disc_updates_per_round: int = 16
    disc_lr: float = 1e-3
    reward_hid_sizes: tuple[int, ...] = (64, 64)
    potential_hid_sizes: tuple[int, ...] = (64, 64)
    ppo_batch_size: int = 256
    ppo_n_epochs: int = 5
    ppo_learning_rate: float = 3e-4
    ppo_ent_coef: float = 0.0
    ppo_gamma: float | None = None  # None: the task's gamma
    ppo_clip_range: float = 0.2

    def __post_init__(self) -> None:
        for f in ("total_timesteps", "n_envs", "n_steps", "demo_batch_size", "n_disc_updates_per_round",
                  "ppo_batch_size", "ppo_n_epochs"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"AIRLConfig.{f}: {v!r} is not allowed; expected an int >= 1")
        cap = self.gen_replay_buffer_capacity
        if cap is not None and (isinstance(cap, bool) or not isinstance(cap, (int, np.integer)) or cap < 1):
            raise ValueError(f"AIRLConfig.gen_replay_buffer_capacity: {cap!r} is not allowed; expected None or an int >= 1")
        for f in ("disc_lr", "ppo_learning_rate", "ppo_clip_range"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ValueError(f"AIRLConfig.{f}: {v!r} is not allowed; expected a finite float > 0")
        if not (isinstance(self.ppo_ent_coef, (int, float)) and np.isfinite(self.ppo_ent_coef) and self.ppo_ent_coef >= 0):
            raise ValueError(f"AIRLConfig.ppo_ent_coef: {self.ppo_ent_coef!r} is not allowed; expected a float >= 0")
        if self.ppo_gamma is not None and not 0.0 < self.ppo_gamma <= 1.0:
            raise ValueError(f"AIRLConfig.ppo_gamma: {self.ppo_gamma!r} is not allowed; expected None or a float in (0, 1]")
        for f in ("reward_hid_sizes", "potential_hid_sizes"):
            v = getattr(self, f)
            if not isinstance(v, tuple) or not all(isinstance(w, int) and not isinstance(w, bool) and w >= 1 for w in v):
                raise ValueError(f"AIRLConfig.{f}: {v!r} is not allowed; expected a tuple of ints >= 1")
        rollout = self.n_envs * self.n_steps
        if self.total_timesteps < rollout:
            raise ValueError(
                f"AIRLConfig.total_timesteps: {self.total_timesteps!r} is not allowed; expected at least "
                f"n_envs * n_steps = {rollout} (one round)")
        if rollout % self.ppo_batch_size:
            raise ValueError(
                f"AIRLConfig.ppo_batch_size: {self.ppo_batch_size!r} is not allowed; expected a divisor of "
                f"n_envs * n_steps = {rollout}")
        if self.demo_batch_size > (self.gen_replay_buffer_capacity or rollout):
            raise ValueError(
                f"AIRLConfig.demo_batch_size: {self.demo_batch_size!r} is not allowed; expected at most the "
                f"generator replay buffer's capacity {self.gen_replay_buffer_capacity or rollout}")

    @property
    def n_rounds(self) -> int:
        return self.total_timesteps // (self.n_envs * self.n_steps)


@dataclasses.dataclass(frozen=True)
class ContinuousObserverResult:
    """A recovered state reward of a continuous task.

    name: the observer's name; reward: ``r_hat(x (..., D)) -> (...)`` float64, vectorised;
    diagnostics: scalars about the fit (rounds, CPU seconds, discriminator loss and accuracy).
    """

    name: str
    reward: Callable[[np.ndarray], np.ndarray]
    diagnostics: dict[str, Any] = dataclasses.field(default_factory=dict)


# ------------------------------------------------------------------ stack adapters
def _import_airl():
    """imitation's AIRL module, importable without tensorboard.

    imitation 1.0.1's ``adversarial/common.py`` imports ``torch.utils.tensorboard`` at module level,
    which needs the ``tensorboard`` package (not in the lock; it would bring grpcio and protobuf) and
    is used only with ``init_tensorboard=True``, which :func:`fit` never passes. So while that module
    is imported, ``torch.utils.tensorboard`` is a placeholder whose ``SummaryWriter`` raises; the
    placeholder is removed from ``sys.modules`` afterwards, so every other import of
    ``torch.utils.tensorboard`` (SB3's logger's, for instance) still sees the real ImportError.
    """
    name = "imitation.algorithms.adversarial.airl"
    if name in sys.modules:
        return sys.modules[name]
    try:
        importlib.import_module("torch.utils.tensorboard")
        return importlib.import_module(name)
    except ImportError:
        pass
    stub = pytypes.ModuleType("torch.utils.tensorboard")
    stub.__doc__ = "placeholder: tensorboard is not installed (reward_privacy.observers.airl)"

    class SummaryWriter:  # noqa: D101 - raises on use
        def __init__(self, *a: Any, **k: Any) -> None:
            raise ImportError("tensorboard is not installed; AIRL runs with init_tensorboard=False only")

    stub.SummaryWriter = SummaryWriter  # type: ignore[attr-defined]
    saved = sys.modules.get("torch.utils.tensorboard")
    sys.modules["torch.utils.tensorboard"] = stub
    try:
        return importlib.import_module(name)
    finally:
        if saved is None:
            sys.modules.pop("torch.utils.tensorboard", None)
        else:
            sys.modules["torch.utils.tensorboard"] = saved
        import torch.utils  # the submodule attribute would keep the stub reachable as torch.utils.tensorboard

        if getattr(torch.utils, "tensorboard", None) is stub:
            delattr(torch.utils, "tensorboard")


@contextlib.contextmanager
def _seeded_globals(seed: int) -> Iterator[None]:
    """Seed Python's, numpy's and torch's global generators (and one torch thread); restore them after."""
    import torch

    py_state, np_state, th_state = random.getstate(), np.random.get_state(), torch.get_rng_state()
    threads = torch.get_num_threads()
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    torch.set_num_threads(1)
    try:
        yield
    finally:
        random.setstate(py_state)
        np.random.set_state(np_state)
        torch.set_rng_state(th_state)
        torch.set_num_threads(threads)


# ------------------------------------------------------------------ demonstrations
def _check_episodes(task: ContinuousTask, demos: Episodes) -> None:
    if not isinstance(demos, Episodes):
        raise ValueError(f"demos: {type(demos).__name__} is not allowed; expected a task_rollout.Episodes")
    D = task.state_dim
    obs, acts = np.asarray(demos.obs), np.asarray(demos.acts)
    if obs.ndim != 3 or obs.shape[2] != D or obs.shape[0] < 1 or obs.shape[1] < 2:
        raise ValueError(f"demos.obs: shape {obs.shape} is not allowed; expected (N >= 1, H + 1 >= 2, {D})")
    if acts.ndim != 3 or acts.shape[:2] != (obs.shape[0], obs.shape[1] - 1):
        raise ValueError(f"demos.acts: shape {acts.shape} is not allowed; expected ({obs.shape[0]}, {obs.shape[1] - 1}, Da)")
    if obs.shape[1] - 1 != task.horizon:
        raise ValueError(
            f"demos.obs: {obs.shape[1] - 1} steps per episode is not allowed; expected the task's horizon "
            f"{task.horizon} (AIRL's fixed-horizon check compares expert and generator episodes)")
    for f, x in (("demos.obs", obs), ("demos.acts", acts)):
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{f}: contains NaN or inf; expected finite values")


def episodes_to_trajectories(demos: Episodes) -> list:
    """One imitation ``Trajectory`` per episode (float32 obs (H+1, D) and acts (H, Da), ``terminal=True``)."""
    from imitation.data import types as il_types

    return [
        il_types.Trajectory(obs=np.asarray(o, dtype=np.float32), acts=np.asarray(a, dtype=np.float32),
                            infos=None, terminal=True)
        for o, a in zip(demos.obs, demos.acts)
    ]


# ------------------------------------------------------------------ fit
def _state_reward_net(net: Any) -> Any:
    """The state-only base of a (shaped) reward net: what AIRL's ``reward_test`` unwraps to."""
    from imitation.rewards import reward_nets

    while isinstance(net, reward_nets.RewardNetWrapper):
        net = net.base
    if not isinstance(net, reward_nets.BasicRewardNet) or (net.use_action or net.use_next_state or net.use_done
                                                           or not net.use_state):
        raise TypeError(f"reward net: {type(net).__name__} is not a state-only BasicRewardNet")
    return net


def _reward_function(net: Any, state_dim: int) -> Callable[[np.ndarray], np.ndarray]:
    """``r_hat(x (..., D)) -> (...)``: the base (state-only) net, in eval mode, without gradients."""
    import torch

    net = net.eval()

    def r_hat(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        if x.ndim < 1 or x.shape[-1] != state_dim:
            raise ValueError(f"x: shape {x.shape} is not allowed; expected (..., {state_dim})")
        flat = torch.as_tensor(x.reshape(-1, state_dim), dtype=torch.float32)
        with torch.no_grad():
            # use_action/next_state/done are False: BasicRewardNet ignores the other three inputs.
            out = net(flat, None, None, None)
        return out.double().numpy().reshape(x.shape[:-1])

    return r_hat


def fit(task: ContinuousTask, demos: Episodes, config: AIRLConfig | None = None, *, seed: int = 0,
        progress: bool = False) -> ContinuousObserverResult:
    """Train AIRL on ``demos`` (episodes of ``task``) and return the recovered state reward."""
    config = AIRLConfig() if config is None else config
    if not isinstance(config, AIRLConfig):
        raise ValueError(f"config: {type(config).__name__} is not allowed; expected an AIRLConfig")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: {seed!r} is not allowed; expected an int >= 0")
    seed = int(seed)
    _check_episodes(task, demos)
    airl_mod = _import_airl()
    from imitation.rewards.reward_nets import BasicShapedRewardNet
    from imitation.util import logger as il_logger
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    gamma = task.gamma if config.ppo_gamma is None else config.ppo_gamma
    t0 = time.process_time()
    with _seeded_globals(seed), tempfile.TemporaryDirectory(prefix="airl-") as tmp:
        venv = DummyVecEnv([task.make_env for _ in range(config.n_envs)])
        venv.seed(seed)  # SB3 2.x: the seeds of the next reset (seed + i for env i)
        venv.action_space.seed(seed)
        reward_net = BasicShapedRewardNet(
            venv.observation_space, venv.action_space,
            reward_hid_sizes=config.reward_hid_sizes, potential_hid_sizes=config.potential_hid_sizes,
            use_state=True, use_action=False, use_next_state=False, use_done=False,
            discount_factor=task.gamma,
        )
        gen = PPO(
            "MlpPolicy", venv, n_steps=config.n_steps, batch_size=config.ppo_batch_size,
            n_epochs=config.ppo_n_epochs, learning_rate=config.ppo_learning_rate, ent_coef=config.ppo_ent_coef,
            gamma=gamma, clip_range=config.ppo_clip_range, seed=seed, device="cpu", verbose=0,
        )
        log = il_logger.configure(tmp, format_strs=[])  # no stdout/tensorboard writers
        trainer = airl_mod.AIRL(
            demonstrations=episodes_to_trajectories(demos),
            demo_batch_size=config.demo_batch_size,
            gen_replay_buffer_capacity=config.gen_replay_buffer_capacity,
            n_disc_updates_per_round=config.n_disc_updates_per_round,
            venv=venv, gen_algo=gen, reward_net=reward_net,
            disc_opt_kwargs={"lr": config.disc_lr},
            custom_logger=log, log_dir=tmp, init_tensorboard=False,
        )
        stats: list[dict[str, float]] = []
        orig_train_disc = trainer.train_disc

        def train_disc(**kw: Any) -> dict[str, float]:
            s = orig_train_disc(**kw)
            stats.append({k: float(v) for k, v in s.items()})
            return s

        trainer.train_disc = train_disc  # type: ignore[method-assign]
        if progress:
            trainer.train(config.total_timesteps)
        else:
            import tqdm

            with _quiet_tqdm(tqdm):
                trainer.train(config.total_timesteps)
        venv.close()
        r_hat = _reward_function(_state_reward_net(trainer.reward_test), task.state_dim)
    last = stats[-config.n_disc_updates_per_round:] if stats else []
    diag: dict[str, Any] = {
        "rounds": config.n_rounds,
        "gen_timesteps": int(gen.num_timesteps),
        "disc_steps": len(stats),
        "cpu_seconds": time.process_time() - t0,
        "n_demos": int(demos.obs.shape[0]),
        "generator": "PPO",
    }
    for key in ("disc_loss", "disc_acc", "disc_acc_expert", "disc_acc_gen"):
        if last and key in last[0]:
            diag[f"final_{key}"] = float(np.mean([s[key] for s in last]))
    return ContinuousObserverResult("airl", r_hat, diag)


@contextlib.contextmanager
def _quiet_tqdm(tqdm_mod: Any) -> Iterator[None]:
    """AdversarialTrainer.train wraps its rounds in ``tqdm.tqdm``; silence it for a fit."""
    orig = tqdm_mod.tqdm

    def quiet(*a: Any, **k: Any) -> Any:
        k["disable"] = True
        return orig(*a, **k)

    common = sys.modules["imitation.algorithms.adversarial.common"]
    common.tqdm.tqdm = quiet  # common imported ``tqdm`` the module
    try:
        yield
    finally:
        common.tqdm.tqdm = orig
