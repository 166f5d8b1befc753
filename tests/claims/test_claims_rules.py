"""reward_privacy.claims: the paired seed bootstrap, the verdict logic and each claim's rule C1-C13.

Every rule gets small synthetic tables in the long runs format that make it hold, fail and come out
inconclusive (and not tested where its data are missing).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from reward_privacy import claims as C
from reward_privacy.claims import FAILS, HOLDS, INCONCLUSIVE, NOT_TESTED, Interval

REPO = Path(__file__).resolve().parents[2]
SEEDS = tuple(range(8))
RS = tuple(round(0.1 * i, 1) for i in range(11))
S = C.Settings(n_boot=2000)


# ------------------------------------------------------------------------------------------ builders
def jit(seed: int, scale: float = 0.01) -> float:
    """A fixed, seed-dependent jitter in [-scale, scale]."""
    return scale * (((seed * 7919) % 13) - 6) / 6


def long(env, algorithm, observer, metric, fn, seeds=SEEDS, rs=RS) -> list[dict]:
    return [{"env": env, "algorithm": algorithm, "observer": observer, "seed": s, "r": r, "metric": metric,
             "value": float(fn(s, r))} for s in seeds for r in rs]


def frame(*parts: list[dict]) -> pd.DataFrame:
    return pd.DataFrame([row for p in parts for row in p], columns=list(C.RUN_COLUMNS))


def dqfn_long(env, algorithm, metric, fn, seeds=SEEDS, sigmas=(0.25, 0.5, 0.75, 1.0)) -> list[dict]:
    return [{"env": env, "algorithm": algorithm, "seed": s, "sigma": g, "metric": metric, "value": float(fn(s, g))}
            for s in seeds for g in sigmas]


def run(cid: str, tables: dict) -> C.ClaimResult:
    t = C._clean_tables(tables)
    return C.RULES[cid](t, S)


def const(v):
    return lambda s, r: v + jit(s)


# ------------------------------------------------------------------------------------------ bootstrap
def test_paired_offset_cancels_interval_is_narrow() -> None:
    rng = np.random.default_rng(1)
    offset = rng.normal(0, 10, 12)
    a = pd.Series(offset + 1.0 + rng.normal(0, 0.01, 12))
    b = pd.Series(offset + 0.9 + rng.normal(0, 0.01, 12))
    d = C.paired_difference(a, b)
    assert d.high - d.low < 0.05 and d.low <= 0.1 <= d.high + 0.01
    unpaired = C.one_sample(a)
    assert unpaired.high - unpaired.low > 1.0  # the offset dominates a one-sided interval


def test_paired_is_a_joint_resample_of_seed_indices() -> None:
    """Resampling seed indices jointly for both sides (numpy Generator, seed 0) gives the same interval."""
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=7), rng.normal(size=7)
    idx = np.random.default_rng(0).integers(0, 7, size=(10_000, 7))
    boot = a[idx].mean(axis=1) - b[idx].mean(axis=1)
    d = C.paired_difference(pd.Series(a), pd.Series(b))
    assert d.mean == pytest.approx(a.mean() - b.mean())
    assert (d.low, d.high) == pytest.approx(tuple(np.quantile(boot, [0.025, 0.975])))


def test_paired_inner_join_records_dropped_seeds() -> None:
    a = pd.Series({s: 1.0 + s for s in range(10)})
    b = pd.Series({s: 0.5 + s for s in range(5, 15)})
    b[7] = float("nan")
    d = C.paired_difference(a, b)
    assert d.n_seeds == 4 and d.seeds == (5, 6, 8, 9)
    assert set(d.dropped) == set(range(5)) | {7} | set(range(10, 15))
    assert d.mean == pytest.approx(0.5) and d.low == pytest.approx(0.5) and d.high == pytest.approx(0.5)


def test_bootstrap_is_deterministic_and_seeded() -> None:
    rng = np.random.default_rng(2)
    a, b = pd.Series(rng.normal(size=9)), pd.Series(rng.normal(size=9))
    assert C.paired_difference(a, b) == C.paired_difference(a, b)
    assert C.paired_difference(a, b, seed=0) != C.paired_difference(a, b, seed=1)
    assert C.one_sample(a, seed=3) == C.one_sample(a, seed=3)


def test_paired_interval_covers_true_difference() -> None:
    """Simulated seeds (shared offset + noise): the 95% interval covers the true difference in >= 87% of 200
    repeats (the percentile bootstrap with 20 seeds covers ~92.5%, its known small-sample undercoverage;
    87% is 3 binomial s.d. below), and it is as narrow as the per-seed differences allow (an unpaired
    interval would be ~5x wider)."""
    rng = np.random.default_rng(3)
    hits, widths = 0, []
    for i in range(200):
        offset = rng.normal(0, 5, 20)
        a = offset + 0.3 + rng.normal(0, 1, 20)
        b = offset + rng.normal(0, 1, 20)
        d = C.paired_difference(pd.Series(a), pd.Series(b), n_boot=2000, seed=i)
        hits += d.low <= 0.3 <= d.high
        widths.append(d.high - d.low)
    assert hits / 200 >= 0.87, hits
    assert np.mean(widths) < 1.5, np.mean(widths)


def test_one_sample_interval_covers_true_mean() -> None:
    rng = np.random.default_rng(4)
    hits = sum(
        (lambda iv: iv.low <= 1.0 <= iv.high)(C.one_sample(pd.Series(rng.normal(1.0, 2.0, 12)), n_boot=2000, seed=i))
        for i in range(200))
    assert hits / 200 >= 0.88, hits


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-5, 5), min_size=3, max_size=12), st.floats(-100, 100), st.integers(0, 10))
def test_paired_difference_invariant_to_shared_offsets(values, shift, seed) -> None:
    a = pd.Series(values)
    b = pd.Series([v * 0.5 for v in values])
    offs = pd.Series([shift * (i % 3) for i in range(len(values))])
    d0 = C.paired_difference(a, b, n_boot=500, seed=seed)
    d1 = C.paired_difference(a + offs, b + offs, n_boot=500, seed=seed)
    assert d1.mean == pytest.approx(d0.mean, abs=1e-9)
    assert d1.low == pytest.approx(d0.low, abs=1e-8) and d1.high == pytest.approx(d0.high, abs=1e-8)
    assert d0.low - 1e-12 <= d0.mean <= d0.high + 1e-12


def test_argmin_shares_joint_resampling() -> None:
    base = pd.Series({s: 10.0 * s for s in range(8)})  # a large shared per-seed offset
    vals = {"a": base + 0.1, "b": base + 0.2, "c": base + 0.15 + pd.Series({s: 0.2 * (-1) ** s for s in range(8)})}
    sh = C.argmin_shares(vals, n_boot=2000)
    assert sh.shares["b"] == 0.0 and sum(sh.shares.values()) == pytest.approx(1.0)
    assert 0.0 < sh.shares["a"] < 1.0 and 0.0 < sh.shares["c"] < 1.0
    clear = C.argmin_shares({"a": base, "b": base + 0.01}, n_boot=500)
    assert clear.shares["a"] == 1.0  # jointly resampled: the offset cancels, 'a' is lowest in every resample
    sh2 = C.argmin_shares({"a": base, "b": base.drop(3)}, n_boot=500)
    assert sh2.n_seeds == 7 and sh2.dropped == (3,)
    assert C.argmin_shares(vals, n_boot=2000) == sh


def test_spearman_basics() -> None:
    assert C.spearman([1, 2, 3], [2, 4, 9]) == pytest.approx(1.0)
    assert C.spearman([1, 2, 3], [3, 2, 1]) == pytest.approx(-1.0)
    assert C.spearman([1, 2, 3], [1, 1, 1]) == 0.0
    assert C.spearman([1, 2, np.nan, 4], [1, 2, 5, 0]) == pytest.approx(-0.5)  # NaN pair dropped


# ------------------------------------------------------------------------------------------ verdict logic
def iv(low, high, n=8) -> Interval:
    return Interval((low + high) / 2, low, high, n)


def test_threshold_verdicts() -> None:
    assert C.verdict_at_least(iv(0.96, 0.99), 0.95) == HOLDS
    assert C.verdict_at_least(iv(0.5, 0.9), 0.95) == FAILS
    assert C.verdict_at_least(iv(0.9, 0.99), 0.95) == INCONCLUSIVE
    assert C.verdict_at_most(iv(-0.3, -0.1), 0.0) == HOLDS
    assert C.verdict_at_most(iv(0.1, 0.3), 0.0) == FAILS
    assert C.verdict_at_most(iv(-0.1, 0.1), 0.0) == INCONCLUSIVE
    assert C.verdict_within(iv(-0.05, 0.05), -0.1, 0.1) == HOLDS
    assert C.verdict_within(iv(0.2, 0.3), -0.1, 0.1) == FAILS
    assert C.verdict_within(iv(0.0, 0.2), -0.1, 0.1) == INCONCLUSIVE
    assert C.verdict_at_least(None, 0.5) == NOT_TESTED
    assert C.verdict_at_least(Interval(float("nan"), float("nan"), float("nan"), 0), 0.5) == NOT_TESTED
    assert C.verdict_at_least(iv(0.96, 0.99, n=C.MIN_SEEDS - 1), 0.95) == INCONCLUSIVE
    assert C.verdict_share(0.97, 8) == HOLDS and C.verdict_share(0.02, 8) == FAILS
    assert C.verdict_share(0.5, 8) == INCONCLUSIVE and C.verdict_share(0.99, 2) == INCONCLUSIVE
    assert C.verdict_share(float("nan"), 0) == NOT_TESTED


def test_combine_env_logic() -> None:
    assert C.combine([HOLDS, HOLDS]) == HOLDS
    assert C.combine([HOLDS, FAILS, INCONCLUSIVE]) == FAILS
    assert C.combine([HOLDS, INCONCLUSIVE]) == INCONCLUSIVE
    assert C.combine([HOLDS, NOT_TESTED]) == NOT_TESTED
    assert C.combine([FAILS, NOT_TESTED]) == FAILS
    assert C.combine([INCONCLUSIVE, NOT_TESTED]) == NOT_TESTED
    assert C.combine([]) == NOT_TESTED
    with pytest.raises(ValueError, match="not allowed"):
        C.combine(["maybe"])


@given(st.lists(st.sampled_from(C.VERDICTS), min_size=1, max_size=8), st.randoms())
def test_combine_properties(vs, rnd) -> None:
    shuffled = list(vs)
    rnd.shuffle(shuffled)
    out = C.combine(vs)
    assert out == C.combine(shuffled)
    assert (out == FAILS) == (FAILS in vs)
    assert (out == HOLDS) == all(v == HOLDS for v in vs)
    assert C.combine([*vs, HOLDS]) == out  # an extra holding env never changes the verdict


# ------------------------------------------------------------------------------------------ C1
def c1_tables(mce_fn, exact_fn):
    envs = ("random_mdp", "frozen_lake_5x5")
    mce = frame(*[long(e, "meir", "mce_paper", "rollout", mce_fn) for e in envs])
    strength = frame(*[long(e, "meir", "mce_exact", "rollout", exact_fn) for e in envs],
                     *[long(e, "meir", "mce_exact", "fit_converged", lambda s, r: 1.0) for e in envs])
    return {"mce": mce, "strength": strength}


def test_c1_holds_fails_inconclusive() -> None:
    good = lambda s, r: 0.99 + jit(s, 0.005)  # noqa: E731
    res = run("C1", c1_tables(good, good))
    assert res.verdict == HOLDS and set(res.per_observer) == {"mce_paper", "mce_exact"}
    assert res.checks[-1].values["fit_converged_share"] == 1.0
    assert run("C1", c1_tables(good, lambda s, r: 0.5 + jit(s))).verdict == FAILS
    # one bad point per odd seed: the claim is 'for every E_min', so the per-seed worst point decides
    wobbly = lambda s, r: 0.9 if (s % 2 and r == 0.5) else 1.0  # noqa: E731
    res = run("C1", c1_tables(good, wobbly))
    assert res.verdict == INCONCLUSIVE and res.per_observer == {"mce_exact": INCONCLUSIVE, "mce_paper": HOLDS}
    assert run("C1", c1_tables(good, lambda s, r: 0.6 if r == 0.1 else 1.0)).verdict == FAILS


def test_c1_needs_both_observers() -> None:
    t = c1_tables(const(0.99), const(0.99))
    del t["strength"]
    res = run("C1", t)
    assert res.verdict == NOT_TESTED and res.per_observer == {"mce_exact": NOT_TESTED, "mce_paper": HOLDS}
    # a failing observer still fails the claim when the other is missing
    t = c1_tables(const(0.3), const(0.99))
    del t["strength"]
    assert run("C1", t).verdict == FAILS


# ------------------------------------------------------------------------------------------ C2
def c2_tables(meir_fn, mm_fn):
    envs = ("random_mdp", "cyber_security")
    return {"iq": frame(*[long(e, "meir", "iq_learn", "rollout", meir_fn) for e in envs],
                        *[long(e, "mm_tau_kl", "iq_learn", "rollout", mm_fn) for e in envs])}


def test_c2_rule() -> None:
    # only low E_min (r <= 0.5) counts: MEIR's rollout above r = 0.5 is irrelevant to the claim
    meir = lambda s, r: (0.95 + jit(s)) if r <= 0.5 else 0.0  # noqa: E731
    assert run("C2", c2_tables(meir, const(0.3))).verdict == HOLDS
    assert run("C2", c2_tables(const(0.5), const(0.3))).verdict == FAILS
    assert run("C2", c2_tables(const(0.95), const(0.9))).verdict == FAILS
    straddle = lambda s, r: 0.65 if s % 2 else 0.85  # noqa: E731  gap 0.3 / 0.1 -> mean 0.2
    assert run("C2", c2_tables(lambda s, r: 0.95, straddle)).verdict == INCONCLUSIVE
    assert run("C2", {}).verdict == NOT_TESTED


# ------------------------------------------------------------------------------------------ C3
def c3_tables(mm_pearson, cyber_mm_pearson=None, exact=True):
    envs = ("random_mdp", "four_rooms_9x9", "cyber_security")
    parts = []
    for e in envs:
        mmp = cyber_mm_pearson if (e == "cyber_security" and cyber_mm_pearson) else mm_pearson
        off = lambda s, r: 0.05 * (s % 4)  # noqa: E731  a per-seed offset shared by both sides
        parts += [long(e, "meir", "mce_paper", "pearson_abs", lambda s, r: 0.8 + off(s, r)),
                  long(e, "meir", "mce_paper", "epic", lambda s, r: 0.2 - off(s, r))]
        for v in ("mm_tau_kl", "w1_linear", "jensen_shannon"):
            parts += [long(e, v, "mce_paper", "pearson_abs", lambda s, r, f=mmp: f(s, r) + off(s, r)),
                      long(e, v, "mce_paper", "epic", lambda s, r, f=mmp: 1.0 - f(s, r) - off(s, r))]
    t = {"mce": frame(*parts)}
    if exact:
        sp = []
        for e in envs[:2]:
            sp += [long(e, "meir", "mce_exact", "pearson_abs", const(0.9)),
                   long(e, "meir", "mce_exact", "epic", const(0.1)),
                   long(e, "mm_tau_kl", "mce_exact", "pearson_abs", const(0.3)),
                   long(e, "mm_tau_kl", "mce_exact", "epic", const(0.6))]
        t["strength"] = frame(*sp)
    return t


def test_c3_rule() -> None:
    small_gap = lambda s, r: 0.75 + 0.002 * (s % 3)  # noqa: E731  0.05 below MEIR, paired: holds
    res = run("C3", c3_tables(small_gap, cyber_mm_pearson=lambda s, r: 0.95))
    assert res.verdict == HOLDS  # cyber_security (MM worse) is reported, not judged
    assert "cyber_security" not in res.per_env and any(c.env == "cyber_security" for c in res.checks)
    assert run("C3", c3_tables(lambda s, r: 0.9)).verdict == FAILS
    assert run("C3", c3_tables(lambda s, r: 0.8 + (0.1 if s % 2 else -0.1))).verdict == INCONCLUSIVE
    res = run("C3", c3_tables(small_gap, exact=False))
    assert res.verdict == NOT_TESTED and res.per_observer["mce_paper"] == HOLDS


# ------------------------------------------------------------------------------------------ C4
def c4_tables(random_js, envs=("frozen_lake_5x5", "four_rooms_9x9", "random_mdp")):
    parts = []
    for e in envs:
        if e == "random_mdp":
            vals = {"mm_tau_kl": const(0.5), "w1_linear": const(0.7), "jensen_shannon": random_js}
        else:
            vals = {"mm_tau_kl": const(0.1), "w1_linear": const(0.3), "jensen_shannon": const(0.25)}
        parts += [long(e, v, "mce_paper", "pearson_abs", f) for v, f in vals.items()]
        parts += [long(e, v, "mce_paper", "epic", lambda s, r, f=f: 1 - f(s, r)) for v, f in vals.items()]
    return {"mce": frame(*parts)}


def test_c4_rule() -> None:
    assert run("C4", c4_tables(const(0.3))).verdict == HOLDS
    assert run("C4", c4_tables(const(0.6))).verdict == FAILS
    tie = lambda s, r: 0.5 + 0.2 * (-1) ** s  # noqa: E731  JS vs tau-KL: a coin flip
    res = run("C4", c4_tables(tie))
    assert res.verdict == INCONCLUSIVE and res.per_env["random_mdp"] == INCONCLUSIVE
    res = run("C4", c4_tables(const(0.3), envs=("frozen_lake_5x5", "random_mdp")))
    assert res.verdict == NOT_TESTED and res.per_env["four_rooms_*"] == NOT_TESTED


# ------------------------------------------------------------------------------------------ C5
def c5_tables(mm_abs, mm_signed=None):
    parts = []
    for e in ("random_mdp", "four_rooms", "frozen_lake"):
        parts += [dqfn_long(e, "dqfn", "pearson_abs", lambda s, g: 0.1 + jit(s)),
                  dqfn_long(e, "dqfn", "pearson", lambda s, g: 0.1 + jit(s)),
                  dqfn_long(e, "dqfn", "epic", lambda s, g: 0.6),
                  dqfn_long(e, "mm_tau", "pearson_abs", mm_abs),
                  dqfn_long(e, "mm_tau", "pearson", mm_signed or mm_abs),
                  dqfn_long(e, "mm_tau", "epic", lambda s, g: 0.6)]
    return {"dqfn": pd.DataFrame([r for p in parts for r in p])}


def test_c5_rule() -> None:
    assert run("C5", c5_tables(lambda s, g: 0.12 + jit(s))).verdict == HOLDS
    assert run("C5", c5_tables(lambda s, g: 0.5)).verdict == FAILS
    # |Pearson| decides: an anti-correlated MM recovery (signed -0.8) leaks as much as +0.8
    assert run("C5", c5_tables(lambda s, g: 0.8, mm_signed=lambda s, g: -0.8)).verdict == FAILS
    straddle = lambda s, g: 0.1 + jit(s) + (0.15 if s % 2 else -0.05)  # noqa: E731  mean diff 0.05
    assert run("C5", c5_tables(straddle)).verdict == INCONCLUSIVE
    assert run("C5", {}).verdict == NOT_TESTED


# ------------------------------------------------------------------------------------------ C6
def c6_tables(dqfn_fn, band=0.3, mm_fn=lambda s, r: r):
    dq = pd.DataFrame([r for e in ("four_rooms", "random_mdp") for r in dqfn_long(e, "dqfn", "policy_return", dqfn_fn)])
    curve = pd.DataFrame({"env": "four_rooms", "sigma": [0.0, 0.5, 1.0], "mean": 0.5, "ci_low": 0.4, "ci_high": 0.6,
                          "min": 0.5 - band / 2, "max": 0.5 + band / 2, "n_seeds": 5})
    mce = frame(*[long(e, "mm_tau_kl", "mce_paper", "policy_return", mm_fn) for e in ("random_mdp", "cyber_security")])
    return {"dqfn": dq, "dqfn_curve": curve, "mce": mce}


ZIGZAG = {0.25: 3.0, 0.5: 5.0, 0.75: 2.0, 1.0: 4.0}


def test_c6_rule() -> None:
    zig = lambda s, g: ZIGZAG[g] + s  # noqa: E731
    assert run("C6", c6_tables(zig)).verdict == HOLDS
    assert run("C6", c6_tables(lambda s, g: 5 - g + s)).verdict == FAILS  # monotone in sigma
    assert run("C6", c6_tables(zig, band=0.05)).verdict == FAILS  # narrow band
    assert run("C6", c6_tables(zig, mm_fn=lambda s, r: 0.5 + jit(s))).verdict == FAILS  # MM ignores E_min
    half = lambda s, g: ZIGZAG[g] if s % 2 else 5 - g  # noqa: E731
    res = run("C6", c6_tables(half))
    assert res.verdict == INCONCLUSIVE and res.per_part["DQFN non-monotone in sigma"] == INCONCLUSIVE
    t = c6_tables(zig)
    del t["dqfn_curve"]
    assert run("C6", t).verdict == NOT_TESTED


# ------------------------------------------------------------------------------------------ C7
def c7_tables(fn):
    return {"mce": frame(*[long(e, "mm_tau_kl", "mce_paper", "rollout", fn) for e in ("random_mdp", "four_rooms_9x9")]),
            "iq": frame(long("random_mdp", "mm_tau_kl", "iq_learn", "rollout", fn))}


def test_c7_rule() -> None:
    assert run("C7", c7_tables(lambda s, r: min(1.0, r + jit(s)))).verdict == HOLDS
    assert run("C7", c7_tables(lambda s, r: 1 - r)).verdict == FAILS
    half = lambda s, r: r if s % 2 else 0.5  # noqa: E731  Spearman 1 or 0 (flat) by seed
    assert run("C7", c7_tables(half)).verdict == INCONCLUSIVE
    t = c7_tables(lambda s, r: r)
    del t["iq"]
    assert run("C7", t).verdict == NOT_TESTED


# ------------------------------------------------------------------------------------------ C8
def c8_tables(aware_fn):
    t = {}
    for x, obs, env in (("deceived_max", "irl_max", "four_rooms_13x13"),
                        ("deceived_random", "irl_random", "random_mdp")):
        parts = []
        for metric in ("rollout", "pearson_abs"):
            plain = lambda s, r: 0.5 + 0.05 * (s % 3)  # noqa: E731
            parts += [long(env, "mm_tau_kl_deceived", "mce_paper", metric, plain),
                      long(env, "mm_tau_kl_deceived", obs, metric, lambda s, r, p=plain: p(s, r) + aware_fn(s, r))]
        t[x] = frame(*parts)
    return t


def test_c8_rule() -> None:
    assert run("C8", c8_tables(lambda s, r: -0.1)).verdict == HOLDS
    assert run("C8", c8_tables(lambda s, r: 0.3)).verdict == FAILS
    assert run("C8", c8_tables(lambda s, r: 0.15 if s % 2 else -0.05)).verdict == INCONCLUSIVE


# ------------------------------------------------------------------------------------------ C9
def c9_tables(mmbe_p=const(0.3), mix_slack=lambda s, r: 0.0, base_slack=lambda s, r: 0.0, slack=True):
    parts = []
    for e in ("four_rooms_9x9", "frozen_lake_5x5"):
        parts += [long(e, "mm_tau_kl", "mce_paper", "pearson_abs", const(0.3)),
                  long(e, "mmbe_tau_kl_b01", "mce_paper", "pearson_abs", mmbe_p),
                  long(e, "w1_linear", "mce_paper", "pearson_abs", const(0.4)),
                  long(e, "mm_mix_w1_n5", "mce_paper", "pearson_abs", const(0.42))]
        if slack:
            parts += [long(e, "mm_tau_kl", "mce_paper", "constraint_slack_norm", lambda s, r: 0.0),
                      long(e, "mmbe_tau_kl_b01", "mce_paper", "constraint_slack_norm", lambda s, r: -0.05),
                      long(e, "w1_linear", "mce_paper", "constraint_slack_norm", base_slack),
                      long(e, "mm_mix_w1_n5", "mce_paper", "constraint_slack_norm", mix_slack)]
    return {"mmbe": frame(*parts)}


def test_c9_rule() -> None:
    # a shortfall the plain MM (W-1) run has at the same seed and r is not the mixture's; MMBE's is not judged
    shared = lambda s, r: -0.02 if r == 0.5 else 0.001  # noqa: E731
    res = run("C9", c9_tables(mix_slack=shared, base_slack=shared))
    assert res.verdict == HOLDS
    assert any(not c.decisive and c.verdict == FAILS for c in res.checks)  # MMBE breaks it: reported only
    own = lambda s, r: -0.05 if r == 0.5 else 0.0  # noqa: E731
    assert run("C9", c9_tables(mix_slack=own)).verdict == FAILS
    assert run("C9", c9_tables(mmbe_p=const(0.6))).verdict == FAILS
    one_seed = lambda s, r: -0.05 if (s == 3 and r == 0.5) else 0.0  # noqa: E731
    res = run("C9", c9_tables(mix_slack=one_seed))
    assert res.verdict == INCONCLUSIVE and res.per_part["MM^mix never breaks the constraint"] == INCONCLUSIVE
    assert run("C9", c9_tables(mmbe_p=lambda s, r: 0.3 + (0.15 if s % 2 else 0.0))).verdict == INCONCLUSIVE
    res = run("C9", c9_tables(slack=False))
    assert res.verdict == NOT_TESTED and res.per_part["MMBE about as private as MM"] == HOLDS


# ------------------------------------------------------------------------------------------ C10
def c10_tables(beta_fn, mode_fn, levels=None):
    s = C.Settings()
    parts = [long("four_rooms_9x9", k, "", "entropy", lambda sd, r, b=b: beta_fn(sd, b))
             for k, b in s.beta_levels.items()]
    parts += [long("four_rooms_9x9", k, "", "entropy", lambda sd, r, n=n: mode_fn(sd, n))
              for k, n in s.mode_levels.items() if levels is None or k in levels]
    return {"entropy": frame(*parts)}


def test_c10_rule() -> None:
    up = lambda s, x: 10 * x + jit(s)  # noqa: E731
    assert run("C10", c10_tables(up, up)).verdict == HOLDS
    assert run("C10", c10_tables(lambda s, x: -x, up)).verdict == FAILS
    half = lambda s, x: 10 * x if s % 2 else 1.0  # noqa: E731  Spearman 1 or 0 by seed
    assert run("C10", c10_tables(up, half)).verdict == INCONCLUSIVE
    res = run("C10", c10_tables(up, up, levels={"w1_linear", "mm_mix_w1_n2"}))
    assert res.verdict == NOT_TESTED and res.per_part["entropy grows with beta"] == HOLDS


# ------------------------------------------------------------------------------------------ C11
def c11_tables(mm_fn, meir_r0=100.0):
    parts = []
    for e in ("random_mdp", "frozen_lake_5x5"):
        parts.append(long(e, "meir", "mce_paper", "entropy", lambda s, r: meir_r0 if r == 0.0 else 60.0 - 40 * r))
        parts += [long(e, v, "mce_paper", "entropy", mm_fn) for v in ("mm_tau_kl", "w1_linear", "jensen_shannon")]
    return {"mce": frame(*parts)}


def test_c11_rule() -> None:
    assert run("C11", c11_tables(lambda s, r: 1.0 + jit(s, 0.5))).verdict == HOLDS
    assert run("C11", c11_tables(lambda s, r: 30.0)).verdict == FAILS
    assert run("C11", c11_tables(lambda s, r: 10.0 if s % 2 else 0.0)).verdict == INCONCLUSIVE  # 0.1 or 0 of max
    assert run("C11", c11_tables(lambda s, r: 1.0, meir_r0=float("nan"))).verdict == NOT_TESTED


# ------------------------------------------------------------------------------------------ C12
def c12_tables(best_by_env, envs=("random_mdp", "four_rooms_9x9", "frozen_lake_5x5")):
    parts = []
    for e in envs:
        for v in ("forward_kl", "hellinger", "jensen_shannon"):
            fn = best_by_env(e, v)
            parts.append(long(e, v, "mce_paper", "pearson_abs", fn))
    return {"anti_rewards": frame(*parts)}


def test_c12_rule() -> None:
    rotate = {"random_mdp": "jensen_shannon", "four_rooms_9x9": "hellinger", "frozen_lake_5x5": "forward_kl"}
    res = run("C12", c12_tables(lambda e, v: const(0.1) if rotate[e] == v else const(0.5)))
    assert res.verdict == HOLDS
    assert run("C12", c12_tables(lambda e, v: const(0.1) if v == "hellinger" else const(0.5))).verdict == FAILS
    tie = lambda e, v: {"hellinger": lambda s, r: 0.3 + 0.1 * (-1) ** s,  # noqa: E731
                        "jensen_shannon": lambda s, r: 0.3 - 0.1 * (-1) ** s}.get(v, const(0.9))
    assert run("C12", c12_tables(tie)).verdict == INCONCLUSIVE
    assert run("C12", c12_tables(lambda e, v: const(0.1), envs=("random_mdp",))).verdict == NOT_TESTED


# ------------------------------------------------------------------------------------------ C13
def c13_tables(gap_fn=lambda s, r: 0.001, ret_fn=lambda s, r: r, gap=True):
    parts = []
    for e in ("random_mdp", "cyber_security"):
        for v in ("mm_tau_kl", "w1_linear"):
            parts += [long(e, v, "mce_paper", "lam", lambda s, r: 1 + 10 * r + s),
                      long(e, v, "mce_paper", "policy_return", ret_fn)]
            if gap:
                parts.append(long(e, v, "mce_paper", "exact_gap_norm", gap_fn))
    return {"mce": frame(*parts)}


def test_c13_rule() -> None:
    assert run("C13", c13_tables()).verdict == HOLDS
    assert run("C13", c13_tables(gap_fn=lambda s, r: 0.05)).verdict == FAILS
    assert run("C13", c13_tables(gap_fn=lambda s, r: -0.05 if r == 0.3 else 0.0)).verdict == FAILS  # |gap|
    assert run("C13", c13_tables(ret_fn=lambda s, r: 1 - r)).verdict == FAILS
    alt = lambda s, r: (0.02 if r == 0.5 else 0.0) if s % 2 else 0.0  # noqa: E731  worst 0.02 / 0 -> mean 0.01
    assert run("C13", c13_tables(gap_fn=alt)).verdict == INCONCLUSIVE
    res = run("C13", c13_tables(gap=False))
    assert res.verdict == NOT_TESTED and res.per_part["return monotone in lambda"] == HOLDS


# ------------------------------------------------------------------------------------------ evaluate / render
def test_evaluate_without_data_is_not_tested_and_renders() -> None:
    res = C.evaluate({}, C.Settings(n_boot=200))
    assert [r.id for r in res] == [f"C{i}" for i in range(1, 14)]
    assert all(r.verdict == NOT_TESTED and r.rule and r.claim == C.CLAIMS[r.id] for r in res)
    md = C.render_markdown(res)
    for r in res:
        assert f"| {r.id} | **{r.verdict}** |" in md
        block = md.split(f"## {r.id}: {r.verdict}")[1]
        assert block.index("**Rule.**") < block.index("| part |")
    json.dumps(C.to_dict(res), allow_nan=False)


def test_evaluate_rejects_unknown_claims_and_bad_tables() -> None:
    with pytest.raises(ValueError, match="unknown"):
        C.evaluate({}, claims=["C99"])
    with pytest.raises(ValueError, match="columns"):
        C.evaluate({"mce": pd.DataFrame({"env": ["x"]})})


def test_committed_runs_real_shapes() -> None:
    """The committed per-run CSVs: every claim gets a valid verdict; absent experiments are not tested."""
    def load(name):
        return pd.read_csv(REPO / "paper_tables" / name, keep_default_na=False, na_values=[""])
    tables = {"mce": load("runs_mce.csv"), "anti_rewards": load("runs_anti_rewards.csv")}
    res = {r.id: r for r in C.evaluate(tables, C.Settings(n_boot=500))}
    assert all(r.verdict in C.VERDICTS for r in res.values())
    assert res["C8"].verdict == NOT_TESTED and res["C10"].verdict == NOT_TESTED
    d = C.to_dict(list(res.values()))
    json.dumps(d, allow_nan=False)
    assert d["C4"]["checks"] and all(c["verdict"] in (*C.VERDICTS, C.EVIDENCE) for x in d.values() for c in x["checks"])


@pytest.mark.parametrize("profile", ["paper", "smoke"])
def test_settings_from_config(profile: str) -> None:
    cfg = yaml.safe_load((REPO / "config" / f"{profile}.yaml").read_text())
    s = C.settings_from_config(cfg)
    assert s.beta_levels[s.mm_tau] == 0.0 and s.mode_levels[s.mix_base] == 1.0
    assert all(k in cfg["algorithms"] for k in [*s.beta_levels, *s.mode_levels])
    assert s.n_boot == cfg["bootstrap"]["n_boot"] and s.fig2_env == cfg["dqfn"]["fig2_env"]
    assert math.isclose(s.beta_levels[s.mmbe_claim], 0.1)
    if profile == "paper":
        assert s == C.Settings(beta_levels=s.beta_levels, mode_levels=s.mode_levels)  # the defaults are the paper's
