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
  The training is written out by hand (forward, gradient, Adam; torch's kernels wherever the rounding
  is theirs) and gives the numbers of torch autograd + ``torch.optim.Adam`` (``_w1_once_torch``) bit
  for bit when that runs with one torch thread, 5-9x faster per step.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from . import _w1_kernels, solvers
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


# ---------------------------------------------------------------------------- W-1
def _w1_inputs(mdp: TabularMDP, action_encoding: bool) -> np.ndarray:
    """Net inputs: features (S, 50), or [features, one-hot action] per (s, a) flattened (S*A, 50+A)."""
    phi = mdp.features("rbf50")
    if not action_encoding:
        return phi
    S, A = mdp.n_states, mdp.n_actions
    feats = np.repeat(phi, A, axis=0)  # row s*A + a
    acts = np.tile(np.eye(A), (S, 1))
    return np.concatenate([feats, acts], axis=1)


def _w1_torch_net(n_in: int, seed: int, hidden: int | None) -> Any:
    """The initial spectral-norm torch net (float64, training mode) drawn from ``torch.manual_seed(seed)``."""
    import torch
    from torch import nn
    from torch.nn.utils.parametrizations import spectral_norm

    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        if hidden is None:
            return nn.Sequential(spectral_norm(nn.Linear(n_in, 1).double()))
        return nn.Sequential(
            spectral_norm(nn.Linear(n_in, hidden).double()),
            nn.ReLU(),
            spectral_norm(nn.Linear(hidden, 1).double()),
        )


def _to_sa(v: np.ndarray, S: int, A: int, action_encoding: bool) -> np.ndarray:
    """Net values (S*A,) or (S,) as a reward r[s, a] (S, A)."""
    return v.reshape(S, A).copy() if action_encoding else np.broadcast_to(v[:, None], (S, A)).copy()


