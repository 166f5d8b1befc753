"""Exact Max Misinformation by Lagrangian duality: ``max_pi E_pi[r-]  s.t.  E_pi[R] >= E_min``.

The problem is an LP over (finite-horizon, discounted) occupancies with one extra constraint, so by
strong duality its optimum is ``min_{lam >= 0} D(lam)``, ``D(lam) = V(lam) - lam E_min`` with
``V(lam) = max_pi E_pi[r- + lam R]`` (hard-max dynamic programming). ``D`` is convex and piecewise
linear; at its minimiser lambda* two deterministic policies that are optimal for ``r- + lam* R``
bracket the constraint (``E_lo < E_min <= E_hi``) and their mixture (a coin flip at the start, weight
``w`` on the low one) meets it with equality: that mixture is an optimum.

The search is the breakpoint (Dinkelbach-type) method: from a bracket (lo, hi) the two policies' lines
``O + lam E`` cross at ``lam_x = (O_lo - O_hi) / (E_hi - E_lo)``; one DP there either confirms that
``V(lam_x)`` is the crossing value (lam_x = lambda*, done) or yields a new policy that replaces one end.
It ends after at most as many steps as ``D`` has breakpoints, in practice 2-15 DPs per point, all
points of a grid batched in each DP. ``bound = D(lam_hi)`` is an upper bound and ``objective`` (the
mixture's) a lower bound; their difference certifies the answer (``certificate``).

Every DP evaluates, besides the value, the policy's return ``E`` and objective ``O`` separately (two
policy-evaluation recursions beside the max), so no occupancy is formed until the caller asks for one.

Infinite horizon (``mdp.horizon is None``, gamma < 1): the same search over deterministic *stationary*
policies, each ``V(lam)`` by exact policy iteration (``solvers.policy_iteration_discounted``, a linear
solve per evaluation); the two bracketing policies' actions are kept in the result, and their mixture is
the occupancy mixture ``w rho_low + (1 - w) rho_high``, realised by the stationary policy
``rho_sa / rho_s`` (:func:`stationary_policy`).
"""

from __future__ import annotations

import dataclasses
import weakref

import numpy as np

from .. import solvers
from ..mdp import TabularMDP
from ._exact_kernel import dp_csr, dp_union4

MAX_STEPS = 200
REL_TOL = 1e-11


@dataclasses.dataclass(frozen=True)
class ExactMM:
    """The exact MM optimum at each E_min of a grid (all arrays (B,)).

    objective: ``E[r-]`` of the optimal mixture (a feasible point: a lower bound); bound: ``D(lam_hi)``
    (an upper bound); lam: lambda* (0 where the constraint is slack); weight: the mixture's weight on the
    low policy; e_low, e_high / obj_low, obj_high: return and ``E[r-]`` of the two deterministic
    policies; lam_low, lam_high: the multipliers they are optimal for; slack: ``E - E_min`` of the
    mixture (> 0 only where lambda* = 0); steps: DPs used; converged: the breakpoint test passed;
    actions_low, actions_high: ``a[b, s]`` (B, S) of the two stationary policies (infinite horizon only,
    None for a finite horizon, whose policies :func:`policies` recomputes from lam_low / lam_high).
    """

    e_min: np.ndarray
    objective: np.ndarray
    bound: np.ndarray
    lam: np.ndarray
    weight: np.ndarray
    e_low: np.ndarray
    e_high: np.ndarray
    obj_low: np.ndarray
    obj_high: np.ndarray
    lam_low: np.ndarray
    lam_high: np.ndarray
    slack: np.ndarray
    steps: np.ndarray
    converged: np.ndarray
    actions_low: np.ndarray | None = None
    actions_high: np.ndarray | None = None

    @property
    def certificate(self) -> np.ndarray:
        """``bound - objective`` (>= 0 up to round-off): how far from proven optimal each point is."""
        return self.bound - self.objective


