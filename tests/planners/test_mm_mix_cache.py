"""MM^mix's mode cache: a call that shares modes with an earlier one (mode i of a seed is the same for every
n_modes > i) reuses them and returns the bits of a call without the cache; other inputs never hit."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy import planners
from reward_privacy.planners import SeedSkipped
from tests.conftest import random_tabular_mdp

CHEAP_W1 = dict(n_outer=3, n_inner=10)


def _setup(seed):
    mdp = random_tabular_mdp(np.random.default_rng(seed))
    ref = planners.reference(mdp)
    return mdp, ref, planners.constraint_grid(ref, [0.2, 0.5, 0.9])


def _mix(mdp, ref, e, n, seed=11, cache=None, **kw):
    return planners.plan_grid(mdp, "mm_mix", e, ref=ref, n_modes=n, seed=seed, anti_params=CHEAP_W1,
                              mode_cache=cache, **kw)


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert x.policy.tobytes() == y.policy.tobytes()
        assert x.state_action_occupancy.tobytes() == y.state_action_occupancy.tobytes()
        assert x.lam == y.lam and x.expected_return == y.expected_return and x.entropy == y.entropy
        assert x.diagnostics == y.diagnostics


@pytest.fixture
def counted(monkeypatch):
    """Counts the W-1 anti-rewards MM^mix builds."""
    calls = []
    make = planners._anti.make

    def counting(name, *a, **k):
        calls.append(name)
        return make(name, *a, **k)

    monkeypatch.setattr(planners._anti, "make", counting)
    return calls


def test_cached_modes_give_the_uncached_bits(counted):
    mdp, ref, e = _setup(3)
    plain = {n: _mix(mdp, ref, e, n) for n in (2, 3)}
    assert len(counted) == 5
    cache: dict = {}
    got2 = _mix(mdp, ref, e, 2, cache=cache)
    got3 = _mix(mdp, ref, e, 3, cache=cache)
    assert len(counted) == 5 + 3  # the 3-mode call built mode 2 only
    _same(got2, plain[2])
    _same(got3, plain[3])
    assert len(cache) == 6  # anti-reward and points of modes 0, 1, 2


def test_cache_hits_are_copies(counted):
    mdp, ref, e = _setup(3)
    cache: dict = {}
    first = _mix(mdp, ref, e, 2, cache=cache)
    first[0].modes[0].diagnostics["e_minus"] = -1.0
    first[0].modes[0].state_action_occupancy[...] = 0.0
    again = _mix(mdp, ref, e, 2, cache=cache)
    _same(again, _mix(mdp, ref, e, 2))


def test_other_inputs_do_not_hit(counted):
    mdp, ref, e = _setup(3)
    cache: dict = {}
    _mix(mdp, ref, e, 2, cache=cache)
    n = len(counted)
    _mix(mdp, ref, e, 2, seed=12, cache=cache)  # another seed
    _mix(mdp, ref, e[:2], 2, cache=cache)  # another grid
    _mix(mdp, ref, e, 2, cache=cache, enforce_constraint=False)  # another option
    other, oref, oe = _setup(4)
    _mix(other, oref, oe, 2, cache=cache)  # another MDP
    assert len(counted) - n == 2 * 4
    assert len(cache) == 4 * 5


def test_a_skipped_mode_is_skipped_again(counted, monkeypatch):
    mdp, ref, e = _setup(3)
    check = planners.check_anti_reward

    def fail_mode_1(ref_, anti, seed, skip_check="pi_star"):
        if str(seed).endswith("(mode 1)"):
            raise SeedSkipped(f"seed {seed}: made to fail")
        return check(ref_, anti, seed, skip_check)

    monkeypatch.setattr(planners, "check_anti_reward", fail_mode_1)
    cache: dict = {}
    with pytest.raises(SeedSkipped, match="mode 1"):
        _mix(mdp, ref, e, 2, cache=cache)
    n = len(counted)
    with pytest.raises(SeedSkipped, match="mode 1"):
        _mix(mdp, ref, e, 3, cache=cache)
    assert len(counted) == n  # modes 0 and 1 came from the cache; mode 2 was never reached
