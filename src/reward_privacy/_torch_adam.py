"""torch's CPU Adam arithmetic, fused into two compiled passes with the same bits (the W-1 trainer's,
``mce_paper``'s and, in float32, the batched DQN's Adam).

``torch.optim.Adam``'s single-tensor update (no weight decay, not amsgrad) is, per entry,
``m <- lerp(m, g, 1 - beta1)``, ``v <- v * beta2 + (1 - beta2) * g * g``,
``p <- p + (-lr / bc1) * m / (sqrt(v) / sqrt(bc2) + eps)``. On a torch build whose CPU kernels run
with FMA (capability AVX2 or AVX512) the elementwise kernels round as

- ``lerp_(g, w)`` with ``w < 0.5``: ``fma(w, g - m, m)`` (vectorised and tail loops alike);
- ``addcmul_(g, g, value=c)``: ``fma(c * g, g, v)``;
- ``addcdiv_(m, d, value=c)``: ``p + (c * m) / d``; ``mul_``, ``div_``, ``add_`` by a scalar: one IEEE op;

(``tests/planners/test_torch_adam.py`` checks each against torch on this machine, in float64 and in
float32, where torch casts each scalar to float32 once). ``torch.sqrt`` is not IEEE-rounded on AVX512
(in float32 about 17% of normal inputs come out 1 ulp from the IEEE root, subnormal inputs get the
IEEE root; float64 differs too), so the square root stays a torch call between the two passes.
:func:`available` is False on other builds; callers then keep torch's ops.
"""

from __future__ import annotations

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = ["adam_moments", "adam_moments32", "adam_update", "adam_update32", "available", "fma"]


@intrinsic
def fma(typingctx, a, b, c):  # noqa: ARG001  (numba's intrinsic signature)
    """``a * b + c`` with one rounding (LLVM's ``llvm.fma``) on three float64 or three float32 values."""
    if not (a == b == c and a in (types.float64, types.float32)):
        return None
    sig = a(a, b, c)

    def codegen(context, builder, signature, args):
        t = context.get_value_type(signature.return_type)
        fn = builder.module.declare_intrinsic("llvm.fma", [t], ir.FunctionType(t, [t, t, t]))
        return builder.call(fn, args)

    return sig, codegen


@numba.njit(cache=True, error_model="numpy")
def adam_moments(g, m, v, w1, b2, w2):  # pragma: no cover (compiled)
    """In place over flat (n,) arrays: ``m.lerp_(g, w1)``, then ``v.mul_(b2).addcmul_(g, g, value=w2)``.
    The scalars must have the arrays' float type (:func:`adam_moments32` casts them for float32)."""
    for i in range(g.shape[0]):
        gi = g[i]
        m[i] = fma(w1, gi - m[i], m[i])
        v[i] = fma(w2 * gi, gi, v[i] * b2)


@numba.njit(cache=True, error_model="numpy")
def adam_update(p, m, root_v, bc2_sqrt, eps, neg_step):  # pragma: no cover (compiled)
    """In place over flat (n,) arrays: ``p.addcdiv_(m, root_v / bc2_sqrt + eps, value=neg_step)``
    (``root_v`` = ``torch.sqrt(v)``; scalars of the arrays' float type)."""
    for i in range(p.shape[0]):
        p[i] = p[i] + (neg_step * m[i]) / (root_v[i] / bc2_sqrt + eps)


def adam_moments32(g, m, v, w1: float, b2: float, w2: float) -> None:
    """:func:`adam_moments` on float32 arrays, as torch's float32 kernels round: each scalar is cast to
    float32 once and every operation rounds to float32."""
    adam_moments(g, m, v, np.float32(w1), np.float32(b2), np.float32(w2))


def adam_update32(p, m, root_v, bc2_sqrt: float, eps: float, neg_step: float) -> None:
    """:func:`adam_update` on float32 arrays (each scalar cast to float32 once, float32 operations)."""
    adam_update(p, m, root_v, np.float32(bc2_sqrt), np.float32(eps), np.float32(neg_step))


def available() -> bool:
    """True where torch's CPU kernels use FMA (capability AVX2 or AVX512), i.e. where the fused passes
    give torch's bits."""
    import torch

    return torch.backends.cpu.get_cpu_capability() in ("AVX2", "AVX512")