def _dp(mdp: TabularMDP, R: np.ndarray, rm: np.ndarray, lams: np.ndarray, *, keep_actions: bool = False):
    """Hard-max finite-horizon DP on ``lam_b R + r-`` for each lam_b (b,).

    Returns ``(V (b,), E (b,), O (b,), actions (b, H, S) or None)``: ``V = mu . V_0``, ``E`` / ``O`` the
    chosen policy's return / objective (``V = O + lam E`` up to round-off). Ties go to the lowest action.
    """
    H = solvers._finite_horizon(mdp)
    S, A = mdp.n_states, mdp.n_actions
    if mdp.is_sparse:  # the compiled fused DP on the CSR (bit-identical to the numpy path below)
        return _dp_sparse(mdp, R, rm, lams, H, keep_actions)
    ops = solvers.transition_ops(mdp)
    lam = np.asarray(lams, dtype=np.float64)[:, None, None]  # (b, 1, 1)
    b = lam.shape[0]
    acts = np.empty((b, H, S), dtype=np.int16) if keep_actions else None
    b_idx, s_idx = np.arange(b)[:, None], np.arange(S)[None, :]  # gather q[b, s, a[b, s]]
    vR = vO = None
    with solvers._one_blas_thread():
        for t in range(H - 1, -1, -1):
            if vR is None:
                qR = np.broadcast_to(R, (b, S, A))
                qO = np.broadcast_to(rm, (b, S, A))
            else:
                back = ops.backup(np.concatenate([vR, vO], axis=0)).reshape(2 * b, S, A)
                qR = R + mdp.gamma * back[:b]
                qO = rm + mdp.gamma * back[b:]
            a = np.argmax(lam * qR + qO, axis=-1)  # (b, S)
            vR = qR[b_idx, s_idx, a]
            vO = qO[b_idx, s_idx, a]
            if acts is not None:
                acts[:, t, :] = a
    E = vR @ mdp.start
    O = vO @ mdp.start
    return O + lam[:, 0, 0] * E, E, O, acts


_UNION: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def union_successors(P_csr, n_actions: int, k_max: int = 4) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The state-union form of a CSR P (S*A, S): ``(succ (S, k_max) int64, pid (S, A) int64,
    table (n, k_max))`` with ``succ[s]`` the sorted union over actions of the successors of s (padded
    with the sink index S), ``table[pid[s, a], k] = P[s, a, succ[s, k]]`` (a table of the distinct
    rows); None when some state has more than ``k_max`` successors."""
    n_rows, S = P_csr.shape
    A = int(n_actions)
    counts = np.diff(P_csr.indptr)
    state = np.repeat(np.arange(n_rows) // A, counts)  # the state of each stored entry
    key = state.astype(np.int64) * S + P_csr.indices  # (state, successor) pairs, sorted by state
    ukey, pos_in_u = np.unique(key, return_inverse=True)
    u_state = ukey // S
    first = np.searchsorted(u_state, np.arange(S))  # index of each state's first union entry
    n_u = np.diff(np.append(first, ukey.size))
    if n_u.max(initial=0) > k_max:
        return None
    slot_u = np.arange(ukey.size) - first[u_state]  # the slot of each union entry in its state's row
    succ = np.full((S, k_max), S, dtype=np.int64)
    succ[u_state, slot_u] = ukey % S
    prob = np.zeros((n_rows, k_max))
    prob[np.repeat(np.arange(n_rows), counts), slot_u[pos_in_u]] = P_csr.data
    table, pid = np.unique(prob, axis=0, return_inverse=True)
    return succ, pid.reshape(S, A).astype(np.int64), np.ascontiguousarray(table)


def _union4(mdp: TabularMDP) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The (cached) :func:`union_successors` of a sparse MDP (None above 4 successors per state)."""
    if mdp not in _UNION:
        _UNION[mdp] = union_successors(mdp.P_csr, mdp.n_actions)
    return _UNION[mdp]