def _w1_once_torch(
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
    """One W-1 generation with torch autograd + Adam (the reference for :func:`_w1_once`)."""
    import torch

    S, A = mdp.n_states, mdp.n_actions
    X = torch.as_tensor(_w1_inputs(mdp, action_encoding), dtype=torch.float64)
    with torch.random.fork_rng(devices=[]):
        net = _w1_torch_net(X.shape[1], seed, hidden)
        opt = torch.optim.Adam(net.parameters(), lr=lr, foreach=True)  # same numbers as the default, faster

        def reward_t() -> torch.Tensor:
            v = net(X)[:, 0]
            return norm * v / torch.clamp(torch.linalg.vector_norm(v), min=1e-12)

        e_minus = float("nan")
        for _ in range(n_outer):
            with torch.no_grad():
                r_now = _to_sa(reward_t().numpy(), S, A, action_encoding)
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
            r_final = _to_sa(reward_t().numpy(), S, A, action_encoding)
    e_final = _true_return(mdp, _rho_opt(mdp, r_final))
    return r_final, e_minus, e_final


def _aligned(*shape: int) -> np.ndarray:
    """An uninitialised float64 array whose data starts on a 64-byte boundary, as torch's CPU
    allocator's (so that BLAS kernels see the same alignment as on the torch path)."""
    n = int(np.prod(shape))
    raw = np.empty(n + 8)
    off = (-raw.ctypes.data % 64) // 8
    return raw[off:off + n].reshape(shape)


class _SNLinear:
    """A spectral-norm linear layer ``y[n, o] = sum_i x[n, i] W_sn[o, i] + b[o]``, ``W_sn = W / sigma``,
    by hand with torch's training-mode semantics and autograd's backward formulas (float64).

    W: (O, I), the parametrization's ``original``; b: (O,); u: (O,), v: (I,): the power-iteration
    buffers; N: the number of input rows. ``W``, ``b`` (and the gradients ``gW``, ``gb``) are views
    into the caller's flat parameter (gradient) buffers, given with the initial values copied in.
    Every :meth:`forward` does one power iteration in place (``u = normalize(W v)``, then
    ``v = normalize(W^T u)``, ``eps = 1e-12``) and ``sigma = u . (W v)``, as
    ``torch.nn.utils.parametrizations.spectral_norm`` does in training mode.

    Bit-for-bit reproduction of autograd: the reductions and BLAS products (whose summation order is
    the library's) go through the torch kernels autograd calls; single IEEE operations (+, -, *, /,
    max), which round the same everywhere, are done in numpy, and so are the products with one term
    per entry when O == 1 (``W^T u``, ``u . (W v)``, ``dy W_sn``; there ``u = Wv / |Wv| = +-1``, as
    ``sqrt(x^2) == |x|`` exactly away from under/overflow). Every array ``a`` has a torch view
    ``t_a`` of the same memory, made once.
    """

    def __init__(self, W: np.ndarray, b: np.ndarray, gW: np.ndarray, gb: np.ndarray, u: np.ndarray,
                 v: np.ndarray, N: int) -> None:
        import torch

        t = torch.from_numpy
        O, I = W.shape
        self.O = O
        self.W, self.b, self.gW = W, b, gW
        self.u, self.v = _aligned(O), _aligned(I)
        self.u[:], self.v[:] = u, v
        self.Wv, self.WTu = _aligned(O), _aligned(I)  # W v, W^T u
        self.W_sn, self.y, self.gy = _aligned(O, I), _aligned(N, O), _aligned(N, O)
        self.G, self.tmp = _aligned(O, I), _aligned(O, I)  # dL/dW_sn, scratch
        self.sc = np.zeros(4)  # torch's scalar results: ||W v||, ||W^T u||, sigma, sum
        self.t_W, self.t_b, self.t_u, self.t_v = t(W), t(b), t(self.u), t(self.v)
        self.t_WT, self.t_gb = self.t_W.t(), t(gb).view(1, O)
        self.t_Wv, self.t_WTu, self.t_W_sn, self.t_y = t(self.Wv), t(self.WTu), t(self.W_sn), t(self.y)
        self.t_W_snT = self.t_W_sn.t()
        self.t_gy, self.t_G, self.t_tmp = t(self.gy), t(self.G), t(self.tmp)
        self.t_gyT = self.t_gy.t()
        t_sc = t(self.sc)
        self.t_sc0, self.t_sc1, self.t_sc2, self.t_sc3 = t_sc[0:1], t_sc[1:2], t_sc[2], t_sc[3:4].view(1, 1)
        self.sigma = 1.0

    def forward(self, t_x: Any) -> np.ndarray:
        """``y`` (N, O) of the input ``t_x`` (N, I) (a tensor); advances u, v, sets sigma and ``W_sn``."""
        import torch

        mv, norm2, sc = torch.mv, torch.linalg.vector_norm, self.sc
        mv(self.t_W, self.t_v, out=self.t_Wv)  # u = F.normalize(W v)
        x = float(self.Wv[0])
        if self.O == 1 and 1e-12 <= abs(x) < 1e150:  # ||(x,)|| = sqrt(x * x) = |x| > eps
            self.u[0] = x / abs(x)
            np.multiply(self.W[0], self.u[0], out=self.WTu)  # mv(W^T, u): one term per entry
        else:
            norm2(self.t_Wv, 2, [0], True, out=self.t_sc0)
            np.divide(self.Wv, max(sc[0], 1e-12), out=self.u)
            mv(self.t_WT, self.t_u, out=self.t_WTu)
        norm2(self.t_WTu, 2, [0], True, out=self.t_sc1)  # v = F.normalize(W^T u)
        np.divide(self.WTu, max(sc[1], 1e-12), out=self.v)
        mv(self.t_W, self.t_v, out=self.t_Wv)
        if self.O == 1:
            self.sigma = float(self.u[0] * self.Wv[0])
        else:
            torch.vdot(self.t_u, self.t_Wv, out=self.t_sc2)
            self.sigma = float(sc[2])
        np.divide(self.W, self.sigma, out=self.W_sn)
        torch.addmm(self.t_b, t_x, self.t_W_snT, out=self.t_y)  # F.linear(x, W_sn, b)
        return self.y

    def backward(self, t_x: Any, gx: np.ndarray | None, t_gx: Any | None) -> None:
        """dL/dW into ``gW``, dL/db into ``gb`` and, if ``gx`` (N, I) is given, dL/dx into it (``t_gx``
        its torch view), from ``gy`` = dL/dy (N, O) (to be filled first) and the input ``t_x`` (N, I)
        of the last forward.

        Autograd's formulas for addmm, ``W / sigma`` and ``sigma = vdot(u, mv(W, v))`` (u, v constants):
        ``G = gy^T x``, ``g_sigma = sum(-G * (W_sn / sigma))``, ``dW = G / sigma + (g_sigma u) v^T``,
        ``db = sum_n gy[n]``, ``dx = gy W_sn``."""
        import torch

        torch.sum(self.t_gy, [0], keepdim=True, out=self.t_gb)
        torch.mm(self.t_gyT, t_x, out=self.t_G)
        if gx is not None:
            if self.O == 1:
                np.multiply(self.gy, self.W_sn, out=gx)
            else:
                torch.mm(self.t_gy, self.t_W_sn, out=t_gx)
        _w1_kernels.sn_weighted_g(self.W_sn, self.sigma, self.G, self.tmp)  # (W_sn / sigma) * G
        torch.sum(self.t_tmp, [0, 1], keepdim=True, out=self.t_sc3)
        g_sigma = -float(self.sc[3])  # sum(-a) == -sum(a) exactly
        # gW = G / sigma + ger(g_sigma u, v)
        _w1_kernels.sn_weight_grad(self.G, self.sigma, g_sigma, self.u, self.v, self.tmp, self.gW)


@contextlib.contextmanager
def _one_torch_thread() -> Iterator[None]:
    """Torch intra-op parallelism off for the block (restored after; process-wide while it lasts).

    The W-1 products are tiny: with more threads each waits on the OpenMP pool, which on a machine
    busy with other jobs costs milliseconds per call. One thread also fixes the summation order of
    the BLAS products, which for some shapes depends on the thread count (e.g. ``dy^T h``, (1, 280)
    by (280, 32)): the results are those of the torch path run with one thread (as the pipeline's
    jobs, OMP_NUM_THREADS=1, run it)."""
    import torch

    n = torch.get_num_threads()
    if n != 1:
        torch.set_num_threads(1)
    try:
        yield
    finally:
        if n != 1:
            torch.set_num_threads(n)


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
    """One W-1 generation; returns (r- (S, A), E- of the last pass, E- of the final reward).

    The torch net is built for its initial draws only; the forward pass (spectral norm in training
    mode), the gradient of ``loss = -sum_n d[n] R[n]`` and Adam are done by hand (:class:`_SNLinear`),
    giving the numbers of :func:`_w1_once_torch` (bit for bit, with one torch thread) without the
    per-call overhead of autograd, the parametrization and the optimizer.
    """
    import torch

    from . import _torch_adam

    S, A = mdp.n_states, mdp.n_actions
    X = np.ascontiguousarray(_w1_inputs(mdp, action_encoding), dtype=np.float64)  # (N, F), as torch.as_tensor
    N = X.shape[0]
    modules = [m for m in _w1_torch_net(X.shape[1], seed, hidden) if hasattr(m, "parametrizations")]
    # (W, b, u, v) per layer: the parametrization's original weight and the power-iteration buffers
    init = [(par.original.detach().numpy(), m.bias.detach().numpy(), par[0]._u.numpy(), par[0]._v.numpy())
            for m in modules for par in [m.parametrizations.weight]]
    # Flat buffers (theta: [W_0, b_0, W_1, b_1, ...], each block 64-byte aligned): Adam is elementwise,
    # and torch's elementwise kernels give the same bits for an entry wherever it sits, so one tensor
    # stands for the parameter list (the padding between blocks stays 0: its gradient is 0).
    starts, pos = [], 0
    for W0, b0, _, _ in init:
        for arr in (W0, b0):
            starts.append(pos)
            pos += -(-arr.size // 8) * 8
    theta, grad = _aligned(pos), _aligned(pos)
    theta.fill(0.0)
    grad.fill(0.0)
    layers, k = [], 0
    for W0, b0, u0, v0 in init:
        views = []
        for arr in (W0, b0):
            sl = slice(starts[k], starts[k] + arr.size)
            theta[sl] = arr.reshape(-1)
            views += [theta[sl].reshape(arr.shape), grad[sl].reshape(arr.shape)]
            k += 1
        layers.append(_SNLinear(views[0], views[2], views[1], views[3], u0, v0, N))
    del modules, init
    t_theta, t_grad = torch.from_numpy(theta), torch.from_numpy(grad)
    exp_avg, exp_avg_sq = torch.zeros_like(t_theta), torch.zeros_like(t_theta)  # Adam's state
    denom = torch.empty_like(t_theta)
    m_np, v_np, denom_np = exp_avg.numpy(), exp_avg_sq.numpy(), denom.numpy()
    fused = _torch_adam.available()
    # Layer inputs: X, then the ReLU outputs h (N, hidden); gh[k]: dL/dh[k], before the ReLU mask.
    ins = [X] + [_aligned(N, lay.W.shape[1]) for lay in layers[1:]]
    t_ins = [torch.from_numpy(a) for a in ins]
    gh = [None] + [_aligned(*a.shape) for a in ins[1:]]
    t_gh = [None] + [torch.from_numpy(a) for a in gh[1:]]
    out = layers[-1]
    t_y0, y0, gy0 = out.t_y[:, 0], out.y[:, 0], out.gy[:, 0]  # the net's output column (net(X)[:, 0])
    sc = np.zeros(2)  # torch's scalar results: ||y||, dL/dc
    t_sc = torch.from_numpy(sc)
    t_nrm, t_gc = t_sc[0], t_sc[1:2]
    c_buf = _aligned(N)
    t_c_buf = torch.from_numpy(c_buf)
    n_layers = len(layers)
    beta1, beta2, eps = 0.9, 0.999, 1e-8

    def forward() -> float:
        """Run the net (advancing the power iterations); returns ||y|| (y = ``y0``)."""
        for k in range(n_layers):
            y = layers[k].forward(t_ins[k])
            if k + 1 < n_layers:
                np.maximum(y, 0.0, out=ins[k + 1])
        torch.linalg.vector_norm(t_y0, out=t_nrm)
        return float(sc[0])

    def reward_sa() -> np.ndarray:
        n_y = forward()
        return _to_sa(norm * y0 / max(n_y, 1e-12), S, A, action_encoding)

    e_minus = float("nan")
    step = 0
    with torch.no_grad(), _one_torch_thread():
        for _ in range(n_outer):
            x = _rho_opt(mdp, reward_sa())
            e_minus = _true_return(mdp, x)
            diff = x - x_star  # (S, A)
            d = np.ascontiguousarray(diff.reshape(-1) if action_encoding else diff.sum(axis=1))
            neg_d = -d  # dL/dR
            for _ in range(n_inner):
                n_y = forward()
                # R = num / c, num = norm * y, c = clamp(||y||, min=1e-12), dL/dR = -d; autograd's
                # formulas: dL/dc = sum(d * ((num / c) / c)), dL/dy = norm * (-d / c) + dL/dc * y / ||y||
                c = max(n_y, 1e-12)
                _w1_kernels.loss_scale_terms(d, y0, norm, c, c_buf)  # d * ((norm * y / c) / c)
                torch.sum(t_c_buf, [0], keepdim=True, out=t_gc)
                g_n = float(sc[1]) if n_y >= 1e-12 else 0.0  # clamp's gradient
                # gy = (-d / c) * norm + g_n * y / ||y|| (vector_norm's gradient is 0 at 0)
                _w1_kernels.loss_grad(neg_d, y0, norm, c, g_n, n_y, gy0)
                for k in range(n_layers - 1, -1, -1):
                    layers[k].backward(t_ins[k], gh[k], t_gh[k])
                    if k > 0:  # through the ReLU whose output is ins[k]: threshold_backward
                        g_prev = layers[k - 1].gy
                        g_prev.fill(0.0)
                        np.copyto(g_prev, gh[k], where=ins[k] > 0.0)
                # torch.optim.Adam (foreach; no weight decay, not amsgrad) on the flat buffers
                step += 1
                bc1, bc2 = 1 - beta1 ** float(step), 1 - beta2 ** float(step)
                if fused:  # the same bits in two compiled passes (reward_privacy._torch_adam)
                    _torch_adam.adam_moments(grad, m_np, v_np, 1 - beta1, beta2, 1 - beta2)
                    torch.sqrt(exp_avg_sq, out=denom)
                    _torch_adam.adam_update(theta, m_np, denom_np, bc2**0.5, eps, (lr / bc1) * -1)
                    continue
                exp_avg.lerp_(t_grad, 1 - beta1)
                exp_avg_sq.mul_(beta2)
                exp_avg_sq.addcmul_(t_grad, t_grad, value=1 - beta2)
                torch.sqrt(exp_avg_sq, out=denom)
                denom.div_(bc2**0.5)
                denom.add_(eps)
                t_theta.addcdiv_(exp_avg, denom, value=(lr / bc1) * -1)
        r_final = reward_sa()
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
