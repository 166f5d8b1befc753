"""The fused Adam passes (``reward_privacy._torch_adam``) give torch's CPU bits.

torch's ``lerp_`` and ``addcmul_`` round with a fused multiply-add on FMA builds and ``torch.sqrt``
is not IEEE-rounded under AVX512 (both pinned below), which is why a plain numpy Adam differs.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from reward_privacy import _torch_adam

pytestmark = pytest.mark.skipif(not _torch_adam.available(), reason="torch CPU kernels without FMA")

B1, B2 = 0.9, 0.999


@pytest.mark.parametrize("n", [1, 5, 13, 16, 31, 64, 257, 12800])
def test_moments_and_update_equal_torch_ops(n, rng):
    g = rng.normal(size=n) * rng.exponential(1.0, n)
    m, v, p = rng.normal(size=n) * 0.1, rng.random(n) * 0.1, rng.normal(size=n)
    tg, tm, tv, tp = (torch.tensor(x) for x in (g, m, v, p))
    for step in range(1, 4):
        bc1, bc2 = 1 - B1**step, 1 - B2**step
        tm.lerp_(tg, 1 - B1)
        tv.mul_(B2).addcmul_(tg, tg, value=1 - B2)
        root = torch.sqrt(tv)
        tp.addcdiv_(tm, (root / bc2**0.5).add_(1e-8), value=-0.1 / bc1)
        _torch_adam.adam_moments(g, m, v, 1 - B1, B2, 1 - B2)
        _torch_adam.adam_update(p, m, torch.sqrt(torch.from_numpy(v)).numpy(), bc2**0.5, 1e-8, -0.1 / bc1)
        assert np.array_equal(m, tm.numpy()) and np.array_equal(v, tv.numpy()) and np.array_equal(p, tp.numpy())


def test_torch_lerp_and_addcmul_use_fma(rng):
    s, e = rng.normal(size=4096), rng.normal(size=4096) * 10
    lerp = torch.tensor(s).lerp_(torch.tensor(e), 0.1).numpy()
    assert not np.array_equal(lerp, s + 0.1 * (e - s))  # torch: fma(w, e - s, s), one rounding
    cmul = torch.tensor(s).addcmul_(torch.tensor(e), torch.tensor(e), value=1e-3).numpy()
    assert not np.array_equal(cmul, s + 1e-3 * e * e)


@pytest.mark.parametrize("n", [1, 13, 31, 257, 53788])
def test_float32_moments_and_update_equal_torch_ops(n, rng):
    """The float32 passes (the DQN Adam) against torch's float32 ops, with gradients over 27 orders of
    magnitude so that some second moments are subnormal (no flush to zero)."""
    draw = lambda: (rng.normal(size=n) * 10.0 ** rng.integers(-25, 2, n)).astype(np.float32)  # noqa: E731
    m, p = (rng.normal(size=n) * 0.1).astype(np.float32), rng.normal(size=n).astype(np.float32)
    v = (rng.random(n) * 0.1 * 10.0 ** rng.integers(-40, 0, n)).astype(np.float32)
    tm, tv, tp = (torch.tensor(x) for x in (m, v, p))
    for step in range(1, 6):
        g = draw()
        bc1, bc2 = 1 - B1 ** float(step), 1 - B2 ** float(step)
        tg = torch.tensor(g)
        tm.lerp_(tg, 1 - B1)
        tv.mul_(B2).addcmul_(tg, tg, value=1 - B2)
        tp.addcdiv_(tm, torch.sqrt(tv).div_(bc2**0.5).add_(1e-8), value=-(1e-4 / bc1))
        _torch_adam.adam_moments32(g, m, v, 1 - B1, B2, 1 - B2)
        _torch_adam.adam_update32(p, m, torch.sqrt(torch.from_numpy(v)).numpy(), bc2**0.5, 1e-8, -(1e-4 / bc1))
        assert np.array_equal(m, tm.numpy()) and np.array_equal(v, tv.numpy()) and np.array_equal(p, tp.numpy())
    if n > 10000:
        assert np.any((v > 0) & (v < np.finfo(np.float32).tiny))


def test_torch_float32_sqrt_is_off_ieee_on_normal_inputs(rng):
    """Pins why the square root stays torch's: on this build's AVX512 kernels torch's float32 sqrt is
    1 ulp from the IEEE root on a share of normal inputs (17% on the AMD EPYC that made the committed
    tables); on subnormal inputs it is the IEEE root."""
    if torch.backends.cpu.get_cpu_capability() != "AVX512":
        pytest.skip("measured on torch's AVX512 kernels")
    x = rng.uniform(1e-8, 1.0, 10**5).astype(np.float32)
    got = torch.sqrt(torch.from_numpy(x)).numpy()
    off = got != np.sqrt(x)
    assert 0.05 < off.mean() < 0.5
    assert np.abs(got.view(np.int32).astype(np.int64) - np.sqrt(x).view(np.int32)).max() == 1
    sub = np.arange(1, 2**23, 8, dtype=np.uint32).view(np.float32)
    assert np.array_equal(torch.sqrt(torch.from_numpy(sub)).numpy(), np.sqrt(sub))