def _dp_sparse(mdp: TabularMDP, R: np.ndarray, rm: np.ndarray, lams: np.ndarray, H: int, keep_actions: bool):
    """:func:`_dp` for a sparse MDP by :func:`._exact_kernel.dp_csr` (memory O(b S), actions O(b H S))."""
    lam = np.ascontiguousarray(np.asarray(lams, dtype=np.float64).reshape(-1))
    b, S = lam.shape[0], mdp.n_states
    acts = np.empty((b, H, S) if keep_actions else (b, 0, S), dtype=np.int16)
    Rc = np.ascontiguousarray(R, dtype=np.float64)
    rmc = np.ascontiguousarray(rm, dtype=np.float64)
    un = _union4(mdp)
    with solvers._one_blas_thread():
        if un is not None:  # at most 4 successors per state over all actions (grid worlds)
            vR, vO = dp_union4(un[0], un[1], un[2], Rc, rmc, lam, float(mdp.gamma), int(H), acts)
        else:
            csr = mdp.P_csr  # (S*A, S), rows s*A + a, sorted column indices
            vR, vO = dp_csr(csr.indptr, csr.indices, csr.data, Rc, rmc, lam, float(mdp.gamma), int(H), acts)
        E = vR @ mdp.start
        O = vO @ mdp.start
    return O + lam * E, E, O, (acts if keep_actions else None)


def _pi(mdp: TabularMDP, R: np.ndarray, rm: np.ndarray, lams: np.ndarray, *, keep_actions: bool = True):
    """Exact policy iteration on ``lam_b R + r-`` (infinite horizon, stationary policies) for each lam_b (b,).

    Returns ``(V (b,), E (b,), O (b,), actions (b, S))`` as :func:`_dp`: ``E`` / ``O`` by one exact
    evaluation of the optimal policy under ``R`` and ``r-``, ``V = O + lam E``.
    """
    lam = np.asarray(lams, dtype=np.float64)
    _, acts, _ = solvers.policy_iteration_discounted(mdp, lam[:, None, None] * R + rm)
    V = solvers.evaluate_deterministic_discounted(mdp, acts, np.stack([R, rm]))  # (b, 2, S)
    E = V[:, 0] @ mdp.start
    O = V[:, 1] @ mdp.start
    return O + lam * E, E, O, acts


def _oracle(mdp: TabularMDP):
    """The value oracle of the horizon: hard-max DP (finite) or policy iteration (infinite)."""
    if mdp.horizon is not None:
        return _dp
    solvers._check_discount(mdp)
    return _pi


def _close(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a - b) <= REL_TOL * np.maximum(1.0, np.maximum(np.abs(a), np.abs(b)))


def anti_optimum(mdp: TabularMDP, r_minus: np.ndarray) -> tuple[float, float]:
    """``(E, E[r-])`` of the anti-reward's own hard optimum (lambda = 0): the unconstrained MM answer."""
    _, E, O, _ = _oracle(mdp)(mdp, mdp.reward_sa, np.asarray(r_minus, dtype=np.float64), np.zeros(1))
    return float(E[0]), float(O[0])


def max_return(mdp: TabularMDP) -> float:
    """E*: the largest achievable return (the hard-max optimum of the true reward; deterministic policy)."""
    _, E, _, _ = _oracle(mdp)(mdp, mdp.reward_sa, np.zeros(mdp.reward_sa.shape), np.ones(1))
    return float(E[0])


