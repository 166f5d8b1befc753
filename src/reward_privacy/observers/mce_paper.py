"""The authors' MCE-IRL observer, re-implemented in batched torch (float64).

The model is imitation's ``MCEIRL`` as the authors ran it (``original_code.md`` section 6.1,
``metrics.md`` section 4.2):

- reward ``r_theta(s) = w2 . relu(W1 phi(s) + b1) + b2``, an MLP 50-256-1 on the 50 Gaussian RBF
  features ``phi = mdp.features("rbf50")`` (imitation's ``BasicRewardNet(hid_sizes=[256])``; torch's
  ``nn.Linear`` initialisation, drawn from a ``torch.Generator`` seeded per run);
- each iteration: soft VI at temperature 1 with discount ``mdp.gamma`` over the horizon H (the learner
  plans with the same discount: imitation's upstream discount bug is fixed, as in the authors' patch),
  the learner occupancy ``D_theta = sum_{t=0}^{H} gamma^t d_t`` with **H+1 terms** (imitation's
  ``mce_occupancy_measures``; the demonstration occupancy of the authors has H terms, the mismatch of
  ``metrics.md`` section 4.3 item 3, kept as the authors ran it), the loss
  ``(D_theta - D_demo) . r_theta`` and one Adam step (lr 0.01, torch's Adam formula);
- stop after the iteration where ``max|D_demo - D_theta| <= 1e-3`` or the gradient's L2 norm
  ``<= 1e-4``, at most 1000 iterations; the output is ``r_theta`` of that last iteration, computed
  before its optimizer step (the authors' ``predicted_r_np``).

Speed: :func:`fit_batch` trains B independent nets at once (weights (B, ...), per-run Adam state,
per-run stopping: a run that stopped is removed from the batch and its output frozen, so it is
what it would be alone). Soft VI and occupancy are matrix products over the batch without autograd;
the net's gradient is written out by hand. A run's numbers depend on its batch only through BLAS
rounding (rows of a matrix product; measured bit-identical on small sizes, <= 1e-13 on 169 x 676).
"""

from __future__ import annotations

import contextlib
import dataclasses
import warnings
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np
import torch

from threadpoolctl import threadpool_limits

from .. import _torch_adam
from ._mce_kernel import LearnerOccupancy, bias_relu, relu_grad

from ..mdp import TabularMDP
from ..progress import bar
from ..rollout import Trajectories
from .base import ObserverResult, check_occupancy, demo_occupancy

__all__ = ["BatchFit", "DEFAULTS", "batch_independent", "distinct_batches", "fit_batch", "fit_batch_info", "fit_many",
           "init_params", "observe", "torch_soft_occupancy"]

DTYPE = torch.float64
DEFAULTS: dict[str, Any] = {
    "lr": 0.01,
    "max_iter": 1000,
    "linf_eps": 1e-3,
    "grad_l2_eps": 1e-4,
    "hidden": 256,
    "features": "rbf50",
    "kernel": True,  # the compiled learner-occupancy kernel (False: torch products throughout)
}
FUSED_ADAM = True  # Adam as _torch_adam's compiled passes where they give torch's bits (False: torch ops)
FUSED_ELEMENTWISE = True  # the net's bias + ReLU and ReLU gradient as compiled passes (False: torch ops)
ADAM_BETAS = (0.9, 0.999)
ADAM_EPS = 1e-8
PARAM_NAMES = ("W1", "b1", "W2", "b2")  # W1 (B, Hd, F), b1 (B, Hd), W2 (B, 1, Hd), b2 (B, 1)


@dataclasses.dataclass(frozen=True)
class BatchFit:
    """Result of :func:`fit_batch_info` for B runs.

    rewards: recovered ``r_theta`` (B, S); n_iter: iterations run (B,); converged: stopping rule met
    (B,); linf: ``max|D_demo - D_theta|`` at the last iteration (B,); grad_norm: the gradient's L2 norm
    at the last iteration (B,).
    """

    rewards: np.ndarray
    n_iter: np.ndarray
    converged: np.ndarray
    linf: np.ndarray
    grad_norm: np.ndarray


