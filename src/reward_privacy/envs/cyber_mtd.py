"""Cyber Security (moving-target defence) from CyberBattleSim network configurations.

Data: ``reward_privacy/data/cyber_mtd_configs.csv`` (shipped with the package, loaded with
``importlib.resources``), a copy of the project's ``shared/data/cyber_mtd_configs.csv``: the 250
configurations (10 Active Directory networks ActiveDirectory-v0..v9 x 25 configuration seeds,
network-major) behind the paper's environment, parsed from the printed output of the authors'
notebook ``cybersim/get_network_configs.ipynb``; columns ad_network, config_seed,
attacker_cum_reward, no_action_flag, n_connections, attacker_won. The authors' array
``config_data.npy`` (10, 25, 1, 3) holds, per row, [attacker_cum_reward, no_action_flag,
n_connections].

``cyber_mtd(version)``: the authors' ``CyberBattle`` (``original_code.md`` section 1.4), exactly.
Everything runs under ``temporary_seed(0)`` (the caller never passed a seed):

1. the (10, 25, 1, 3) array is reshaped row-major to (25, 10, 3) (row k = flat configs 10k..10k+9),
   the 25 rows are shuffled, and the result reshaped to (10, 25, 3); version v takes slot v, so a
   version mixes the configurations of 2-4 networks;
2. S = 25 * 2 = 50 (state 2k: config k at the lower protection level, 2k+1 at the higher);
   A = 3 features * 2 = 6 (the code's count; only configs 0..2 can be targeted);
3. for every (s, a) in order: ``P[s, a, :] = 0.3 / 50``, ``P[s, a, a] = P[s, a, a ^ 1] = 0.35``, and
   the missing mass ``1 - sum(P[s, a, :])`` lands on ``randint(0, 50)`` (300 draws);
4. ``F`` = each feature column L2-normalised over the 25 configs, ``v_k = F[k] . (0.8, 0, 0.2)``,
   ``R[2k+1] = v_k``, ``R[2k] = v_k - U(0, 1) / 5`` (25 draws after the P draws);
5. start uniform, gamma 0.99, H 100 (discrete_eval's horizon; the class default was 20).
Version 10 (listed in the authors' seeds.txt) does not exist there (IndexError) and is refused here.

``cyber_mtd_paper(network)``: the paper's description (appendix "Cybersecurity"), with these choices:

- one AD network per MDP: its 25 configurations in config-seed order, no cross-network mixing;
- states (k, p) -> s = 2k + p, p in {0 lower, 1 higher protection}; S = 50;
- |A| = |S| = 50: action a switches to configuration ``a // 2`` with an unknown protection level,
  landing on (a // 2, 0) and (a // 2, 1) with probability 1/2 each, so ``P(., a, (n_l, .)) = 0`` for
  l != a // 2 as the paper states (actions 2j and 2j + 1 are therefore the same move; the optional
  ``noise`` spreads that mass uniformly over all states, 0 by default);
- value decreasing in the attacker's reward: ``v_k = -0.8 F[k, 0] + 0.2 F[k, 2]`` with the same
  per-column L2 normalisation (over the network's 25 configurations) and weights as the code with
  the attacker weight's sign flipped (the sign the authors' ``read_network_configs.ipynb`` used);
- ``R[2k+1] = v_k``, ``R[2k] = v_k - delta_k`` with ``delta_k ~ U(0, 1) / 5`` drawn from
  ``numpy.random.default_rng(network)``;
- start uniform, gamma 0.99, H 100.
"""

from __future__ import annotations

import csv
import importlib.resources
import io

import numpy as np

from ..mdp import TabularMDP
from ._common import check_int
from ._seeding import LegacyStream

__all__ = [
    "GAMMA",
    "HORIZON",
    "N_NETWORKS",
    "VERSIONS",
    "config_data",
    "cyber_mtd",
    "cyber_mtd_paper",
    "load_configs",
    "version_configs",
]

GAMMA = 0.99
HORIZON = 100
N_NETWORKS = 10
N_CONFIGS = 25
VERSIONS = range(0, N_NETWORKS)
NOISE = 0.3
WEIGHTS = (0.8, 0.0, 0.2)
PAPER_WEIGHTS = (-0.8, 0.0, 0.2)
DATA_FILE = "cyber_mtd_configs.csv"
_COLUMNS = ("ad_network", "config_seed", "attacker_cum_reward", "no_action_flag", "n_connections", "attacker_won")
FEATURES = ("attacker_cum_reward", "no_action_flag", "n_connections")


def load_configs() -> dict[str, np.ndarray]:
    """The 250 CSV rows as columns (arrays of length 250, network-major order)."""
    res = importlib.resources.files("reward_privacy") / "data" / DATA_FILE
    try:
        text = res.read_text(encoding="utf-8")
    except (FileNotFoundError, OSError) as exc:
        raise ValueError(
            f"cyber data: {DATA_FILE} not found in the reward_privacy package data ({exc}); "
            f"expected reward_privacy/data/{DATA_FILE} (copy of shared/data/{DATA_FILE})"
        ) from None
    rows = list(csv.DictReader(io.StringIO(text)))
    if not rows or tuple(rows[0].keys()) != _COLUMNS or len(rows) != N_NETWORKS * N_CONFIGS:
        got = tuple(rows[0].keys()) if rows else ()
        raise ValueError(
            f"cyber data: {DATA_FILE} has {len(rows)} rows and columns {got}; "
            f"expected {N_NETWORKS * N_CONFIGS} rows with columns {_COLUMNS}"
        )
    return {k: np.array([float(r[k]) for r in rows]) for k in _COLUMNS}