def solve(mdp: TabularMDP, r_minus: np.ndarray, e_mins, *, max_steps: int = MAX_STEPS) -> ExactMM:
    """The exact MM optimum at each ``E_min`` of ``e_mins`` (B,) for the anti-reward ``r_minus`` (S, A).

    Finite horizon (``mdp.horizon``: hard-max DP, time-varying policies) or infinite (``horizon=None``,
    gamma < 1: policy iteration, stationary policies). ``E_min`` above the largest achievable return (the
    hard-max optimum of R) is a ValueError naming it; ``E_min`` at or below the return of the
    anti-reward's own optimum gives lambda* = 0 and a positive slack.
    """
    oracle = _oracle(mdp)
    R = mdp.reward_sa
    rm = np.asarray(r_minus, dtype=np.float64)
    if rm.shape != R.shape or not np.all(np.isfinite(rm)):
        raise ValueError(f"r_minus: shape {rm.shape} (finite values) expected {R.shape}")
    e = np.asarray(e_mins, dtype=np.float64).reshape(-1)
    if not np.all(np.isfinite(e)):
        raise ValueError(f"e_mins: {e!r} must be finite")
    B = e.size
    tol = 1e-12 * np.maximum(1.0, np.abs(e))  # a return within round-off of E_min meets it
    # the bracket ends: lo = lambda 0 (the anti-reward's optimum), hi grown until its return meets E_min
    _, E0, O0, a0 = oracle(mdp, R, rm, np.zeros(1))
    keep = a0 is not None  # stationary policies: their actions travel with the bracket ends
    lo_a = np.repeat(a0, B, axis=0) if keep else None
    hi_a = lo_a.copy() if keep else None
    lo_l, lo_E, lo_O = np.zeros(B), np.full(B, E0[0]), np.full(B, O0[0])
    slackpt = lo_E >= e - tol
    hi_l, hi_E, hi_O = lo_l.copy(), lo_E.copy(), lo_O.copy()
    steps = np.ones(B, dtype=np.int64)
    need = ~slackpt
    lam_try = 250.0
    while need.any():
        _, Eh, Oh, ah = oracle(mdp, R, rm, np.array([lam_try]))
        idx = np.flatnonzero(need)
        steps[idx] += 1
        ok = Eh[0] >= e[idx] - tol[idx]
        hi_l[idx[ok]], hi_E[idx[ok]], hi_O[idx[ok]] = lam_try, Eh[0], Oh[0]
        lo_l[idx[~ok]], lo_E[idx[~ok]], lo_O[idx[~ok]] = lam_try, Eh[0], Oh[0]
        if keep:
            hi_a[idx[ok]], lo_a[idx[~ok]] = ah[0], ah[0]
        need[idx[ok]] = False
        if need.any() and lam_try > 1e15:
            _, Emax, _, _ = oracle(mdp, R, np.zeros_like(rm), np.ones(1))
            bad = np.flatnonzero(need)
            raise ValueError(f"e_min: {e[bad].tolist()} above the largest achievable return "
                             f"{float(Emax[0]):.10g} (the hard-max optimum of the true reward)")
        lam_try *= 16.0
    active = ~slackpt
    converged = slackpt.copy()
    bound = np.where(slackpt, lo_O, np.nan)
    lam_star = np.where(slackpt, 0.0, np.nan)
    for _ in range(int(max_steps)):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        dE = hi_E[idx] - lo_E[idx]
        lam_x = np.where(dE > 0, (lo_O[idx] - hi_O[idx]) / np.where(dE > 0, dE, 1.0), hi_l[idx])
        lam_x = np.clip(lam_x, lo_l[idx], hi_l[idx])
        V, Ex, Ox, ax = oracle(mdp, R, rm, lam_x)
        steps[idx] += 1
        line = lo_O[idx] + lam_x * lo_E[idx]
        done = (V <= line) | _close(V, line)
        # new policy: it replaces the end on its side of E_min
        up = ~done & (Ex >= e[idx] - tol[idx])
        dn = ~done & ~up
        hi_l[idx[up]], hi_E[idx[up]], hi_O[idx[up]] = lam_x[up], Ex[up], Ox[up]
        lo_l[idx[dn]], lo_E[idx[dn]], lo_O[idx[dn]] = lam_x[dn], Ex[dn], Ox[dn]
        if keep:
            hi_a[idx[up]], lo_a[idx[dn]] = ax[up], ax[dn]
        fin = idx[done]
        lam_star[fin] = lam_x[done]
        bound[fin] = V[done] - lam_x[done] * e[fin]
        converged[fin] = True
        active[fin] = False
    # the mixture: weight w on the low policy so that w E_lo + (1 - w) E_hi = E_min
    dE = hi_E - lo_E
    w = np.where(slackpt | (dE <= 0), 0.0, np.clip((hi_E - e) / np.where(dE > 0, dE, 1.0), 0.0, 1.0))
    obj = w * lo_O + (1 - w) * hi_O
    E_mix = w * lo_E + (1 - w) * hi_E
    left = np.isnan(bound)
    bound[left] = hi_O[left] + hi_l[left] * (hi_E[left] - e[left])  # D(lam_hi) of the unfinished points
    lam_star = np.where(np.isnan(lam_star), hi_l, lam_star)
    return ExactMM(e, obj, bound, lam_star, w, lo_E, hi_E, lo_O, hi_O, np.where(slackpt, 0.0, lo_l),
                   np.where(slackpt, 0.0, hi_l), E_mix - e, steps, converged, lo_a, hi_a)


