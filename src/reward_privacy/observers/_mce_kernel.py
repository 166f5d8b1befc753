"""Compiled (numba) learner occupancy of MCE-IRL: soft VI at temperature 1, then the forward pass.

The same recursions as :func:`reward_privacy.observers.mce_paper.torch_soft_occupancy` (tested equal to
1e-10): ``Q[t](s, a) = r(s) + gamma sum_s2 P[s, a, s2] V[t+1](s2)``, ``V[t] = logsumexp_a Q[t]``,
``pi_t = exp(Q[t] - V[t])``; ``d_0 = start``, ``d_{t+1} = sum_{s,a} d_t pi_t P``, output
``sum_{t<terms} gamma^t d_t``.

Layout for speed (3 passes of the same recursion, about 2.2x faster than a per-run scalar loop on Four
Rooms 13x13 with B = 11, ``benchmarks/bench_observers.py``):

- only the states reached from the start's support are kept (walls stay at occupancy 0 exactly);
- all B runs go through each time step together, the run index innermost (``V[s, b]``,
  ``pi[t, s, a, b]``), and P is a padded successor list ``nxt[s*A + a, k]``, ``prob[s*A + a, k]``
  (at least 4 slots; padding has probability 0 and points at a sink row of its own), so with K = 4 the
  successor sums are unrolled and every inner loop is a branch-free loop over b that the compiler
  vectorises;
- with K = 4 the policy is stored in action slabs (``pi[t, a, s, b]``) and the softmax of a step runs
  over whole (s, b) slabs (:func:`_softmax_slab`): with B = 11 runs a loop over b alone is too short
  for the vector units (1.2-1.3x faster than per-state loops, the same bits: ``test_mce_kernel_bits``);
- ``exp`` and ``log`` are polynomials (:func:`_exp1`, :func:`_log1`, the exponent bits moved by LLVM
  bitcasts) in flat vectorised passes, because libm's scalar calls stop vectorisation; the slab
  softmax fuses them into its own passes (8-13% faster than separate passes through int64 buffers).
  Both are within a few ulp of numpy on the ranges used (``exp`` on ``x <= 0``, ``log`` on
  ``[1, A]``). The summation orders are those of the plain recursion, so results differ from it only
  through those ulp (1.6e-13 on Four Rooms 13x13).

A dense P (Random MDP, Cyber) takes :func:`_occupancy_kernel_dense`: the P products are BLAS matrix
products over all runs at once (1.6x faster than the torch recursion there).
Single-threaded (Snakemake runs one job per core).
"""

from __future__ import annotations

import numba
import numpy as np
import scipy.linalg.cython_blas  # noqa: F401  (numba's np.dot calls it: loaded before any thread limit)
import scipy.sparse as sp
from numba.core import types
from numba.extending import intrinsic

CACHE = True
DENSE_K = 16  # above this many successors per (s, a) the kernel uses BLAS products
DENSE_MAX_BYTES = 256 * 2**20  # ... unless P was given sparse and its dense (S*A, S) would exceed this
LN2_HI = 6.93147180369123816490e-01  # ln 2 split so that n * LN2_HI is exact for |n| < 2^11
LN2_LO = 1.90821492927058770002e-10
LOG2E = 1.4426950408889634
EXP_MIN = -708.0  # exp(x) for x below this is returned as 0 (it is < 3.3e-308)
SQRT2 = 1.4142135623730951
# 1/k! for k = 13 .. 0 (Horner order): Taylor of e^f on |f| <= ln2 / 2, truncation error < 5e-18
_EXP_C = tuple(1.0 / float(np.prod(np.arange(1, k + 1))) for k in range(13, -1, -1))
# 2 / (2j + 1) for j = 11 .. 0: log(m) = u * sum_j c_j u^(2j), u = (m - 1)/(m + 1), |u| <= 0.172
_LOG_C = tuple(2.0 / (2 * j + 1) for j in range(11, -1, -1))