def config_data() -> np.ndarray:
    """The authors' ``config_data.npy`` layout: float (10, 25, 1, 3) of the three features."""
    cols = load_configs()
    order = np.lexsort((cols["config_seed"], cols["ad_network"]))
    X = np.stack([cols[k][order] for k in FEATURES], axis=1)
    return X.reshape(N_NETWORKS, N_CONFIGS, 1, len(FEATURES))


def _code_slots(rs: np.random.RandomState, X: np.ndarray) -> np.ndarray:
    """The reshape (25, 10, 3) -> shuffle -> (10, 25, 3) of the authors' code, drawing on ``rs``."""
    Y = X.reshape(N_CONFIGS, N_NETWORKS, X.shape[-1]).copy()
    rs.shuffle(Y)
    return Y[:N_CONFIGS].reshape(-1, N_CONFIGS, X.shape[-1])


def version_configs(version: int) -> tuple[np.ndarray, np.ndarray]:
    """(features (25, 3), network of each config (25,)) of a code version, via the seed-0 shuffle."""
    version = check_int("version", version, VERSIONS)
    X = config_data()
    net = np.broadcast_to(np.arange(N_NETWORKS, dtype=np.float64)[:, None, None, None], X.shape[:-1] + (1,))
    with LegacyStream().temporary_seed(0) as rs:
        slots = _code_slots(rs, np.concatenate([X, net], axis=-1))
    return slots[version, :, :3], slots[version, :, 3].astype(np.int64)


def _check_weights_noise(weights: object, noise: object) -> tuple[np.ndarray, float]:
    try:
        w = np.asarray(weights, dtype=np.float64)
    except (TypeError, ValueError):
        w = np.empty(0)
    if w.shape != (3,) or not np.all(np.isfinite(w)):
        raise ValueError(f"weights: {weights!r} is not allowed; expected 3 finite numbers for {FEATURES}")
    try:
        nz = float(noise)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        nz = float("nan")
    if not 0.0 <= nz <= 1.0:
        raise ValueError(f"noise: {noise!r} is outside the allowed range [0, 1]")
    return w, nz


def _column_normalised(F: np.ndarray) -> np.ndarray:
    """Each column over its L2 norm (the code's ``F / norm(F, axis=0)``); an all-zero column stays 0."""
    norm = np.linalg.norm(F, axis=0, keepdims=True)
    return np.divide(F, norm, out=np.zeros_like(F), where=norm > 0)


def cyber_mtd(version: int, *, noise: float = NOISE, weights: tuple[float, float, float] = WEIGHTS,
              horizon: int = HORIZON) -> TabularMDP:
    """The authors' Cyber Security MDP for ``version`` 0..9 (S = 50, A = 6).

    Returns a TabularMDP with P (50, 6, 50), state reward (50,), start uniform, gamma 0.99, H 100.
    """
    version = check_int("version", version, VERSIONS)
    w, noise = _check_weights_noise(weights, noise)
    X = config_data()
    stream = LegacyStream()
    with stream.temporary_seed(0) as rs:
        netw = _code_slots(rs, X)[version]  # (25, 3)
        S, A = netw.shape[0] * 2, netw.shape[1] * 2
        base = np.full((A, S), noise / S)  # the row of P[s, a, :] before the landing draw
        base[np.arange(A), np.arange(A)] = (1 - noise) / 2
        base[np.arange(A), np.arange(A) ^ 1] = (1 - noise) / 2
        residual = np.array([1 - np.sum(base[a]) for a in range(A)])  # the code's 1 - sum, per row
        land = rs.randint(0, S, size=S * A).reshape(S, A)  # drawn per (s, a), s-major
        P = np.broadcast_to(base, (S, A, S)).copy()
        s_idx, a_idx = np.meshgrid(np.arange(S), np.arange(A), indexing="ij")
        P[s_idx, a_idx, land] += residual[a_idx]
        F = _column_normalised(netw)
        # one dot product per row, as the code's loop: BLAS's matrix-vector product rounds differently on AVX2
        v = np.array([np.dot(F[i], w) for i in range(F.shape[0])])
        delta = rs.random_sample(S // 2) / 5
    R = np.repeat(v, 2)
    R[0::2] -= delta
    return TabularMDP(P=P, reward=R, gamma=GAMMA, horizon=horizon, start=np.full(S, 1.0 / S),
                      name=f"cyber_mtd-seed{version}")


def cyber_mtd_paper(network: int, *, noise: float = 0.0,
                    weights: tuple[float, float, float] = PAPER_WEIGHTS) -> TabularMDP:
    """The paper's Cyber Security MDP for AD ``network`` 0..9 (S = A = 50, see the module docstring)."""
    network = check_int("network", network, VERSIONS)
    w, noise = _check_weights_noise(weights, noise)
    netw = config_data()[network, :, 0, :]  # (25, 3), config-seed order
    S = A = 2 * N_CONFIGS
    target = np.arange(A) // 2  # action a -> configuration a // 2
    P = np.full((S, A, S), noise / S)
    P[:, np.arange(A), 2 * target] += (1 - noise) / 2
    P[:, np.arange(A), 2 * target + 1] += (1 - noise) / 2
    v = np.dot(_column_normalised(netw), w)
    delta = np.random.default_rng(network).random(N_CONFIGS) / 5
    R = np.repeat(v, 2)
    R[0::2] -= delta
    return TabularMDP(P=P, reward=R, gamma=GAMMA, horizon=HORIZON, start=np.full(S, 1.0 / S),
                      name=f"cyber_mtd_paper-seed{network}")