def policies(mdp: TabularMDP, r_minus: np.ndarray, res: ExactMM, k: int) -> tuple[np.ndarray, np.ndarray, float]:
    """The two deterministic policies of point k and the weight on the first: ``pi[t, s, a]`` (H, S, A)
    for a finite horizon (recomputed by the DP at lam_low / lam_high), ``pi[s, a]`` (S, A) for an
    infinite one (from ``res.actions_low / actions_high``).

    The mixture (first with probability ``w``, drawn once at the start) has occupancy
    ``w rho_low + (1 - w) rho_high``.
    """
    if mdp.horizon is None:
        if res.actions_low is None or res.actions_high is None:
            raise ValueError("res: actions_low / actions_high are None; an infinite-horizon result needs them "
                             "(solve the same MDP with exact.solve)")
        acts = np.stack([res.actions_low[k], res.actions_high[k]]).astype(np.int64)  # (2, S)
        out = np.zeros((2, mdp.n_states, mdp.n_actions))
        np.put_along_axis(out, acts[..., None], 1.0, axis=-1)
        return out[0], out[1], float(res.weight[k])
    R = mdp.reward_sa
    rm = np.asarray(r_minus, dtype=np.float64)
    H, S, A = solvers._finite_horizon(mdp), mdp.n_states, mdp.n_actions
    lams = np.array([res.lam_low[k], res.lam_high[k]])
    _, E, _, acts = _dp(mdp, R, rm, lams, keep_actions=True)
    out = np.zeros((2, H, S, A))
    np.put_along_axis(out, acts[..., None].astype(np.int64), 1.0, axis=-1)
    return out[0], out[1], float(res.weight[k])


def mixture_occupancy(mdp: TabularMDP, r_minus: np.ndarray, res: ExactMM, k: int) -> np.ndarray:
    """``rho_sa`` (S, A) of the optimal mixture at point k (finite-horizon or infinite-horizon discounted)."""
    lo, hi, w = policies(mdp, r_minus, res, k)
    if mdp.horizon is None:
        rho = np.stack([solvers.occupancy_discounted(mdp, p).state_action for p in (lo, hi)])
    else:
        rho = solvers.occupancy(mdp, np.stack([lo, hi]), stationary=False).state_action
    return w * rho[0] + (1.0 - w) * rho[1]


def stationary_policy(mdp: TabularMDP, r_minus: np.ndarray, res: ExactMM, k: int) -> np.ndarray:
    """Infinite horizon: the stationary policy ``pi[s, a] = rho_sa / rho_s`` (S, A) whose discounted
    occupancy is the optimal mixture's at point k (action 0 where no mass reaches s)."""
    if mdp.horizon is not None:
        raise ValueError(f"horizon: {mdp.horizon!r}; a stationary policy has the mixture's occupancy only for "
                         "horizon=None (use markov_policy for a finite horizon)")
    return solvers.policy_from_occupancy(mixture_occupancy(mdp, r_minus, res, k))


def markov_policy(mdp: TabularMDP, lo: np.ndarray, hi: np.ndarray, w: float) -> np.ndarray:
    """A Markov time-varying policy ``pi[t, s, a]`` (H, S, A) with the occupancy of the mixture
    ``w lo + (1 - w) hi`` of two time-varying policies: ``pi_t = (w d_lo,t lo_t + (1 - w) d_hi,t hi_t) / d_t``
    (uniform where no mass reaches s at t)."""
    H, S, A = solvers._finite_horizon(mdp), mdp.n_states, mdp.n_actions
    ops = solvers.transition_ops(mdp)
    d = np.stack([w * mdp.start, (1.0 - w) * mdp.start])  # (2, S): each component's mass at t
    both = np.stack([lo, hi])  # (2, H, S, A)
    pi = np.empty((H, S, A))
    for t in range(H):
        sa = d[:, :, None] * both[:, t]  # (2, S, A)
        tot = sa.sum(axis=0)
        mass = tot.sum(axis=-1, keepdims=True)
        pi[t] = np.where(mass > 0, tot / np.where(mass > 0, mass, 1.0), 1.0 / A)
        if t + 1 < H:
            d = ops.push(sa.reshape(2, S * A))
    return pi
