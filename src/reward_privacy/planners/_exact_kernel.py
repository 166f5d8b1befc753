"""Compiled (numba) hard-max DP of :func:`.exact._dp` for a sparse MDP (P as CSR (S*A, S)).

The same recursions and the same floating-point operations in the same order as the numpy path on a
CSR ``transition_ops`` (scipy's ``csr_matvecs`` sums each row's products from 0.0 in column order;
``qR = R + gamma * (P vR)``, ``qO = r- + gamma * (P vO)``, action = first maximiser of ``lam qR + qO``),
so a sparse MDP and its dense twin give bit-identical E, O and actions; one fused pass per step instead
of a CSR product, an argmax and two gathers over (b, S, A) arrays. Memory: the values (b, S) twice and
the optional actions (b, H, S) int16.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, error_model="numpy")
def dp_csr(indptr, indices, data, R, rm, lam, gamma, H, acts):  # pragma: no cover (compiled)
    """``(vR (b, S), vO (b, S))`` at t = 0 of the hard-max DP on ``lam_b R + r-``; ``acts`` (b, H, S)
    int16 is filled with the chosen actions when it has H > 0 rows in its second axis."""
    S, A = R.shape
    b = lam.shape[0]
    keep = acts.shape[1] == H
    vR = np.empty((b, S))
    vO = np.empty((b, S))
    nR = np.empty((b, S))
    nO = np.empty((b, S))
    for t in range(H - 1, -1, -1):
        last = t == H - 1
        for i in range(b):
            li = lam[i]
            for s in range(S):
                best = 0.0
                bR = 0.0
                bO = 0.0
                ba = 0
                for a in range(A):
                    if last:
                        qR = R[s, a]
                        qO = rm[s, a]
                    else:
                        row = s * A + a
                        accR = 0.0
                        accO = 0.0
                        for k in range(indptr[row], indptr[row + 1]):
                            p = data[k]
                            j = indices[k]
                            accR += p * vR[i, j]
                            accO += p * vO[i, j]
                        qR = R[s, a] + gamma * accR
                        qO = rm[s, a] + gamma * accO
                    val = li * qR + qO
                    if a == 0 or val > best:
                        best = val
                        bR = qR
                        bO = qO
                        ba = a
                nR[i, s] = bR
                nO[i, s] = bO
                if keep:
                    acts[i, t, s] = ba
        vR, nR = nR, vR
        vO, nO = nO, vO
    return vR, vO


@numba.njit(cache=True, error_model="numpy")
def dp_union4(succ, pid, table, R, rm, lam, gamma, H, acts):  # pragma: no cover (compiled)
    """:func:`dp_csr` in the state-union form: ``succ[s, k]`` (S, 4) the union over actions of the
    successors of s in increasing order (padded with the zero sink row S), ``table[pid[s, a], k]`` the
    probability of ``succ[s, k]`` under (s, a) (0 where it is not a successor of that action).

    The zero terms are exact (+0.0 start, finite values), so the sums are the CSR sums to the bit; each
    successor's values are loaded once per state and the probability rows come from a small table of
    distinct rows (a grid world has a few dozen), so a step reads ~32 bytes per state instead of a
    CSR row per (s, a). The values of R and O sit side by side (``V[s, 0]``, ``V[s, 1]``)."""
    S, A = R.shape
    b = lam.shape[0]
    keep = acts.shape[1] == H
    vR = np.empty((b, S))
    vO = np.empty((b, S))
    for i in range(b):
        li = lam[i]
        V = np.zeros((S + 1, 2))  # V[s, 0] = vR, V[s, 1] = vO at t + 1; row S: the padding's sink
        W = np.zeros((S + 1, 2))
        for s in range(S):  # t = H - 1: q = the rewards
            best = li * R[s, 0] + rm[s, 0]
            ba = 0
            for a in range(1, A):
                val = li * R[s, a] + rm[s, a]
                if val > best:
                    best = val
                    ba = a
            V[s, 0] = R[s, ba]
            V[s, 1] = rm[s, ba]
            if keep:
                acts[i, H - 1, s] = ba
        for t in range(H - 2, -1, -1):
            if A == 4:  # the grid worlds' case: a literal trip count, so LLVM unrolls the action loop
                for s in range(S):
                    ba = _union4_state(s, succ, pid, table, R, rm, li, gamma, V, W, 4)
                    if keep:
                        acts[i, t, s] = ba
            else:
                for s in range(S):
                    ba = _union4_state(s, succ, pid, table, R, rm, li, gamma, V, W, A)
                    if keep:
                        acts[i, t, s] = ba
            V, W = W, V
        for s in range(S):
            vR[i, s] = V[s, 0]
            vO[i, s] = V[s, 1]
    return vR, vO


@numba.njit(inline="always", error_model="numpy")
def _union4_state(s, succ, pid, table, R, rm, li, gamma, V, W, A):  # pragma: no cover (compiled)
    """One state of one step of :func:`dp_union4`: writes ``W[s] = (qR, qO)`` of the first maximiser of
    ``li qR + qO`` over a < A and returns it (a strict > keeps the first; the selects stay branch-free)."""
    j0, j1, j2, j3 = succ[s, 0], succ[s, 1], succ[s, 2], succ[s, 3]
    r0, r1, r2, r3 = V[j0, 0], V[j1, 0], V[j2, 0], V[j3, 0]
    o0, o1, o2, o3 = V[j0, 1], V[j1, 1], V[j2, 1], V[j3, 1]
    k = pid[s, 0]
    p0, p1, p2, p3 = table[k, 0], table[k, 1], table[k, 2], table[k, 3]
    bR = R[s, 0] + gamma * ((((0.0 + p0 * r0) + p1 * r1) + p2 * r2) + p3 * r3)
    bO = rm[s, 0] + gamma * ((((0.0 + p0 * o0) + p1 * o1) + p2 * o2) + p3 * o3)
    best = li * bR + bO
    ba = 0
    for a in range(1, A):
        k = pid[s, a]
        p0, p1, p2, p3 = table[k, 0], table[k, 1], table[k, 2], table[k, 3]
        qR = R[s, a] + gamma * ((((0.0 + p0 * r0) + p1 * r1) + p2 * r2) + p3 * r3)
        qO = rm[s, a] + gamma * ((((0.0 + p0 * o0) + p1 * o1) + p2 * o2) + p3 * o3)
        val = li * qR + qO
        take = val > best
        best = max(val, best)
        bR = qR if take else bR
        bO = qO if take else bO
        ba = a if take else ba
    W[s, 0] = bR
    W[s, 1] = bO
    return ba