# ---------------------------------------------------------------------------- net
def init_params(n_features: int, hidden: int, seeds: Sequence[int]) -> dict[str, torch.Tensor]:
    """``nn.Linear``-style initial weights of B nets, one ``torch.Generator(seed)`` each.

    Each bound is ``1/sqrt(fan_in)``; draws in the order W1, b1, W2, b2 (float64 uniforms).
    """
    out: dict[str, list[torch.Tensor]] = {k: [] for k in PARAM_NAMES}
    for seed in seeds:
        if isinstance(seed, bool) or int(seed) != seed or int(seed) < 0:
            raise ValueError(f"seeds: {seed!r} is not allowed; expected ints >= 0")
        g = torch.Generator().manual_seed(int(seed))
        for name, shape, fan_in in (
            ("W1", (hidden, n_features), n_features),
            ("b1", (hidden,), n_features),
            ("W2", (1, hidden), hidden),
            ("b2", (1,), hidden),
        ):
            bound = 1.0 / np.sqrt(fan_in)
            out[name].append((torch.rand(shape, generator=g, dtype=DTYPE) * 2.0 - 1.0) * bound)
    return {k: torch.stack(v) for k, v in out.items()}


def params_from_state_dicts(states: Sequence[Mapping[str, Any]]) -> dict[str, torch.Tensor]:
    """Batched params from imitation ``BasicRewardNet`` state dicts (``mlp.dense0`` / ``mlp.dense_final``)."""
    keys = {"W1": "mlp.dense0.weight", "b1": "mlp.dense0.bias", "W2": "mlp.dense_final.weight", "b2": "mlp.dense_final.bias"}
    try:
        return {k: torch.stack([torch.as_tensor(sd[v]).to(DTYPE) for sd in states]) for k, v in keys.items()}
    except KeyError as exc:
        raise ValueError(f"init: state dict lacks key {exc.args[0]!r}; expected BasicRewardNet keys {sorted(keys.values())}") from None


