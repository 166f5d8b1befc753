"""Exact tabular solvers: (soft) value iteration, policy evaluation, occupancy measures.

Pure functions over arrays; every one is vectorised over states and actions, and the finite-horizon
ones over a leading batch of rewards (``reward[..., s, a]``) so a grid of lambda values is one call.

Conventions (``original_code.md`` section 0.2, 0.3):

- Finite-horizon soft VI on ``beta * r``: ``Q[H-1] = beta r``, ``V[t](s) = logsumexp_a Q[t](s, a)``,
  ``Q[t] = beta r + gamma P V[t+1]``, ``pi[t](a|s) = exp(Q[t](s, a) - V[t](s))``. ``beta`` is the inverse
  temperature; the paper's "optimal" planner is ``beta = 250``.
- Occupancies are finite horizon, discounted and unnormalised:
  ``rho[s, a] = sum_{t<H} gamma^t d_t(s) pi_t(a|s)``, total mass ``sum_{t<H} gamma^t``.
- Returns are ``sum_{s,a} rho[s, a] r[s, a] = E[sum_{t<H} gamma^t r(s_t, a_t)]``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import weakref

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.special import logsumexp
from threadpoolctl import ThreadpoolController

from . import _csr_kernels as _csr
from .mdp import TabularMDP

__all__ = [
    "Occupancy",
    "SoftVI",
    "Solution",
    "as_reward_sa",
    "causal_entropy",
    "expected_return",
    "hard_vi",
    "occupancy",
    "occupancy_discounted",
    "policy_evaluation",
    "policy_evaluation_discounted",
    "evaluate_deterministic_discounted",
    "policy_iteration_discounted",
    "policy_from_occupancy",
    "solve",
    "soft_policy_iteration",
    "soft_vi",
    "soft_vi_discounted",
    "total_mass",
    "uniform_policy",
    "value_iteration_discounted",
    "optimal_return",
    "uniform_return",
    "baseline_return",
]


@dataclasses.dataclass(frozen=True)
class SoftVI:
    """Finite-horizon soft value iteration output (leading batch dims ``...`` if given).

    policy: ``pi[..., t, s, a]``, shape (..., H, S, A).
    V: ``V[..., t, s]`` in units of ``beta * r`` (log-partition), shape (..., H, S).
    Q: ``Q[..., t, s, a]`` (same units), shape (..., H, S, A), or None unless asked for.
    """

    policy: np.ndarray
    V: np.ndarray
    Q: np.ndarray | None = None


@dataclasses.dataclass(frozen=True)
class Occupancy:
    """Occupancy measures of a policy.

    state: ``rho_s[..., s]``, shape (..., S); state_action: ``rho_sa[..., s, a]``, shape (..., S, A).
    Finite horizon: ``sum_{t<H} gamma^t d_t``; infinite: ``sum_t gamma^t d_t`` (mass 1/(1-gamma)).
    """

    state: np.ndarray
    state_action: np.ndarray


@dataclasses.dataclass(frozen=True)
class Solution:
    """A planned policy with its occupancy and true return (the ``solve`` CLI's content)."""

    policy: np.ndarray
    state_occupancy: np.ndarray
    state_action_occupancy: np.ndarray
    expected_return: float


# ------------------------------------------------------------------------- helpers
def as_reward_sa(mdp: TabularMDP, reward: np.ndarray | None = None) -> np.ndarray:
    """Broadcast a reward (..., S) or (..., S, A) to (..., S, A); None gives the MDP's reward."""
    S, A = mdp.n_states, mdp.n_actions
    r = mdp.reward if reward is None else np.asarray(reward, dtype=np.float64)
    # An (S, A) suffix wins: batch state rewards (B, S) with B == S and A == S must be broadcast first.
    if r.ndim >= 2 and r.shape[-2:] == (S, A):
        return r
    if r.ndim >= 1 and r.shape[-1] == S:
        return np.broadcast_to(r[..., :, None], (*r.shape, A))
    raise ValueError(f"reward: shape {r.shape} is not allowed; expected (..., {S}) or (..., {S}, {A})")


def _finite_horizon(mdp: TabularMDP) -> int:
    if mdp.horizon is None:
        raise ValueError(
            f"horizon: None for MDP {mdp.name!r}; this solver is finite-horizon "
            "(use the *_discounted solvers for infinite horizon)"
        )
    return int(mdp.horizon)


def _P_flat(mdp: TabularMDP) -> np.ndarray | sp.csr_matrix:
    """P as (S*A, S): ``P_flat[s*A + a, s2] = P[s, a, s2]`` (the stored CSR of a sparse MDP)."""
    if mdp.is_sparse:
        return mdp.P_csr
    return mdp.P.reshape(mdp.n_states * mdp.n_actions, mdp.n_states)


_BLAS: ThreadpoolController | None = None


def _one_blas_thread():
    """A context limiting BLAS to one thread (the products are small: threads only contend).

    The controller is made once: ``threadpool_limits`` rescans the loaded libraries on every call
    (~0.2 ms, more than a small MDP's whole solve)."""
    global _BLAS
    if _BLAS is None:
        _BLAS = ThreadpoolController()
    return _BLAS.limit(limits=1)


_COMPILED = True  # the CSR soft VI / occupancy loops compiled (False: the numpy/scipy loops)
SPARSE_DENSITY = 0.25  # P with fewer non-zeros than this fraction is applied as a CSR matrix
_OPS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


@dataclasses.dataclass(frozen=True)
class _TransitionOps:
    """``backup(V[..., s2]) -> (P V)[..., s*A + a]`` and ``push(X[..., s*A + a]) -> (X P)[..., s2]``,
    dense or CSR (grids: 3-4 non-zeros per row), for any leading batch dims."""

    P_flat: np.ndarray | sp.csr_matrix  # (S*A, S)
    PT: np.ndarray | sp.csr_matrix  # (S, S*A)
    sparse: bool

    def backup(self, V: np.ndarray) -> np.ndarray:
        if not self.sparse:
            return V @ self.PT
        flat = V.reshape(-1, V.shape[-1])
        return np.asarray(self.P_flat @ flat.T).T.reshape(*V.shape[:-1], -1)

    def push(self, X: np.ndarray) -> np.ndarray:
        if not self.sparse:
            return X @ self.P_flat
        flat = X.reshape(-1, X.shape[-1])
        return np.asarray(self.PT @ flat.T).T.reshape(*X.shape[:-1], -1)


def transition_ops(mdp: TabularMDP) -> _TransitionOps:
    """The (cached) transition operators of ``mdp``: CSR for a sparse MDP (its stored matrix and its
    transpose) or for a dense P with few non-zeros; dense BLAS products otherwise."""
    ops = _OPS.get(mdp)
    if ops is None:
        Pf = _P_flat(mdp)
        if mdp.is_sparse:
            PT = Pf.T.tocsr()  # (S, S*A), column indices sorted as csr_matrix(dense.T) has them
            PT.sort_indices()
            ops = _TransitionOps(Pf, PT, True)
        elif np.count_nonzero(Pf) < SPARSE_DENSITY * Pf.size:
            ops = _TransitionOps(sp.csr_matrix(Pf), sp.csr_matrix(Pf.T), True)
        else:
            ops = _TransitionOps(Pf, np.ascontiguousarray(Pf.T), False)
        _OPS[mdp] = ops
    return ops


def total_mass(gamma: float, horizon: int | None) -> float:
    """``sum_{t<H} gamma^t`` (1/(1-gamma) for infinite H): the total mass of an occupancy."""
    if horizon is None:
        return 1.0 / (1.0 - gamma)
    return float(horizon) if gamma == 1.0 else (1.0 - gamma**horizon) / (1.0 - gamma)


def uniform_policy(mdp: TabularMDP) -> np.ndarray:
    """The uniform stationary policy, shape (S, A)."""
    return np.full((mdp.n_states, mdp.n_actions), 1.0 / mdp.n_actions)


# --------------------------------------------------------------- finite horizon
def soft_vi(
    mdp: TabularMDP,
    reward: np.ndarray | None = None,
    *,
    inverse_temperature: float = 1.0,
    return_q: bool = False,
) -> SoftVI:
    """Finite-horizon soft value iteration on ``inverse_temperature * reward``.

    ``reward`` may carry leading batch dims, (..., S) or (..., S, A); the output then has them too.
    Numerically stable (log-sum-exp with the max subtracted) for large inverse temperatures.
    """
    H = _finite_horizon(mdp)
    S, A = mdp.n_states, mdp.n_actions
    r = float(inverse_temperature) * as_reward_sa(mdp, reward)  # (..., S, A)
    batch = r.shape[:-2]
    ops = transition_ops(mdp)  # ops.backup(V)[..., s*A + a] = sum_s2 P[s, a, s2] V[..., s2]
    pi = np.empty((*batch, H, S, A))
    V = np.empty((*batch, H, S))
    Q_all = np.empty((*batch, H, S, A)) if return_q else None
    if _COMPILED and A <= _csr.MAX_SEQUENTIAL_A and pi.size:
        _soft_vi_compiled(ops, r, float(mdp.gamma), pi, V, Q_all)
        return SoftVI(policy=pi, V=V, Q=Q_all)
    v_next = None
    with _one_blas_thread():
        for t in range(H - 1, -1, -1):
            q = r if v_next is None else r + mdp.gamma * ops.backup(v_next).reshape(*batch, S, A)
            m = q.max(axis=-1, keepdims=True)
            z = np.exp(q - m)
            zs = z.sum(axis=-1, keepdims=True)
            v = m[..., 0] + np.log(zs[..., 0])
            pi[..., t, :, :] = z / zs
            V[..., t, :] = v
            if Q_all is not None:
                Q_all[..., t, :, :] = q
            v_next = v
    return SoftVI(policy=pi, V=V, Q=Q_all)


def _soft_vi_compiled(ops: _TransitionOps, r: np.ndarray, gamma: float, pi: np.ndarray, V: np.ndarray,
                      Q_all: np.ndarray | None) -> None:
    """:func:`soft_vi`'s loop with compiled steps (:mod:`._csr_kernels`), filling ``pi`` (..., H, S, A),
    ``V`` (..., H, S) and ``Q_all`` if given; the same bits as the numpy loop. On a CSR P the backup is
    compiled too (scipy's summation order); on a dense P it stays numpy's BLAS product ``v @ PT`` on
    the numpy loop's contiguous shape (..., S). ``exp`` and ``log`` stay numpy's on both."""
    *batch, H, S, A = pi.shape
    nb = int(np.prod(batch, dtype=np.int64))
    r2 = np.ascontiguousarray(np.broadcast_to(r, (*batch, S, A)).reshape(nb, S * A))
    pi_f, V_f = pi.reshape(nb, H, S * A), V.reshape(nb, H, S)
    Q_f = None if Q_all is None else Q_all.reshape(nb, H, S * A)
    q, x = np.empty((nb, S * A)), np.empty((nb, S * A))
    m, zs = np.empty((nb, S)), np.empty((nb, S))
    v = np.empty((*batch, S))  # the step's values V[t]; the next backup's operand
    v_f = v.reshape(nb, S)
    nxt = np.empty((nb, 0))  # CSR: V[t+1] (empty at the last step); dense: P V[t+1]
    P = ops.P_flat
    with contextlib.nullcontext() if ops.sparse else _one_blas_thread():
        for t in range(H - 1, -1, -1):
            if ops.sparse:
                _csr.backup_max(P.indptr, P.indices, P.data, nxt, r2, gamma, A, q, m, x)
            else:
                _csr.add_max(nxt, r2, gamma, A, q, m, x)
            z = np.exp(x)
            _csr.normalise(z, A, zs, pi_f[:, t, :])
            np.add(m, np.log(zs), out=v_f)
            V_f[:, t, :] = v_f
            if Q_f is not None:
                Q_f[:, t, :] = q
            if t:
                nxt = v_f if ops.sparse else (v @ ops.PT).reshape(nb, S * A)


def hard_vi(mdp: TabularMDP, reward: np.ndarray | None = None) -> SoftVI:
    """Finite-horizon (hard) value iteration: a deterministic time-varying policy, ties to the lowest action.

    ``V`` and ``Q`` are in reward units (not scaled).
    """
    H = _finite_horizon(mdp)
    S, A = mdp.n_states, mdp.n_actions
    r = as_reward_sa(mdp, reward)
    batch = r.shape[:-2]
    ops = transition_ops(mdp)
    pi = np.zeros((*batch, H, S, A))
    V = np.empty((*batch, H, S))
    Q_all = np.empty((*batch, H, S, A))
    v_next = None
    for t in range(H - 1, -1, -1):
        q = r if v_next is None else r + mdp.gamma * ops.backup(v_next).reshape(*batch, S, A)
        a = q.argmax(axis=-1)
        np.put_along_axis(pi[..., t, :, :], a[..., None], 1.0, axis=-1)
        V[..., t, :] = np.take_along_axis(q, a[..., None], axis=-1)[..., 0]
        Q_all[..., t, :, :] = q
        v_next = V[..., t, :]
    return SoftVI(policy=pi, V=V, Q=Q_all)


def _policy_at(policy: np.ndarray, t: int, stationary: bool) -> np.ndarray:
    return policy if stationary else policy[..., t, :, :]


def occupancy(
    mdp: TabularMDP, policy: np.ndarray, *, start: np.ndarray | None = None, stationary: bool | None = None
) -> Occupancy:
    """Finite-horizon discounted unnormalised occupancy of a policy.

    ``policy`` is time-varying ``pi[..., t, s, a]`` (..., H, S, A) or stationary ``pi[..., s, a]``
    (..., S, A); ``stationary`` disambiguates when H == S. Returns ``rho_s`` (..., S) and ``rho_sa``.
    """
    H = _finite_horizon(mdp)
    S, A = mdp.n_states, mdp.n_actions
    pi = np.asarray(policy, dtype=np.float64)
    if stationary is None:
        stationary = not (pi.ndim >= 3 and pi.shape[-3] == H and pi.shape[-2:] == (S, A))
    if pi.shape[-2:] != (S, A):
        raise ValueError(f"policy: shape {pi.shape} is not allowed; expected (..., [H,] {S}, {A})")
    batch = pi.shape[:-2] if stationary else pi.shape[:-3]
    d = np.broadcast_to(mdp.start if start is None else np.asarray(start, float), (*batch, S)).copy()
    ops = transition_ops(mdp)  # ops.push(X)[..., s2] = sum_{s,a} X[..., s*A + a] P[s, a, s2]
    rho_sa = np.zeros((*batch, S, A))
    if _COMPILED and ops.sparse and rho_sa.size:  # compiled, the same bits (._csr_kernels)
        nb = rho_sa.size // (S * A)
        T = 1 if stationary else H
        pi_f = np.ascontiguousarray(pi).reshape(nb, T, S * A)
        rho_f = rho_sa.reshape(nb, S * A)
        _csr.occupancy_csr(ops.PT.indptr, ops.PT.indices, ops.PT.data, pi_f, bool(stationary),
                           d.reshape(nb, S), float(mdp.gamma), H, rho_f)
        return Occupancy(state=rho_sa.sum(axis=-1), state_action=rho_sa)
    g = 1.0
    with _one_blas_thread():
        for t in range(H):
            sa = d[..., :, None] * _policy_at(pi, t, stationary)
            rho_sa += g * sa
            if t + 1 < H:
                d = ops.push(sa.reshape(*batch, S * A))
            g *= mdp.gamma
    return Occupancy(state=rho_sa.sum(axis=-1), state_action=rho_sa)


def expected_return(rho_sa: np.ndarray, reward_sa: np.ndarray) -> np.ndarray:
    """``sum_{s,a} rho[..., s, a] r[..., s, a]`` (a float for unbatched input)."""
    out = np.einsum("...sa,...sa->...", rho_sa, np.broadcast_to(reward_sa, np.broadcast_shapes(
        np.shape(rho_sa), np.shape(reward_sa))))
    return float(out) if np.ndim(out) == 0 else out


def policy_evaluation(
    mdp: TabularMDP, policy: np.ndarray, reward: np.ndarray | None = None, *, stationary: bool | None = None
) -> np.ndarray:
    """Backward evaluation ``V[..., t, s]`` (reward units) of a policy over the finite horizon.

    ``V[t] = sum_a pi_t (r + gamma P V[t+1])``; the return is ``start . V[0]``. Independent of
    :func:`occupancy`, so the two give a cross-check of :func:`expected_return`.
    """
    H = _finite_horizon(mdp)
    S, A = mdp.n_states, mdp.n_actions
    pi = np.asarray(policy, dtype=np.float64)
    if stationary is None:
        stationary = not (pi.ndim >= 3 and pi.shape[-3] == H and pi.shape[-2:] == (S, A))
    r = as_reward_sa(mdp, reward)
    batch = np.broadcast_shapes(pi.shape[:-2] if stationary else pi.shape[:-3], r.shape[:-2])
    ops = transition_ops(mdp)
    V = np.empty((*batch, H, S))
    v_next = None
    for t in range(H - 1, -1, -1):
        q = r if v_next is None else r + mdp.gamma * ops.backup(v_next).reshape(*batch, S, A)
        V[..., t, :] = (_policy_at(pi, t, stationary) * q).sum(axis=-1)
        v_next = V[..., t, :]
    return V


def policy_from_occupancy(rho_sa: np.ndarray) -> np.ndarray:
    """Stationary ``pi[s, a] = rho[s, a] / sum_a rho[s, a]``; states with zero mass get action 0.

    Works on leading batch dims. This is the authors' ``get_pi``.
    """
    rho = np.asarray(rho_sa, dtype=np.float64)
    tot = rho.sum(axis=-1, keepdims=True)
    out = np.divide(rho, tot, out=np.zeros_like(rho), where=tot > 0)
    empty = tot[..., 0] <= 0
    if empty.any():
        out[empty] = 0.0
        out[..., 0][empty] = 1.0
    return out


def causal_entropy(rho_sa: np.ndarray) -> np.ndarray:
    """Discounted causal entropy of an (unnormalised) occupancy: ``-sum rho log(rho / sum_a rho)``.

    The authors' ``get_Hw`` (with 1e-12 added to rho, not in place here).
    """
    rho = np.asarray(rho_sa, dtype=np.float64) + 1e-12
    out = -(rho * np.log(rho / rho.sum(axis=-1, keepdims=True))).sum(axis=(-2, -1))
    return float(out) if np.ndim(out) == 0 else out


def solve(
    mdp: TabularMDP, reward: np.ndarray | None = None, *, inverse_temperature: float = 250.0
) -> Solution:
    """The paper's "optimal" planner: finite-horizon soft VI at ``inverse_temperature``, its occupancy
    and its true return under ``mdp.reward``."""
    pi = soft_vi(mdp, reward, inverse_temperature=inverse_temperature).policy
    occ = occupancy(mdp, pi, stationary=False)
    E = expected_return(occ.state_action, mdp.reward_sa)
    return Solution(pi, occ.state, occ.state_action, E)


# ------------------------------------------------------------ infinite horizon
def _check_discount(mdp: TabularMDP) -> float:
    if mdp.gamma >= 1.0:
        raise ValueError(f"gamma: {mdp.gamma!r}; discounted infinite-horizon solvers need gamma < 1")
    return mdp.gamma


def value_iteration_discounted(
    mdp: TabularMDP, reward: np.ndarray | None = None, *, tol: float = 1e-10, max_iter: int = 100_000
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hard discounted VI. Returns ``(V[s], Q[s, a], pi[s, a])`` with a greedy one-hot ``pi``."""
    g = _check_discount(mdp)
    r = as_reward_sa(mdp, reward)
    Pf = _P_flat(mdp)
    S, A = mdp.n_states, mdp.n_actions
    V = np.zeros(S)
    for _ in range(max_iter):
        Q = r + g * (Pf @ V).reshape(S, A)
        V_new = Q.max(axis=1)
        if np.max(np.abs(V_new - V)) < tol * (1 - g):
            V = V_new
            break
        V = V_new
    Q = r + g * (Pf @ V).reshape(S, A)
    pi = np.zeros((S, A))
    pi[np.arange(S), Q.argmax(axis=1)] = 1.0
    return V, Q, pi


def soft_vi_discounted(
    mdp: TabularMDP,
    reward: np.ndarray | None = None,
    *,
    inverse_temperature: float = 1.0,
    tol: float = 1e-10,
    max_iter: int = 100_000,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discounted soft VI on ``beta r`` to its fixed point ``V = logsumexp_a(beta r + gamma P V)``.

    Returns ``(V[s], Q[s, a], pi[s, a])`` with V, Q in units of ``beta r``.
    """
    g = _check_discount(mdp)
    r = float(inverse_temperature) * as_reward_sa(mdp, reward)
    Pf = _P_flat(mdp)
    S, A = mdp.n_states, mdp.n_actions
    V = np.zeros(S)
    for _ in range(max_iter):
        Q = r + g * (Pf @ V).reshape(S, A)
        V_new = logsumexp(Q, axis=1)
        if np.max(np.abs(V_new - V)) < tol * (1 - g):
            V = V_new
            break
        V = V_new
    Q = r + g * (Pf @ V).reshape(S, A)
    V = logsumexp(Q, axis=1)
    return V, Q, np.exp(Q - V[:, None])


def _P_pi(mdp: TabularMDP, pi: np.ndarray) -> np.ndarray | sp.csr_matrix:
    """``P_pi[s, s2] = sum_a pi[s, a] P[s, a, s2]`` (S, S): dense, or CSR for a sparse MDP."""
    if mdp.is_sparse:
        S, A = mdp.n_states, mdp.n_actions
        # row s of P_pi sums rows s*A .. s*A + A - 1 of P_flat weighted by pi[s, :]
        sel = sp.csr_matrix((np.asarray(pi, dtype=np.float64).reshape(-1), np.arange(S * A),
                             np.arange(0, S * A + 1, A)), shape=(S, S * A))
        return (sel @ mdp.P_csr).tocsr()
    return np.einsum("sa,sat->st", pi, mdp.P)


def _solve_I_minus(mdp: TabularMDP, M: np.ndarray | sp.csr_matrix, g: float, b: np.ndarray) -> np.ndarray:
    """``x = (I - g M)^{-1} b`` for an (S, S) M: a dense solve, or a sparse LU for a sparse MDP."""
    if sp.issparse(M):
        return np.asarray(spla.spsolve((sp.identity(mdp.n_states, format="csc") - g * M).tocsc(), b))
    return np.linalg.solve(np.eye(mdp.n_states) - g * M, b)


def soft_policy_iteration(
    mdp: TabularMDP,
    reward: np.ndarray | None = None,
    *,
    inverse_temperature: float = 1.0,
    tol: float = 1e-12,
    max_iter: int = 200,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Soft policy iteration: exact soft evaluation by a linear solve, then Boltzmann improvement.

    Reaches the same fixed point as :func:`soft_vi_discounted` in a few solves.
    Returns ``(V[s], Q[s, a], pi[s, a])`` in units of ``beta r``.
    """
    g = _check_discount(mdp)
    r = float(inverse_temperature) * as_reward_sa(mdp, reward)
    S, A = mdp.n_states, mdp.n_actions
    Pf = _P_flat(mdp)
    pi = uniform_policy(mdp)
    eye = None if mdp.is_sparse else np.eye(S)
    V = np.zeros(S)
    for _ in range(max_iter):
        ent = -(pi * np.log(np.where(pi > 0, pi, 1.0))).sum(axis=1)
        if eye is None:
            V_new = _solve_I_minus(mdp, _P_pi(mdp, pi), g, (pi * r).sum(axis=1) + ent)
        else:
            V_new = np.linalg.solve(eye - g * _P_pi(mdp, pi), (pi * r).sum(axis=1) + ent)
        Q = r + g * (Pf @ V_new).reshape(S, A)
        pi = np.exp(Q - logsumexp(Q, axis=1, keepdims=True))
        done = np.max(np.abs(V_new - V)) < tol
        V = V_new
        if done:
            break
    Q = r + g * (Pf @ V).reshape(S, A)
    V = logsumexp(Q, axis=1)
    return V, Q, np.exp(Q - V[:, None])


def occupancy_discounted(mdp: TabularMDP, policy: np.ndarray, *, start: np.ndarray | None = None) -> Occupancy:
    """Infinite-horizon discounted occupancy of a stationary policy (mass 1/(1-gamma)).

    Solves ``d = mu + gamma P_pi^T d``; ``rho[s, a] = d[s] pi[s, a]``.
    """
    g = _check_discount(mdp)
    pi = np.asarray(policy, dtype=np.float64)
    mu = mdp.start if start is None else np.asarray(start, dtype=np.float64)
    d = _solve_I_minus(mdp, _P_pi(mdp, pi).T, g, mu)
    return Occupancy(state=d, state_action=d[:, None] * pi)


def policy_evaluation_discounted(
    mdp: TabularMDP, policy: np.ndarray, reward: np.ndarray | None = None
) -> np.ndarray:
    """``V^pi[s] = (I - gamma P_pi)^{-1} r_pi`` for a stationary policy (reward units)."""
    g = _check_discount(mdp)
    pi = np.asarray(policy, dtype=np.float64)
    r = as_reward_sa(mdp, reward)
    return _solve_I_minus(mdp, _P_pi(mdp, pi), g, (pi * r).sum(axis=1))


def _greedy_P(mdp: TabularMDP, actions: np.ndarray):
    """``P_pi[s, s2] = P[s, actions[s], s2]`` of one deterministic policy (S,): CSR where P is sparse."""
    S, A = mdp.n_states, mdp.n_actions
    ops = transition_ops(mdp)
    rows = np.arange(S) * A + actions
    return ops.P_flat[rows] if ops.sparse else ops.P_flat[rows, :]


def _solve_deterministic(mdp: TabularMDP, acts: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``X[b, s, k]`` solving ``(I - gamma P_pi_b) X[b] = rhs[b]`` for policies ``acts[b, s]`` (b, S),
    ``rhs`` (b, S, k): a sparse LU per policy where P is sparse, one batched dense solve otherwise."""
    from scipy.sparse.linalg import splu

    g, S = mdp.gamma, mdp.n_states
    if acts.shape[0] == 0:
        return np.zeros(rhs.shape)
    if transition_ops(mdp).sparse:
        eye = sp.identity(S, format="csc")
        return np.stack([splu((eye - g * _greedy_P(mdp, a)).tocsc()).solve(rhs[i]) for i, a in enumerate(acts)])
    M = np.eye(S) - g * mdp.P[np.arange(S)[None, :], acts]  # (b, S, S): P[s, acts[b, s], s2]
    return np.linalg.solve(M, rhs)


def evaluate_deterministic_discounted(mdp: TabularMDP, actions: np.ndarray, rewards: np.ndarray) -> np.ndarray:
    """``V[b, k, s]``: the exact discounted values of deterministic stationary policies ``actions[b, s]``
    (b, S) under the rewards ``rewards[k, s, a]`` (k, S, A), by one linear solve per policy.

    ``(I - gamma P_pi) V = r_pi`` with ``P_pi[s, s2] = P[s, a_s, s2]`` and ``r_pi[s] = r[s, a_s]``: a sparse
    LU where the MDP's transitions are sparse, a batched dense solve otherwise (reward units).
    """
    _check_discount(mdp)
    S = mdp.n_states
    acts = np.asarray(actions, dtype=np.int64)
    r = np.asarray(rewards, dtype=np.float64)
    if acts.ndim != 2 or acts.shape[1] != S or (acts.size and (acts.min() < 0 or acts.max() >= mdp.n_actions)):
        raise ValueError(f"actions: shape {acts.shape} is not allowed; expected (b, {S}) in [0, {mdp.n_actions})")
    if r.ndim != 3 or r.shape[1:] != (S, mdp.n_actions):
        raise ValueError(f"rewards: shape {r.shape} is not allowed; expected (k, {S}, {mdp.n_actions})")
    rhs = np.transpose(r[:, np.arange(S)[None, :], acts], (1, 2, 0))  # (b, S, k): r[k, s, actions[b, s]]
    return np.transpose(_solve_deterministic(mdp, acts, rhs), (0, 2, 1))


def policy_iteration_discounted(
    mdp: TabularMDP, reward: np.ndarray, *, rtol: float = 1e-12, max_iter: int = 10_000
) -> tuple[np.ndarray, np.ndarray, int]:
    """Exact (Howard) policy iteration on rewards ``reward[b, s, a]`` (b, S, A), batched over b.

    Starts from the greedy policy of the immediate reward; each sweep evaluates every policy exactly
    (:func:`evaluate_deterministic_discounted`) and switches a state to the lowest maximising action of
    ``Q = r + gamma P V`` only where it beats the current action by more than ``rtol`` times the scale
    of Q (round-off cannot cycle). Stops when no state switches: the policy is optimal up to that
    tolerance. Returns ``(V[b, s], actions[b, s], sweeps)``; deterministic.
    """
    g = _check_discount(mdp)
    S, A = mdp.n_states, mdp.n_actions
    r = np.asarray(reward, dtype=np.float64)
    if r.ndim != 3 or r.shape[1:] != (S, A):
        raise ValueError(f"reward: shape {r.shape} is not allowed; expected (b, {S}, {A})")
    b = r.shape[0]
    ops = transition_ops(mdp)
    acts = r.argmax(axis=-1)  # (b, S)
    for sweep in range(1, int(max_iter) + 1):
        r_pi = np.take_along_axis(r, acts[..., None], axis=-1)  # (b, S, 1): r[b, s, acts[b, s]]
        V = _solve_deterministic(mdp, acts, r_pi)[..., 0]
        Q = r + g * ops.backup(V).reshape(b, S, A)  # (b, S, A)
        best = Q.argmax(axis=-1)
        q_best = np.take_along_axis(Q, best[..., None], axis=-1)[..., 0]
        q_now = np.take_along_axis(Q, acts[..., None], axis=-1)[..., 0]
        tol = rtol * np.maximum(1.0, np.abs(Q).max(axis=(1, 2)))[:, None]
        switch = q_best > q_now + tol
        if not switch.any():
            return V, acts, sweep
        acts = np.where(switch, best, acts)
    raise RuntimeError(f"max_iter: {max_iter} policy-iteration sweeps did not converge on MDP {mdp.name!r}")


# -------------------------------------------------------- reference returns
def optimal_return(mdp: TabularMDP, *, inverse_temperature: float = 250.0) -> float:
    """E*: the true return of the inverse-temperature soft-optimal policy (the paper's "optimal")."""
    return solve(mdp, inverse_temperature=inverse_temperature).expected_return


def uniform_return(mdp: TabularMDP) -> float:
    """The uniform policy's true return."""
    occ = occupancy(mdp, uniform_policy(mdp), stationary=True)
    return expected_return(occ.state_action, mdp.reward_sa)


def baseline_return(mdp: TabularMDP) -> float:
    """E_hat: the uniform policy's return, or 0 where ``mdp.baseline == "zero"`` (Frozen Lake)."""
    return 0.0 if mdp.baseline == "zero" else uniform_return(mdp)