@numba.njit(cache=CACHE, error_model="numpy", inline="always")
def _exp_poly(f):  # pragma: no cover (compiled)
    c = _EXP_C
    p = c[0]
    for i in range(1, len(c)):
        p = p * f + c[i]
    return p


@intrinsic
def _as_f64(typingctx, x):  # pragma: no cover (compiled)
    """The float64 with the bits of the int64 ``x`` (an LLVM bitcast: no memory round trip)."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.float64))

    return types.float64(types.int64), codegen


@intrinsic
def _as_i64(typingctx, x):  # pragma: no cover (compiled)
    """The int64 with the bits of the float64 ``x``."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.int64))

    return types.int64(types.float64), codegen


@numba.njit(cache=CACHE, error_model="numpy", inline="always")
def _exp1(x):  # pragma: no cover (compiled)
    """``exp(x)`` for ``x <= 0``: ``2**n * p(f)``, ``x = n ln2 + f``; 0 where ``exp(x) < 3.3e-308``."""
    keep = x >= EXP_MIN
    x = max(x, EXP_MIN)
    n = np.floor(x * LOG2E + 0.5)
    f = (x - n * LN2_HI) - n * LN2_LO
    # 2.0 ** n from its bits (n >= -1022: a normal number), or 0.0
    return _exp_poly(f) * _as_f64(((np.int64(n) + 1023) << 52) if keep else np.int64(0))