def _forward(p: dict[str, torch.Tensor], phi: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``(r (B, S), h (B, S, Hd))`` of the batched MLP on features ``phi`` (S, F); ``h`` the hidden ReLU
    output (``h > 0`` exactly where the pre-activation is)."""
    h = torch.matmul(phi, p["W1"].transpose(1, 2))
    if FUSED_ELEMENTWISE and _flat_ok(h) and _flat_ok(p["b1"]):  # the same values, one compiled pass
        bias_relu(h.numpy(), p["b1"].numpy())
    else:
        h.add_(p["b1"][:, None, :]).relu_()  # (B, S, Hd), in place: the same values as relu(pre)
    r = torch.bmm(h, p["W2"].transpose(1, 2))[..., 0] + p["b2"]  # (B, S)
    return r, h


def _forward_singletons(p: dict[str, torch.Tensor], phi: torch.Tensor, grp: np.ndarray, r: torch.Tensor,
                        h: torch.Tensor) -> None:
    """Overwrite (in place) ``r`` and ``h`` of each row that is the only running row of its group with a
    forward pass on that row alone: the bits a batch of one gets."""
    labels, counts = np.unique(grp, return_counts=True)
    for lab in labels[counts == 1]:
        i = int(np.flatnonzero(grp == lab)[0])
        ri, hi = _forward({k: x[i:i + 1] for k, x in p.items()}, phi)
        r[i] = ri[0]
        h[i] = hi[0]


def _backward(
    p: dict[str, torch.Tensor], phi: torch.Tensor, h: torch.Tensor, w: torch.Tensor
) -> dict[str, torch.Tensor]:
    """Gradient of ``sum_b w[b] . r_b`` w.r.t. each run's weights (``w`` (B, S) = dLoss/dr; ``h`` the
    hidden output of :func:`_forward`)."""
    g_W2 = torch.bmm(w[:, None, :], h)  # (B, 1, Hd)
    g_b2 = w.sum(dim=1, keepdim=True)  # (B, 1)
    if FUSED_ELEMENTWISE and all(_flat_ok(x) for x in (w, p["W2"], h)):  # the same values, one compiled pass
        d_pre = torch.empty_like(h)
        relu_grad(w.numpy(), p["W2"].numpy(), h.numpy(), d_pre.numpy())
    else:
        d_pre = w[:, :, None] * p["W2"]  # (B, S, Hd), then times the ReLU mask (1.0 / 0.0) in place
        d_pre.mul_(h > 0)
    g_W1 = torch.matmul(d_pre.transpose(1, 2), phi)  # (B, Hd, F)
    g_b1 = d_pre.sum(dim=1)  # (B, Hd)
    return {"W1": g_W1, "b1": g_b1, "W2": g_W2, "b2": g_b2}


# ----------------------------------------------------------- soft VI, occupancy
SPARSE_DENSITY = 0.25  # P with fewer non-zeros than this fraction is applied as CSR


def torch_soft_occupancy(
    P: torch.Tensor, start: torch.Tensor, r: torch.Tensor, gamma: float, horizon: int, *, terms: int | None = None
) -> torch.Tensor:
    """Learner state occupancy ``sum_{t<terms} gamma^t d_t`` (B, S) of the soft-optimal policy of ``r``.

    P: ``P[s, a, s2]`` (S, A, S); start (S,); r: state rewards (B, S) at temperature 1.
    Soft VI: ``Q[H-1] = r``, ``Q[t] = r + gamma P V[t+1]``, ``V[t] = logsumexp_a Q[t]``,
    ``pi_t = exp(Q[t] - V[t])``; ``d_0 = start``, ``d_{t+1} = sum_{s,a} d_t pi_t P``. ``terms`` is H+1
    (imitation's convention, the default) or H.
    """
    S, A, _ = P.shape
    B, H = r.shape[0], int(horizon)
    terms = H + 1 if terms is None else int(terms)
    Pf = P.reshape(S * A, S)  # Pf[s*A + a, s2] = P[s, a, s2]
    sparse = int(torch.count_nonzero(Pf)) < SPARSE_DENSITY * Pf.numel()  # grids: 3-4 successors per (s, a)
    if sparse:  # CSR products (about 3x faster than dense at Four Rooms' size)
        with warnings.catch_warnings():  # torch marks CSR "beta"; the products used here are tested
            warnings.simplefilter("ignore", UserWarning)
            Pf_csr, PT_csr = Pf.to_sparse_csr(), Pf.T.contiguous().to_sparse_csr()
    else:
        PT = Pf.T.contiguous()  # V @ PT -> sum_s2 P[s, a, s2] V[s2] at flat index s*A + a
    rA = r[:, :, None].expand(B, S, A).reshape(B, S * A)  # r(s) at flat index s*A + a
    Q = torch.empty((H, B, S * A), dtype=r.dtype)
    V = torch.empty((H, B, S), dtype=r.dtype)
    Qt, Vt = Q.unbind(0), V.unbind(0)
    Qt[H - 1].copy_(rA)
    torch.logsumexp(Qt[H - 1].view(B, S, A), dim=-1, out=Vt[H - 1])
    for t in range(H - 2, -1, -1):
        if sparse:  # Q[t] = r + gamma P V[t+1]
            torch.add(rA, (Pf_csr @ Vt[t + 1].T).T, alpha=gamma, out=Qt[t])
        else:
            torch.addmm(rA, Vt[t + 1], PT, alpha=gamma, out=Qt[t])
        torch.logsumexp(Qt[t].view(B, S, A), dim=-1, out=Vt[t])
    pi = torch.exp(Q.view(H, B, S, A) - V.view(H, B, S, 1))  # pi[t, b, s, a]
    D = torch.empty((terms, B, S), dtype=r.dtype)
    Dt, pit = D.unbind(0), pi.unbind(0)
    Dt[0].copy_(start.expand(B, S))
    for t in range(terms - 1):
        sa = (Dt[t][:, :, None] * pit[t]).view(B, S * A)
        if sparse:  # d_{t+1} = sum_{s,a} d_t(s) pi_t(a|s) P[s, a, .]
            Dt[t + 1].copy_((PT_csr @ sa.T).T)
        else:
            torch.mm(sa, Pf, out=Dt[t + 1])
    disc = gamma ** torch.arange(terms, dtype=r.dtype)
    return torch.einsum("t,tbs->bs", disc, D)


# ---------------------------------------------------------------------- training
@contextlib.contextmanager
def _fast_cpu() -> Iterator[None]:
    """One intra-op thread and subnormals flushed to zero inside the block (both restored after).

    The products here are small (S <= 169), so extra threads only contend with other processes.
    The RBF features of far-away centres (e.g. 1e-310) and Adam's second moments of their weights are
    subnormal, and subnormal arithmetic is ~10-50x slower on x86; flushing changes values only below
    2.2e-308. (torch has no getter for the flush flag; its default, off, is restored.)
    """
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)
        torch.set_num_threads(threads)


def _flat_ok(x: torch.Tensor) -> bool:
    """True where ``x.numpy().reshape(-1)`` is a view of ``x`` (contiguous float64), so in-place
    passes on it update the tensor."""
    return x.dtype == DTYPE and x.is_contiguous()


def _adam_step(
    p: dict[str, torch.Tensor], g: dict[str, torch.Tensor], m: dict[str, torch.Tensor], v: dict[str, torch.Tensor],
    step: int, lr: float,
) -> None:
    """torch.optim.Adam's single-tensor update (betas 0.9/0.999, eps 1e-8), in place, all runs.

    Where :func:`reward_privacy._torch_adam.available` (torch's FMA kernels), the moments and the update
    run as two compiled passes around ``torch.sqrt``: the same bits as torch's seven ops
    (``tests/observers/test_mce_paper.py``), about 3x faster (``FUSED_ADAM = False``: torch's ops)."""
    b1, b2 = ADAM_BETAS
    bc1 = 1.0 - b1**step
    bc2_sqrt = float(np.sqrt(1.0 - b2**step))
    step_size = lr / bc1
    if FUSED_ADAM and _torch_adam.available() and all(_flat_ok(d[k]) for d in (p, g, m, v) for k in PARAM_NAMES):
        for k in PARAM_NAMES:  # torch's bits in two compiled passes around torch.sqrt (_torch_adam)
            m_k, v_k = m[k].numpy().reshape(-1), v[k].numpy().reshape(-1)
            _torch_adam.adam_moments(g[k].numpy().reshape(-1), m_k, v_k, 1.0 - b1, b2, 1.0 - b2)
            root = torch.sqrt(v[k])
            _torch_adam.adam_update(p[k].numpy().reshape(-1), m_k, root.numpy().reshape(-1), bc2_sqrt, ADAM_EPS,
                                    -step_size)
        return
    for k in PARAM_NAMES:
        m[k].lerp_(g[k], 1.0 - b1)
        v[k].mul_(b2).addcmul_(g[k], g[k], value=1.0 - b2)
        denom = (v[k].sqrt() / bc2_sqrt).add_(ADAM_EPS)
        p[k].addcdiv_(m[k], denom, value=-step_size)


def _check_config(cfg: dict[str, Any]) -> None:
    unknown = sorted(set(cfg) - set(DEFAULTS))
    if unknown:
        raise ValueError(f"params: {unknown} unknown for mce_paper; allowed {sorted(DEFAULTS)}")
    if not cfg["lr"] > 0:
        raise ValueError(f"lr: {cfg['lr']!r}; must be > 0")
    if int(cfg["max_iter"]) != cfg["max_iter"] or cfg["max_iter"] < 1:
        raise ValueError(f"max_iter: {cfg['max_iter']!r}; must be an int >= 1")
    if int(cfg["hidden"]) != cfg["hidden"] or cfg["hidden"] < 1:
        raise ValueError(f"hidden: {cfg['hidden']!r}; must be an int >= 1")


def fit_batch_info(
    mdp: TabularMDP,
    state_occupancies: np.ndarray,
    seeds: Sequence[int],
    *,
    init: Mapping[str, Any] | None = None,
    progress: bool = False,
    groups: Sequence[int] | None = None,
    **params: Any,
) -> BatchFit:
    """Train B independent reward nets on demonstration occupancies (B, S); see the module docstring.

    ``seeds`` (B,) seed each run's initial weights; ``init`` (optional) gives the initial weights
    instead, as batched arrays ``W1 (B, Hd, F), b1 (B, Hd), W2 (B, 1, Hd), b2 (B, 1)``.
    ``params`` override :data:`DEFAULTS` (lr, max_iter, linf_eps, grad_l2_eps, hidden, features).
    ``progress`` shows a bar of the iterations on standard error (:func:`reward_privacy.progress.bar`).
    ``groups`` (B,) labels the runs of several batches trained together (:func:`fit_many`): a group left
    with one running run gets that run's reward from a forward pass of its own, as a call on the group
    alone would (torch's ``bmm`` rounds a batch of one differently; every other step is independent of
    the batch).
    """
    cfg = {**DEFAULTS, **params}
    _check_config(cfg)
    if mdp.horizon is None:
        raise ValueError(f"horizon: None for MDP {mdp.name!r}; MCE-IRL here is finite-horizon")
    demo = check_occupancy(mdp, state_occupancies, "state_occupancies")
    if demo.ndim != 2:
        raise ValueError(f"state_occupancies: shape {demo.shape} is not allowed; expected (B, {mdp.n_states})")
    B = demo.shape[0]
    seeds = list(seeds)
    if len(seeds) != B:
        raise ValueError(f"seeds: {len(seeds)} given for {B} occupancies; expected one seed per run")
    phi = torch.as_tensor(mdp.features(cfg["features"]), dtype=DTYPE)
    hidden = int(cfg["hidden"])
    if init is None:
        p = init_params(phi.shape[1], hidden, seeds)
    else:
        p = {k: torch.as_tensor(np.asarray(init[k]), dtype=DTYPE).clone() for k in PARAM_NAMES}
        want = {"W1": (B, hidden, phi.shape[1]), "b1": (B, hidden), "W2": (B, 1, hidden), "b2": (B, 1)}
        for k, shp in want.items():
            if tuple(p[k].shape) != shp:
                raise ValueError(f"init[{k!r}]: shape {tuple(p[k].shape)}; expected {shp}")
    m = {k: torch.zeros_like(x) for k, x in p.items()}
    v = {k: torch.zeros_like(x) for k, x in p.items()}
    if mdp.is_sparse and not cfg["kernel"]:
        raise ValueError(f"kernel: False for the sparse MDP {mdp.name!r}; the torch path needs a dense P "
                         "(S, A, S): use kernel=True (the default) or mdp.densified()")
    start = torch.as_tensor(np.array(mdp.start), dtype=DTYPE)
    demo_t = torch.as_tensor(demo, dtype=DTYPE)
    gamma, H = float(mdp.gamma), int(mdp.horizon)
    # The compiled kernel (the same recursions; 2.3x faster than torch on Four Rooms, 1.6x on dense P);
    # a sparse MDP hands it the CSR (S*A, S)
    if cfg["kernel"]:
        P = None
        kernel = LearnerOccupancy(mdp.transitions, mdp.start, gamma, H, n_actions=mdp.n_actions)
    else:
        P = torch.as_tensor(np.array(mdp.P), dtype=DTYPE)
        kernel = None

    out_r = np.zeros((B, mdp.n_states))
    n_iter = np.zeros(B, dtype=np.int64)
    converged = np.zeros(B, dtype=bool)
    linf_out = np.full(B, np.nan)
    gnorm_out = np.full(B, np.nan)
    idx = np.arange(B)  # original index of each row still in the batch
    pbar = bar(int(cfg["max_iter"]), f"MCE-IRL ({B} run{'s' * (B != 1)})", progress)
    with pbar, torch.inference_mode(), _fast_cpu(), threadpool_limits(1):
        grp = None if groups is None else np.asarray(groups)
        if grp is not None and grp.shape != (B,):
            raise ValueError(f"groups: shape {grp.shape}; expected ({B},), one label per run")
        for it in range(1, int(cfg["max_iter"]) + 1):
            r, h = _forward(p, phi)
            if grp is not None and idx.size > 1:
                _forward_singletons(p, phi, grp[idx], r, h)
            D = torch_soft_occupancy(P, start, r, gamma, H) if kernel is None else torch.from_numpy(kernel(r.numpy()))
            w = D - demo_t
            g = _backward(p, phi, h, w)
            _adam_step(p, g, m, v, it, float(cfg["lr"]))
            gn = torch.sqrt(sum((g[k] ** 2).flatten(1).sum(1) for k in PARAM_NAMES))
            linf = w.abs().max(dim=1).values
            stop = (linf <= cfg["linf_eps"]) | (gn <= cfg["grad_l2_eps"])
            last = it == int(cfg["max_iter"])
            done = stop.numpy() | last
            if progress:
                pbar.update(1)
            if done.any():
                rows = np.flatnonzero(done)
                out_r[idx[rows]] = r[rows].numpy()
                n_iter[idx[rows]] = it
                converged[idx[rows]] = stop.numpy()[rows]
                linf_out[idx[rows]] = linf[rows].numpy()
                gnorm_out[idx[rows]] = gn[rows].numpy()
                keep = torch.as_tensor(np.flatnonzero(~done))
                if keep.numel() == 0:
                    break
                if progress:
                    pbar.set_postfix_str(f"{keep.numel()} running")
                idx = idx[keep.numpy()]
                for d in (p, m, v, g):
                    for k in PARAM_NAMES:
                        d[k] = d[k][keep].contiguous()
                demo_t = demo_t[keep]
    return BatchFit(out_r, n_iter, converged, linf_out, gnorm_out)


def batch_independent(mdp: TabularMDP, **params: Any) -> bool:
    """True where a run's fit is the same, bit for bit, alone or among any batch mates: the compiled kernel
    on successor lists (grid worlds; no sum runs across runs), with torch's batched products, which round
    alike for every batch of two or more (tested on the paper's grid worlds up to 220 runs). A dense P's
    BLAS products, or the torch path, may round differently with the batch width."""
    cfg = {**DEFAULTS, **params}
    if not cfg["kernel"] or mdp.horizon is None:
        return False
    return not LearnerOccupancy(mdp.transitions, mdp.start, float(mdp.gamma), int(mdp.horizon),
                                n_actions=mdp.n_actions).dense


def _rows(fit: BatchFit, lo: int, hi: int) -> BatchFit:
    return BatchFit(fit.rewards[lo:hi], fit.n_iter[lo:hi], fit.converged[lo:hi], fit.linf[lo:hi],
                    fit.grad_norm[lo:hi])


def distinct_batches(occs: Sequence[np.ndarray], seeds: Sequence[Sequence[int]]) -> tuple[list[int], list[int]]:
    """``(first, of)``: the indices of the first batch of each distinct (occupancies bit for bit, seeds)
    pair, and for every batch j the position in ``first`` of the batch it repeats (or is)."""
    first: list[int] = []
    of: list[int] = []
    seen: dict[tuple, int] = {}
    for j, (o, sd) in enumerate(zip(occs, seeds)):
        key = (o.shape, o.tobytes(), tuple(int(x) for x in sd))
        if key not in seen:
            seen[key] = len(first)
            first.append(j)
        of.append(seen[key])
    return first, of


def fit_many(mdp: TabularMDP, state_occupancies: Sequence[np.ndarray], seeds: Sequence[Sequence[int]],
             **params: Any) -> list[BatchFit]:
    """:func:`fit_batch_info` of several batches (``state_occupancies[j]`` (B_j, S), ``seeds[j]`` (B_j,))
    on one MDP with the same ``params``: trained as one batch where :func:`batch_independent` (the same
    bits as one call per batch, fewer kernel passes per run: about 1.4x faster on Four Rooms), else one
    call per batch. A batch equal to an earlier one (the same occupancies bit for bit and the same seeds,
    e.g. IRL^max and IRL^random keeping the same cluster) is fitted once: the fit is a function of those
    and ``params`` alone, so its result is that of its own call (a copy)."""
    occs = [np.atleast_2d(np.asarray(o, dtype=np.float64)) for o in state_occupancies]
    if len(seeds) != len(occs):
        raise ValueError(f"seeds: {len(seeds)} batches given for {len(occs)} occupancy batches; expected one each")
    for j, (o, sd) in enumerate(zip(occs, seeds)):
        if len(sd) != o.shape[0]:
            raise ValueError(f"seeds[{j}]: {len(sd)} given for {o.shape[0]} occupancies; expected one seed per run")
    first, of = distinct_batches(occs, seeds)
    u_occs, u_seeds = [occs[j] for j in first], [seeds[j] for j in first]
    if len(u_occs) <= 1 or not batch_independent(mdp, **params):
        fits = [fit_batch_info(mdp, o, sd, **params) for o, sd in zip(u_occs, u_seeds)]
    else:
        labels = np.repeat(np.arange(len(u_occs)), [o.shape[0] for o in u_occs])
        fit = fit_batch_info(mdp, np.concatenate(u_occs), [int(x) for sd in u_seeds for x in sd], groups=labels,
                             **params)
        ends = np.cumsum([0] + [o.shape[0] for o in u_occs])
        fits = [_rows(fit, int(a), int(b)) for a, b in zip(ends[:-1], ends[1:])]
    return [fits[k] if j == first[k] else _copy(fits[k]) for j, k in enumerate(of)]


def _copy(fit: BatchFit) -> BatchFit:
    """A copy of ``fit`` sharing no memory with it."""
    return dataclasses.replace(fit, **{f.name: np.array(getattr(fit, f.name), copy=True)
                                       for f in dataclasses.fields(fit)})


def fit_batch(mdp: TabularMDP, state_occupancies: np.ndarray, seeds: Sequence[int], **params: Any) -> np.ndarray:
    """Recovered state rewards (B, S) of B independent runs (see :func:`fit_batch_info`)."""
    return fit_batch_info(mdp, state_occupancies, seeds, **params).rewards


def observe(
    mdp: TabularMDP,
    *,
    state_occupancy: np.ndarray | None = None,
    trajectories: Trajectories | None = None,
    seed: int = 0,
    progress: bool = False,
    **params: Any,
) -> ObserverResult:
    """One run on the true state occupancy (S,) or on trajectories (empirical, H+1 observations).

    ``progress``: a bar of the iterations on standard error.
    """
    demo = demo_occupancy(mdp, state_occupancy, trajectories, terms="H+1")
    fit = fit_batch_info(mdp, demo[None, :], [seed], progress=progress, **params)
    r = fit.rewards[0]
    return ObserverResult(
        "mce_paper",
        r,
        r.copy(),
        {"n_iter": int(fit.n_iter[0]), "converged": bool(fit.converged[0]), "linf": float(fit.linf[0]),
         "grad_norm": float(fit.grad_norm[0])},
    )
