"""torch's CPU Adam arithmetic, fused into two compiled passes with the same bits (the W-1 trainer's Adam).

``torch.optim.Adam``'s single-tensor update (no weight decay, not amsgrad) is, per entry,
``m <- lerp(m, g, 1 - beta1)``, ``v <- v * beta2 + (1 - beta2) * g * g``,
``p <- p + (-lr / bc1) * m / (sqrt(v) / sqrt(bc2) + eps)``. On a torch build whose CPU kernels run
with FMA (capability AVX2 or AVX512) the elementwise kernels round as

- ``lerp_(g, w)`` with ``w < 0.5``: ``fma(w, g - m, m)`` (vectorised and tail loops alike);
- ``addcmul_(g, g, value=c)``: ``fma(c * g, g, v)``;
- ``addcdiv_(m, d, value=c)``: ``p + (c * m) / d``; ``mul_``, ``div_``, ``add_`` by a scalar: one IEEE op;

(``tests/observers/test_torch_adam.py`` checks each against torch on this machine). ``torch.sqrt`` is
not IEEE-rounded on AVX512 (SLEEF), so the square root stays a torch call between the two passes.
:func:`available` is False on other builds; callers then keep torch's ops.
"""

from __future__ import annotations

import numba
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = ["adam_moments", "adam_update", "available", "fma"]


@intrinsic
def fma(typingctx, a, b, c):  # noqa: ARG001  (numba's intrinsic signature)
    """``a * b + c`` with one rounding (LLVM's ``llvm.fma.f64``), float64 only."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


@numba.njit(cache=True, error_model="numpy")
def adam_moments(g, m, v, w1, b2, w2):  # pragma: no cover (compiled)
    """In place over flat (n,) arrays: ``m.lerp_(g, w1)``, then ``v.mul_(b2).addcmul_(g, g, value=w2)``."""
    for i in range(g.shape[0]):
        gi = g[i]
        m[i] = fma(w1, gi - m[i], m[i])
        v[i] = fma(w2 * gi, gi, v[i] * b2)


@numba.njit(cache=True, error_model="numpy")
def adam_update(p, m, root_v, bc2_sqrt, eps, neg_step):  # pragma: no cover (compiled)
    """In place over flat (n,) arrays: ``p.addcdiv_(m, root_v / bc2_sqrt + eps, value=neg_step)``
    (``root_v`` = ``torch.sqrt(v)``)."""
    for i in range(p.shape[0]):
        p[i] = p[i] + (neg_step * m[i]) / (root_v[i] / bc2_sqrt + eps)


def available() -> bool:
    """True where torch's CPU kernels use FMA (capability AVX2 or AVX512), i.e. where the fused passes
    give torch's bits."""
    import torch

    return torch.backends.cpu.get_cpu_capability() in ("AVX2", "AVX512")