@numba.njit(cache=CACHE, error_model="numpy", inline="always")
def _log1(z):  # pragma: no cover (compiled)
    """``log(z)`` for finite ``z >= 1``: ``e ln2 + log(m)``, ``z = 2**e m``, m in [1, 2) halved above sqrt 2."""
    zb = _as_i64(z)
    m = _as_f64((zb & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000)  # mantissa m in [1, 2)
    e = np.float64((zb >> 52) - 1023)
    big = m > SQRT2
    m = m * 0.5 if big else m
    e = e + 1.0 if big else e
    u = (m - 1.0) / (m + 1.0)
    u2 = u * u
    c = _LOG_C
    p = c[0]
    for j in range(1, len(c)):
        p = p * u2 + c[j]
    return e * LN2_HI + (e * LN2_LO + u * p)


@numba.njit(cache=CACHE, error_model="numpy")
def _exp_nonpos(x, out):  # pragma: no cover (compiled)
    """``out[i] = exp(x[i])`` for ``x <= 0`` (1-D arrays)."""
    for i in range(x.shape[0]):
        out[i] = _exp1(x[i])


@numba.njit(cache=CACHE, error_model="numpy")
def _log_1_to_a(z, out):  # pragma: no cover (compiled)
    """``out[i] = log(z[i])`` for finite ``z >= 1`` (1-D arrays)."""
    for i in range(z.shape[0]):
        out[i] = _log1(z[i])


@numba.njit(cache=CACHE, error_model="numpy")
def _occupancy_kernel(nxt, prob, r, start, gamma, H, terms, A, pi, out):  # pragma: no cover (compiled)
    """``out (S, B)``: discounted learner occupancy of the runs ``r (S, B)``; ``pi`` (H, S, A, B) scratch."""
    S, B = r.shape
    K = nxt.shape[1]
    V = np.zeros((S, B))
    Vn = np.zeros((S, B))
    acc = np.empty(B)
    mx = np.empty((S, B))
    lz = np.empty(S * B)
    xs = np.empty((S, A, B))
    for t in range(H - 1, -1, -1):
        q = pi[t]  # (S, A, B): Q[t], then pi_t in place
        for s in range(S):
            for b in range(B):
                mx[s, b] = -np.inf
            for a in range(A):
                row = s * A + a
                for b in range(B):
                    acc[b] = 0.0
                if t < H - 1:
                    for k in range(K):
                        j = nxt[row, k]
                        p = prob[row, k]
                        for b in range(B):
                            acc[b] += p * Vn[j, b]
                for b in range(B):
                    qa = r[s, b] + gamma * acc[b]
                    q[s, a, b] = qa
                    mx[s, b] = max(mx[s, b], qa)
            for a in range(A):
                for b in range(B):
                    xs[s, a, b] = q[s, a, b] - mx[s, b]
        _exp_nonpos(xs.reshape(S * A * B), q.reshape(S * A * B))
        zs = V.reshape(S * B)  # z[s, b] = sum_a e, then V[t] = max + log z
        for s in range(S):
            for b in range(B):
                zs[s * B + b] = 0.0
            for a in range(A):
                for b in range(B):
                    zs[s * B + b] += q[s, a, b]
        _log_1_to_a(zs, lz)
        for s in range(S):
            for a in range(A):
                for b in range(B):
                    q[s, a, b] /= V[s, b]
            for b in range(B):
                Vn[s, b] = mx[s, b] + lz[s * B + b]
    d = np.empty((S, B))
    dn = np.empty((S, B))
    x = np.empty(B)
    for s in range(S):
        for b in range(B):
            d[s, b] = start[s]
            out[s, b] = start[s]
    w = 1.0
    for t in range(terms - 1):
        for s in range(S):
            for b in range(B):
                dn[s, b] = 0.0
        pt = pi[t]
        for s in range(S):
            for a in range(A):
                row = s * A + a
                for b in range(B):
                    x[b] = d[s, b] * pt[s, a, b]
                for k in range(K):
                    j = nxt[row, k]
                    p = prob[row, k]
                    for b in range(B):
                        dn[j, b] += x[b] * p
        w *= gamma
        for s in range(S):
            for b in range(B):
                d[s, b] = dn[s, b]
                out[s, b] += w * dn[s, b]


@numba.njit(cache=CACHE, error_model="numpy")
def _softmax_step(q, xs, mxs, zs, lz, Vn):  # pragma: no cover (compiled)
    """One soft-VI step after ``Q[t]`` is in ``q`` (S, A, B): ``q <- pi_t`` in place and
    ``Vn[s, b] <- logsumexp_a q`` for s < S (``xs``, ``mxs``, ``zs``, ``lz`` scratch).

    exp and log run as flat passes over the whole step (per-state loops over B runs are too short for
    the vector units)."""
    S, A, B = q.shape
    for s in range(S):
        for b in range(B):
            mxs[s, b] = -np.inf
        for a in range(A):
            for b in range(B):
                mxs[s, b] = max(mxs[s, b], q[s, a, b])
        for a in range(A):
            for b in range(B):
                xs[s, a, b] = q[s, a, b] - mxs[s, b]
    # one vectorised pass per step (into another array: in place, the compiler's alias check fails)
    _exp_nonpos(xs.reshape(S * A * B), q.reshape(S * A * B))
    for s in range(S):
        for b in range(B):
            zs[s, b] = 0.0
        for a in range(A):
            for b in range(B):
                zs[s, b] += q[s, a, b]
        for a in range(A):
            for b in range(B):
                q[s, a, b] /= zs[s, b]
    _log_1_to_a(zs.reshape(S * B), lz)
    for s in range(S):
        for b in range(B):
            Vn[s, b] = mxs[s, b] + lz[s * B + b]


@numba.njit(cache=CACHE, error_model="numpy")
def _softmax_slab(q, e, mxs, zs, Vn):  # pragma: no cover (compiled)
    """:func:`_softmax_step` on action slabs: ``q`` (A, n) holds ``Q[t]`` with ``n = S*B`` flat (s, b)
    entries per action; ``q <- pi_t`` in place and ``Vn[i] <- logsumexp_a q[:, i]`` for i < n (``e``
    (A, n), ``mxs``, ``zs`` (n,) scratch).

    The same operations on every entry, in the same order over a (so the same numbers), but each
    loop runs over all n entries of a slab instead of over the B runs of one state: the loops stay
    long enough to be vectorised when B is small."""
    A, n = q.shape
    for i in range(n):
        mxs[i] = -np.inf
    for a in range(A):
        for i in range(n):
            mxs[i] = max(mxs[i], q[a, i])
    for a in range(A):
        for i in range(n):
            e[a, i] = _exp1(q[a, i] - mxs[i])
    for i in range(n):
        zs[i] = 0.0
    for a in range(A):
        for i in range(n):
            zs[i] += e[a, i]
    for a in range(A):
        for i in range(n):
            q[a, i] = e[a, i] / zs[i]
    for i in range(n):
        Vn[i] = mxs[i] + _log1(zs[i])


@numba.njit(cache=CACHE, error_model="numpy")
def _occupancy_kernel4(nxt, prob, r, start, gamma, H, terms, A, pi, out, k):  # pragma: no cover (compiled)
    """:func:`_occupancy_kernel` for at most 4 successors per (s, a) (``nxt``, ``prob`` padded to 4),
    with ``pi`` (H, A, S, B) (action slabs, for :func:`_softmax_slab`).

    The successor sums are written out (same order, so the same numbers); every inner loop is over b
    or over a whole (s, b) slab, and exp is one flat pass over the step's (A, S, B) block. ``k`` = 3
    when slot 3 of every row is padding (grid worlds with slip: at most 3 successors): its term
    ``0 * V[sink] = +0`` is then dropped from the sums and its scatter into the sink skipped, the same
    numbers (a sum that starts from ``0.0 + ...`` is never -0, so adding +0 leaves it unchanged).
    """
    S, B = r.shape
    n = S * B
    Vn = np.zeros((S + 4, B))  # rows S..S+3: the padding's sinks (0, never read with weight != 0)
    Vflat = Vn.reshape((S + 4) * B)
    zs = np.empty(n)
    mxs = np.empty(n)
    xs = np.empty((A, n))
    for t in range(H - 1, -1, -1):
        q = pi[t]  # (A, S, B): Q[t], then pi_t in place
        last = t == H - 1
        for s in range(S):
            for a in range(A):
                row = s * A + a
                j0, j1, j2, j3 = nxt[row, 0], nxt[row, 1], nxt[row, 2], nxt[row, 3]
                p0, p1, p2, p3 = prob[row, 0], prob[row, 1], prob[row, 2], prob[row, 3]
                if last:
                    for b in range(B):
                        q[a, s, b] = r[s, b] + gamma * 0.0
                elif k == 3:
                    for b in range(B):
                        acc = ((0.0 + p0 * Vn[j0, b]) + p1 * Vn[j1, b]) + p2 * Vn[j2, b]
                        q[a, s, b] = r[s, b] + gamma * acc
                else:
                    for b in range(B):
                        acc = (((0.0 + p0 * Vn[j0, b]) + p1 * Vn[j1, b]) + p2 * Vn[j2, b]) + p3 * Vn[j3, b]
                        q[a, s, b] = r[s, b] + gamma * acc
        _softmax_slab(q.reshape(A, n), xs, mxs, zs, Vflat)
    d = np.empty((S, B))
    dn = np.empty((S + 4, B))  # rows S..S+3: the padding's sinks
    for s in range(S):
        for b in range(B):
            d[s, b] = start[s]
            out[s, b] = start[s]
    w = 1.0
    for t in range(terms - 1):
        for s in range(S + 4):
            for b in range(B):
                dn[s, b] = 0.0
        pt = pi[t]
        for s in range(S):
            for a in range(A):
                row = s * A + a
                j0, j1, j2, j3 = nxt[row, 0], nxt[row, 1], nxt[row, 2], nxt[row, 3]
                p0, p1, p2, p3 = prob[row, 0], prob[row, 1], prob[row, 2], prob[row, 3]
                if k == 3:
                    for b in range(B):
                        x = d[s, b] * pt[a, s, b]
                        dn[j0, b] += x * p0
                        dn[j1, b] += x * p1
                        dn[j2, b] += x * p2
                else:
                    for b in range(B):
                        x = d[s, b] * pt[a, s, b]
                        dn[j0, b] += x * p0
                        dn[j1, b] += x * p1
                        dn[j2, b] += x * p2
                        dn[j3, b] += x * p3
        w *= gamma
        for s in range(S):
            for b in range(B):
                d[s, b] = dn[s, b]
                out[s, b] += w * dn[s, b]


@numba.njit(cache=CACHE, error_model="numpy")
def _occupancy_kernel_dense(Pf, PfT, r, start, gamma, H, terms, A, pi, out):  # pragma: no cover (compiled)
    """:func:`_occupancy_kernel` for a dense ``Pf[s*A + a, s2]`` (``PfT`` its transpose): the P products
    are BLAS matrix products over all runs at once, the rest the same passes."""
    S, B = r.shape
    Vn = np.zeros((S, B))
    zs = np.empty((S, B))
    mxs = np.empty((S, B))
    lz = np.empty(S * B)
    xs = np.empty((S, A, B))
    for t in range(H - 1, -1, -1):
        q = pi[t]  # (S, A, B)
        if t < H - 1:
            pv = np.dot(Pf, Vn)  # (S*A, B): sum_s2 P[s, a, s2] V[t+1](s2)
        else:
            pv = np.zeros((S * A, B))
        for s in range(S):
            for a in range(A):
                row = s * A + a
                for b in range(B):
                    q[s, a, b] = r[s, b] + gamma * pv[row, b]
        _softmax_step(q, xs, mxs, zs, lz, Vn)
    d = np.empty((S, B))
    x = np.empty((S * A, B))
    for s in range(S):
        for b in range(B):
            d[s, b] = start[s]
            out[s, b] = start[s]
    w = 1.0
    for t in range(terms - 1):
        pt = pi[t]
        for s in range(S):
            for a in range(A):
                for b in range(B):
                    x[s * A + a, b] = d[s, b] * pt[s, a, b]
        dn = np.dot(PfT, x)  # (S, B): sum_{s,a} x[s*A + a] P[s, a, s2]
        w *= gamma
        for s in range(S):
            for b in range(B):
                d[s, b] = dn[s, b]
                out[s, b] += w * dn[s, b]



@numba.njit(cache=CACHE, error_model="numpy")
def bias_relu(h, b1):  # pragma: no cover (compiled)
    """In place over ``h`` (B, S, Hd): ``h <- relu(h + b1[b])`` (``b1`` (B, Hd)), torch's
    ``h.add_(b1[:, None, :]).relu_()``: one IEEE addition, then 0 where the sum is not > 0, NaN kept as
    torch's ``relu`` keeps it (the sign of a zero may differ from torch's; every use of ``h`` is a
    product summed with others or a ``> 0`` test, where it cannot show)."""
    B, S, Hd = h.shape
    for b in range(B):
        for s in range(S):
            for j in range(Hd):
                x = h[b, s, j] + b1[b, j]
                h[b, s, j] = x if (x > 0.0 or x != x) else 0.0


@numba.njit(cache=CACHE, error_model="numpy")
def relu_grad(w, W2, h, out):  # pragma: no cover (compiled)
    """``out[b, s, j] = (w[b, s] * W2[b, 0, j]) * (h[b, s, j] > 0)`` (B, S, Hd): torch's
    ``(w[:, :, None] * W2).mul_(h > 0)`` (one IEEE product, then times 1.0 or 0.0), in one pass."""
    B, S, Hd = h.shape
    for b in range(B):
        for s in range(S):
            ws = w[b, s]
            for j in range(Hd):
                x = ws * W2[b, 0, j]
                out[b, s, j] = x * (1.0 if h[b, s, j] > 0.0 else 0.0)


def _reach_closed(P: np.ndarray, start: np.ndarray) -> np.ndarray:
    """(S,) bool: states reachable from the start's support under any actions (P dense (S, A, S))."""
    S = P.shape[0]
    succ = (P.reshape(S, -1, S) > 0).any(axis=1)  # succ[s, s2]
    seen = start > 0
    while True:
        nxt = seen | succ[seen].any(axis=0)
        if (nxt == seen).all():
            return seen
        seen = nxt


def _reach_closed_csr(P_csr: sp.csr_matrix, n_actions: int, start: np.ndarray) -> np.ndarray:
    """:func:`_reach_closed` for a CSR P (S*A, S): a breadth-first search over the stored entries
    (memory O(nnz), never S x S dense)."""
    n_rows, S = P_csr.shape
    A = int(n_actions)
    counts = np.diff(P_csr.indptr)
    src = np.repeat(np.arange(n_rows) // A, counts)  # the state of each stored entry
    # state-level successor lists succ[s] = union over a of the columns of rows s*A + a (CSR (S, S))
    succ = sp.csr_matrix((np.ones(src.size, dtype=bool), (src, P_csr.indices)), shape=(S, S))
    seen = np.asarray(start) > 0
    frontier = np.flatnonzero(seen)
    while frontier.size:
        nxt = np.unique(succ[frontier].indices)
        frontier = nxt[~seen[nxt]]
        seen[frontier] = True
    return seen


def _padded_rows(csr: sp.csr_matrix, S: int, A: int, k_min: int = 4) -> tuple[np.ndarray, np.ndarray, int]:
    """``(nxt, prob, K)`` (S*A, K), K = max(k_min, most successors of a row): each row's entries in CSR
    order, then padding of probability 0, slot k pointing at sink row S + k."""
    counts = np.diff(csr.indptr)
    K = max(int(counts.max(initial=0)), k_min)
    nxt = np.tile(S + np.arange(K, dtype=np.int64), (S * A, 1))
    prob = np.zeros((S * A, K))
    rows = np.repeat(np.arange(S * A), counts)
    slot = np.arange(csr.nnz) - np.repeat(csr.indptr[:-1], counts)
    nxt[rows, slot] = csr.indices
    prob[rows, slot] = csr.data
    return nxt, prob, K


def successor_slots(nxt: np.ndarray, n_states: int) -> int:
    """Slots the unrolled kernels read of padded successor lists ``nxt`` (S*A, K) over ``n_states``
    states: 3 where K is 4 and slot 3 of every row is padding (a sink row >= ``n_states``), else K."""
    K = int(nxt.shape[1])
    return 3 if K == 4 and bool(np.all(nxt[:, 3] >= n_states)) else K


class LearnerOccupancy:
    """``occ(r (B, S)) -> (B, S)``: the learner's discounted state occupancy over ``terms`` steps.

    Successor lists (unrolled for at most 4 successors per (s, a): grid worlds) or, for a dense P
    (more than ``DENSE_K`` successors), BLAS products; call it with BLAS limited to one thread.
    """

    def __init__(self, P: np.ndarray | sp.csr_matrix, start: np.ndarray, gamma: float, horizon: int,
                 terms: int | None = None, n_actions: int | None = None):
        """P: dense ``P[s, a, s2]`` (S, A, S), or CSR (S*A, S) (row ``s*A + a``) with ``n_actions`` given:
        the successor lists are then built from the CSR entries (never densified)."""
        if sp.issparse(P):
            if n_actions is None:
                raise ValueError("n_actions: None with a sparse P (S*A, S); give the number of actions A")
            A, S_all = int(n_actions), int(P.shape[1])
            P_csr = sp.csr_matrix(P, dtype=np.float64)
            self.live = _reach_closed_csr(P_csr, A, np.asarray(start))
            live_ix = np.flatnonzero(self.live)
            S = live_ix.size
            rows = (live_ix[:, None] * A + np.arange(A)[None, :]).reshape(-1)  # the (s, a) rows of live s
            csr = sp.csr_matrix(P_csr[rows][:, live_ix])
        else:
            S_all, A, _ = P.shape
            P = np.asarray(P, dtype=np.float64)
            # States never reached (walls) keep occupancy 0 exactly and no reached state leads to them:
            # the recursion runs on the reached ones only, in their original order.
            self.live = _reach_closed(P, np.asarray(start))
            live_ix = np.flatnonzero(self.live)
            S = live_ix.size
            csr = sp.csr_matrix(P[live_ix][:, :, live_ix].reshape(S * A, S))
        csr.sort_indices()
        # padding: probability 0, slot k pointing at sink row S + k (distinct rows, so the compiler's
        # alias checks pass; the generic kernel maps them back to state 0); at least 4 slots: the
        # unrolled kernel takes K == 4
        self.nxt, self.prob, K = _padded_rows(csr, S, A)
        self.start = np.ascontiguousarray(np.asarray(start, dtype=np.float64)[live_ix])
        self.dense = K > DENSE_K  # many successors per (s, a): BLAS products beat the successor lists
        self.k_used = successor_slots(self.nxt, S)  # 3 where slot 3 is padding everywhere (the unrolled kernel)
        if self.dense and sp.issparse(P) and S * S * A * 8 > DENSE_MAX_BYTES:
            self.dense = False  # a sparse P too large to densify: the generic successor-list kernel
        if self.dense:
            self.Pf = np.ascontiguousarray(csr.toarray())
            self.PfT = np.ascontiguousarray(self.Pf.T)
        self.gamma, self.H, self.A, self.S, self.S_all = float(gamma), int(horizon), int(A), int(S), int(S_all)
        self.terms = self.H + 1 if terms is None else int(terms)
        if self.terms > self.H + 1:
            raise ValueError(f"terms: {self.terms}; at most horizon + 1 = {self.H + 1}")
        self._work = np.empty(0)

    def __call__(self, r: np.ndarray) -> np.ndarray:
        r = np.asarray(r, dtype=np.float64)
        B = r.shape[0]
        n = self.H * self.S * self.A * B
        if self._work.size < n:  # reused across calls (B only shrinks during a fit)
            self._work = np.empty(n)
        slabs = not self.dense and self.nxt.shape[1] == 4  # the unrolled kernel: pi[t, a, s, b]
        pi = self._work[:n].reshape((self.H, self.A, self.S, B) if slabs else (self.H, self.S, self.A, B))
        out = np.empty((self.S, B))
        rT = np.ascontiguousarray(r[:, self.live].T)
        if self.dense:
            _occupancy_kernel_dense(self.Pf, self.PfT, rT, self.start, self.gamma, self.H, self.terms, self.A, pi,
                                    out)
        elif slabs:
            _occupancy_kernel4(self.nxt, self.prob, rT, self.start, self.gamma, self.H, self.terms, self.A, pi, out,
                               self.k_used)
        else:
            _occupancy_kernel(np.where(self.nxt >= self.S, 0, self.nxt), self.prob, rT, self.start, self.gamma, self.H, self.terms, self.A, pi, out)
        full = np.zeros((B, self.S_all))
        full[:, self.live] = out.T
        return full


SparseLearnerOccupancy = LearnerOccupancy  # the earlier name


def padded_successors(P: np.ndarray | sp.csr_matrix, k_min: int = 4, n_actions: int | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
    """``(nxt, prob)`` (S*A, K), K >= k_min: the successors of each (s, a) in increasing order, padded
    with probability 0 pointing at sink rows S, S+1, ... (one per slot). P is dense (S, A, S) or CSR
    (S*A, S) with ``n_actions`` given."""
    if sp.issparse(P):
        if n_actions is None:
            raise ValueError("n_actions: None with a sparse P (S*A, S); give the number of actions A")
        S, A = int(P.shape[1]), int(n_actions)
        csr = sp.csr_matrix(P, dtype=np.float64)
    else:
        S, A, _ = P.shape
        csr = sp.csr_matrix(np.asarray(P, dtype=np.float64).reshape(S * A, S))
    csr.sort_indices()
    nxt, prob, _ = _padded_rows(csr, S, A, k_min)
    return nxt, prob


@numba.njit(cache=CACHE, error_model="numpy")
def hessian_kernel4(nxt, prob, pi, start, gamma, k=4):  # pragma: no cover (compiled)
    """Exact MCE-IRL dual Hessian by forward-mode differentiation, for at most 4 successors per (s, a).

    ``pi`` (H, S, A) the soft-optimal policy of theta; returns ``(D (S,), Hs (S, S))`` with
    ``D = sum_{t<H} gamma^t d_t`` and ``Hs[s, j] = dD(s)/dtheta(j)`` (the recursions of
    ``mce_exact.dual_hessian``, tangents ``[s, j]`` with the direction j innermost). ``k`` =
    :func:`successor_slots`: 3 drops the padding slot 3 (the same numbers, as in
    :func:`_occupancy_kernel4`).
    """
    H, S, A = pi.shape
    dV = np.zeros((H + 1, S + 4, S))  # dV[t, s, j]; t = H and the sink rows stay 0
    dv = np.empty(S)
    for t in range(H - 1, -1, -1):
        dVn = dV[t + 1]
        for s in range(S):
            for j in range(S):
                dv[j] = 0.0
            for a in range(A):
                row = s * A + a
                j0, j1, j2, j3 = nxt[row, 0], nxt[row, 1], nxt[row, 2], nxt[row, 3]
                p0, p1, p2, p3 = prob[row, 0], prob[row, 1], prob[row, 2], prob[row, 3]
                w = pi[t, s, a]
                if k == 3:
                    for j in range(S):
                        acc = ((0.0 + p0 * dVn[j0, j]) + p1 * dVn[j1, j]) + p2 * dVn[j2, j]
                        dq = gamma * acc + (1.0 if j == s else 0.0)
                        dv[j] += w * dq
                else:
                    for j in range(S):
                        acc = (((0.0 + p0 * dVn[j0, j]) + p1 * dVn[j1, j]) + p2 * dVn[j2, j]) + p3 * dVn[j3, j]
                        dq = gamma * acc + (1.0 if j == s else 0.0)
                        dv[j] += w * dq
            for j in range(S):
                dV[t, s, j] = dv[j]
    d = start.copy()
    dd = np.zeros((S, S))
    D = np.zeros(S)
    Hs = np.zeros((S, S))
    ddn = np.zeros((S + 4, S))
    dn = np.zeros(S + 4)
    gt = 1.0
    for t in range(H):
        for s in range(S):
            D[s] += gt * d[s]
            for j in range(S):
                Hs[s, j] += gt * dd[s, j]
        if t + 1 < H:
            dVn = dV[t + 1]
            for s in range(S + 4):
                dn[s] = 0.0
                for j in range(S):
                    ddn[s, j] = 0.0
            for s in range(S):
                ds = d[s]
                for a in range(A):
                    row = s * A + a
                    j0, j1, j2, j3 = nxt[row, 0], nxt[row, 1], nxt[row, 2], nxt[row, 3]
                    p0, p1, p2, p3 = prob[row, 0], prob[row, 1], prob[row, 2], prob[row, 3]
                    w = pi[t, s, a]
                    if k == 3:
                        for j in range(S):
                            acc = ((0.0 + p0 * dVn[j0, j]) + p1 * dVn[j1, j]) + p2 * dVn[j2, j]
                            dq = gamma * acc + (1.0 if j == s else 0.0)
                            dsa = dd[s, j] * w + ds * (w * (dq - dV[t, s, j]))
                            ddn[j0, j] += dsa * p0
                            ddn[j1, j] += dsa * p1
                            ddn[j2, j] += dsa * p2
                    else:
                        for j in range(S):
                            acc = (((0.0 + p0 * dVn[j0, j]) + p1 * dVn[j1, j]) + p2 * dVn[j2, j]) + p3 * dVn[j3, j]
                            dq = gamma * acc + (1.0 if j == s else 0.0)
                            dsa = dd[s, j] * w + ds * (w * (dq - dV[t, s, j]))
                            ddn[j0, j] += dsa * p0
                            ddn[j1, j] += dsa * p1
                            ddn[j2, j] += dsa * p2
                            ddn[j3, j] += dsa * p3
                    x = ds * w
                    dn[j0] += x * p0
                    dn[j1] += x * p1
                    dn[j2] += x * p2
                    dn[j3] += x * p3
            for s in range(S):
                d[s] = dn[s]
                for j in range(S):
                    dd[s, j] = ddn[s, j]
        gt *= gamma
    return D, Hs
