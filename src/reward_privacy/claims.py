"""The paper's claims C1-C13 decided by fixed, pre-registered rules over the per-run tables.

Tables in, verdicts out (no planners, no observers). ``evaluate(tables)`` takes the long per-run tables
``{experiment}_runs.csv`` (columns ``env, algorithm, observer, seed, r, metric, value``), DQFN's
``dqfn_runs.csv`` (``env, algorithm, seed, sigma, metric, value``) and Figure 2's ``dqfn_noise_curve.csv``
(``env, sigma, mean, ci_low, ci_high, min, max, n_seeds``), keyed by experiment name, ``"dqfn"`` and
``"dqfn_curve"``; it returns one ``ClaimResult`` per claim. ``render_markdown`` / ``to_dict`` write them.

How a verdict is reached (the same machinery for every claim):

- per-seed values: by default the mean over the constraint grid ``r >= R_MIN`` of one seed's runs (the
  paper's aggregation); a claim about a curve uses one statistic per seed of that seed's curve (a rank
  correlation, a slope, a worst point);
- an interval: the 95% percentile bootstrap over seeds (``N_BOOT`` resamples, ``numpy`` Generator from an
  explicit seed). Two sides are compared on the seeds both have (inner join; the dropped seeds are
  recorded) and the seed indices are resampled jointly, so a per-seed offset shared by both sides cancels;
- a three-valued verdict against a threshold written here as a constant: ``holds`` when the interval lies
  on the claim's side, ``fails`` when it lies on the other side, ``inconclusive`` when it straddles the
  threshold (or fewer than ``MIN_SEEDS`` seeds are left), ``not tested`` when the data are missing;
- combination: a claim over several environments, observers or parts holds if every part holds, fails if
  any tested part fails; otherwise it is ``not tested`` when some part it names has no data, else
  ``inconclusive``.

Thresholds are module constants; each one's docstring says why it has that value. None was chosen by
looking at the replication's numbers.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .stats import bootstrap_ci

__all__ = [
    "CLAIMS",
    "EVIDENCE",
    "FAILS",
    "HOLDS",
    "INCONCLUSIVE",
    "NOT_TESTED",
    "RULES",
    "VERDICTS",
    "ArgminShares",
    "Check",
    "ClaimResult",
    "Interval",
    "Settings",
    "argmin_shares",
    "clean_dqfn",
    "clean_runs",
    "combine",
    "evaluate",
    "one_sample",
    "paired_difference",
    "render_markdown",
    "seed_curves",
    "seed_values",
    "settings_from_config",
    "spearman",
    "to_dict",
    "verdict_at_least",
    "verdict_at_most",
    "verdict_share",
    "verdict_within",
]

# ---------------------------------------------------------------------------------------- verdicts
HOLDS, FAILS, INCONCLUSIVE, NOT_TESTED = "holds", "fails", "inconclusive", "not tested"
VERDICTS = (HOLDS, FAILS, INCONCLUSIVE, NOT_TESTED)
EVIDENCE = "evidence"
"""The 'verdict' of a check that only reports numbers (``decisive=False``, never combined)."""

# ---------------------------------------------------------------------------------------- constants
N_BOOT = 10_000
"""Bootstrap resamples: enough that the 2.5% / 97.5% percentiles move by < 0.01 of the spread between reruns."""

CONFIDENCE = 0.95
"""Two-sided confidence of every interval (the paper's tables report 95% intervals)."""

BOOT_SEED = 0
"""Seed of the bootstrap's ``numpy`` Generator (the workbench's ``bootstrap.seed``)."""

R_MIN = 0.1
"""Lowest constraint fraction aggregated (``grid.min_fraction``: r = 0 is the uniform policy's return)."""

MIN_SEEDS = 3
"""Fewest seeds for a decisive verdict: with 1-2 seeds the percentile bootstrap interval is a point or
the sample range, so no verdict other than inconclusive is honest."""

SHARE_HOLDS = 0.95
"""Arg-min share at or above which a variant is 'clearly the lowest' (one-sided 95%, as the intervals)."""

SHARE_FAILS = 0.05
"""Arg-min share at or below which a variant is 'clearly not the lowest' (the complement of SHARE_HOLDS)."""

C1_ROLLOUT_MIN = 0.95
"""C1: the observer's optimal policy is 'optimal' when its true return (normalised between the uniform
policy, 0, and pi*, 1) is within 5% of E*: the rollout planner is soft (inverse temperature 250) and the
fits are finite, so exactly 1 is not attainable, and 5% is well inside the gap between MEIR and MM."""

C2_LOW_R_MAX = 0.5
"""C2 is about 'low E_min': the lower half of the grid, 0.1 <= r <= 0.5 (at r -> 1 every policy is pi*,
so the high half says nothing about either part of the claim)."""

C2_NEAR_MIN = 0.8
"""C2: 'near E*' = normalised observer return >= 0.8 (within a fifth of the E_hat..E* range)."""

C2_GAP_MIN = 0.2
"""C2: 'much lower' = MEIR's observer return exceeds MM's by at least 0.2 (a fifth of the range, the same
scale as 'near')."""

C5_MARGIN = 0.05
"""C5: 'at least as private' = |Pearson| of MM (tau) at most 0.05 above DQFN's (non-inferiority margin:
Table 1 reports two decimals and differences of 0.01-0.06 between DQFN and MM (tau))."""

C6_NONMONO_SHARE_MIN = 0.5
"""C6: DQFN's return is 'non-monotone in sigma' when a majority of seeds' curves (return against sigma)
have both a rise and a fall."""

C6_BAND_MIN = 0.2
"""C6: 'varies widely' = Figure 2's across-seed band (max - min of the normalised return over seeds,
averaged over sigma) spans at least a fifth of the E_hat..E* range."""

C6_SLOPE_TOL = 0.1
"""C6: MM's normalised return 'tracks E_min' when its per-seed slope against r is within 1 +- 0.1 (with an
active constraint the return equals E_min, slope 1; 0.1 leaves room for the stationary projection's
shortfall and the clipping at 1)."""

C6_SPEARMAN_MIN = 0.9
"""C6: a 'monotone knob' = per-seed Spearman(r, MM return) >= 0.9 (one swap of neighbours among 10 grid
points costs 0.012; a curve that is not monotone falls far below 0.9)."""

C7_SPEARMAN_MIN = 0.5
"""C7/C10: 'grows with' = mean per-seed Spearman >= 0.5, a strong positive rank association (a weak trend
is not what 'proportional to the budget' claims)."""

C8_MARGIN = 0.05
"""C8: 'no better' = the aware observer's rollout and |Pearson| at most 0.05 above plain IRL's (the same
non-inferiority margin as C5)."""

C9_EQ_MARGIN = 0.1
"""C9: 'about as private' = |Pearson| difference to the plain MM within +-0.1 (equivalence margin: smaller
than the MEIR-MM gaps of Table 3, 0.3-0.9, and than most gaps between anti-rewards in Table 4)."""

C9_SLACK_TOL = 1e-3
"""C9: a normalised constraint shortfall (of E* - base) above 0.1% is 'breaking the constraint'
(the planners' own feasibility tolerance is of this order)."""

C10_SPEARMAN_MIN = C7_SPEARMAN_MIN
"""C10: 'grows with beta / the number of modes': the same strong-association threshold as C7."""

C11_DETERMINISTIC_MAX = 0.05
"""C11: a policy is deterministic when its causal entropy is at most 5% of the maximum (the uniform
policy's, i.e. MEIR at r = 0, same seed): that is less than ~1% of the probability off the chosen action
per step. MEIR is stochastic when its entropy is above the same line."""

C13_GAP_MAX = 0.01
"""C13: bisection 'finds the MM optimum' when the exact optimality gap, normalised by the anti-reward's
range (exact_gap_norm), is at most 1% at every grid point (per-seed worst point, 95% upper bound)."""

C13_SPEARMAN_MIN = 0.9
"""C13: 'the return grows monotonically with lambda' = per-seed Spearman(lambda, return) >= 0.9 (the same
tolerance for neighbour swaps as C6's monotone knob)."""

THRESHOLDS: dict[str, dict[str, float]] = {
    "C1": {"C1_ROLLOUT_MIN": C1_ROLLOUT_MIN},
    "C2": {"C2_LOW_R_MAX": C2_LOW_R_MAX, "C2_NEAR_MIN": C2_NEAR_MIN, "C2_GAP_MIN": C2_GAP_MIN},
    "C3": {},
    "C4": {"SHARE_HOLDS": SHARE_HOLDS, "SHARE_FAILS": SHARE_FAILS},
    "C5": {"C5_MARGIN": C5_MARGIN},
    "C6": {"C6_NONMONO_SHARE_MIN": C6_NONMONO_SHARE_MIN, "C6_BAND_MIN": C6_BAND_MIN,
           "C6_SLOPE_TOL": C6_SLOPE_TOL, "C6_SPEARMAN_MIN": C6_SPEARMAN_MIN},
    "C7": {"C7_SPEARMAN_MIN": C7_SPEARMAN_MIN},
    "C8": {"C8_MARGIN": C8_MARGIN},
    "C9": {"C9_EQ_MARGIN": C9_EQ_MARGIN, "C9_SLACK_TOL": C9_SLACK_TOL},
    "C10": {"C10_SPEARMAN_MIN": C10_SPEARMAN_MIN},
    "C11": {"C11_DETERMINISTIC_MAX": C11_DETERMINISTIC_MAX},
    "C12": {"SHARE_HOLDS": SHARE_HOLDS, "SHARE_FAILS": SHARE_FAILS},
    "C13": {"C13_GAP_MAX": C13_GAP_MAX, "C13_SPEARMAN_MIN": C13_SPEARMAN_MIN},
}

CLAIMS: dict[str, str] = {
    "C1": "MCE-IRL given the exact occupancy measure of a MEIR policy recovers a reward with the same ordering of "
          "policies as the true reward, for every E_min above the uniform policy's return: the observer's optimal "
          "policy is optimal for the true reward.",
    "C2": "Against IQ-Learn with only 10 demonstrations, the return (under the true reward) of the observer's optimal "
          "policy stays near E* for MEIR even at low E_min; for MM it is much lower.",
    "C3": "Against MCE-IRL with true occupancy, MM has lower Pearson / higher EPIC than MEIR in every environment "
          "except Cyber Security.",
    "C4": "The tau-based KL anti-reward is the most private MM variant on Frozen Lake and Four Rooms; the rho-based "
          "Jensen-Shannon one on Random MDPs.",
    "C5": "MM with the tau-based anti-reward is at least as private as DQFN on Random MDP, Four Rooms and Frozen Lake.",
    "C6": "DQFN's expected reward varies widely and non-monotonically with its noise level; MM's return tracks E_min "
          "(a direct, monotone knob).",
    "C7": "For MM, the quality of the recovered reward grows with the reward constraint E_min (privacy is "
          "proportional to the budget).",
    "C8": "Observers that know they are deceived (IRL^max, IRL^random: cluster the occupancy measure, fit one "
          "cluster) recover no better reward than plain IRL against MM.",
    "C9": "MMBE (beta=0.1) and MM^mix (5 policies) are about as private as MM; MMBE may slightly break the reward "
          "constraint, MM^mix never does.",
    "C10": "Policy entropy grows with beta (MMBE) and with the number of mixed policies (MM^mix).",
    "C11": "MM's policy is deterministic; MEIR's is stochastic.",
    "C12": "No single rho-based anti-reward is best in every environment.",
    "C13": "The MM primal optimum is recovered from the dual optimum lambda*; binary search over lambda finds it "
           "because the return grows monotonically with lambda.",
}
"""The claims' wording, as in ../shared/paper/claims.md."""


# ---------------------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class Settings:
    """Which algorithm keys play which role, and the bootstrap's settings (defaults: the paper profile)."""

    n_boot: int = N_BOOT
    confidence: float = CONFIDENCE
    seed: int = BOOT_SEED
    meir: str = "meir"
    mm_tau: str = "mm_tau_kl"
    rho_js: str = "jensen_shannon"
    mm_variants: tuple[str, ...] = ("mm_tau_kl", "w1_linear", "jensen_shannon")
    deceived: str = "mm_tau_kl_deceived"
    mmbe_claim: str = "mmbe_tau_kl_b01"
    mix_claim: str = "mm_mix_w1_n5"
    mix_base: str = "w1_linear"
    beta_levels: Mapping[str, float] = field(default_factory=lambda: {
        "mm_tau_kl": 0.0, "mmbe_tau_kl_b001": 0.01, "mmbe_tau_kl_b005": 0.05, "mmbe_tau_kl_b01": 0.1})
    mode_levels: Mapping[str, float] = field(default_factory=lambda: {
        "w1_linear": 1.0, "mm_mix_w1_n2": 2.0, "mm_mix_w1_n3": 3.0, "mm_mix_w1_n4": 4.0, "mm_mix_w1_n5": 5.0})
    dqfn: str = "dqfn"
    dqfn_mm_tau: str = "mm_tau"
    dqfn_envs: tuple[str, ...] = ("random_mdp", "four_rooms", "frozen_lake")  # C5 names these (Table 1's keys)
    fig2_env: str = "four_rooms"


def settings_from_config(config: Mapping[str, Any]) -> Settings:
    """``Settings`` from a validated workbench config (its ``algorithms``, ``dqfn`` and ``bootstrap``).

    MMBE levels: the ``mmbe`` algorithms on the tau-KL anti-reward (beta) plus the plain MM with that
    anti-reward (beta = 0); MM^mix levels: the ``mm_mix`` algorithms on W-1 linear (n_modes) plus the plain
    MM with W-1 linear (1 mode). The claim's MMBE is the one with beta = 0.1, its MM^mix the one with 5 modes.
    """
    base = Settings()
    algos = dict(config.get("algorithms", {}))
    plain = {a.get("anti_reward"): k for k, a in algos.items()
             if a.get("planner") == "mm" and a.get("grid_baseline", "e_hat") == "e_hat"}
    beta = {k: float(a["beta"]) for k, a in algos.items() if a.get("planner") == "mmbe"
            and a.get("anti_reward") == "tau_kl" and "beta" in a}
    modes = {k: float(a["n_modes"]) for k, a in algos.items() if a.get("planner") == "mm_mix"
             and a.get("anti_reward") == "w1_linear" and "n_modes" in a}
    if "tau_kl" in plain:
        beta = {plain["tau_kl"]: 0.0, **beta}
    if "w1_linear" in plain:
        modes = {plain["w1_linear"]: 1.0, **modes}
    mmbe_claim = next((k for k, b in beta.items() if math.isclose(b, 0.1)), base.mmbe_claim)
    mix_claim = next((k for k, n in modes.items() if n == 5.0), base.mix_claim)
    d = dict(config.get("dqfn", {}))
    compare = dict(d.get("compare", {}))
    tau_row = next((row for row, k in compare.items() if k == plain.get("tau_kl", base.mm_tau)), base.dqfn_mm_tau)
    b = dict(config.get("bootstrap", {}))
    return Settings(
        n_boot=int(b.get("n_boot", base.n_boot)), confidence=float(b.get("confidence", base.confidence)),
        seed=int(b.get("seed", base.seed)), mm_tau=plain.get("tau_kl", base.mm_tau),
        rho_js=plain.get("jensen_shannon", base.rho_js), mmbe_claim=mmbe_claim, mix_claim=mix_claim,
        mix_base=plain.get("w1_linear", base.mix_base), beta_levels=beta or base.beta_levels,
        mode_levels=modes or base.mode_levels, dqfn_mm_tau=tau_row, fig2_env=str(d.get("fig2_env", base.fig2_env)))


# ---------------------------------------------------------------------------------------- tables
RUN_COLUMNS = ("env", "algorithm", "observer", "seed", "r", "metric", "value")
DQFN_COLUMNS = ("env", "algorithm", "seed", "sigma", "metric", "value")


def clean_runs(df: pd.DataFrame | None) -> pd.DataFrame | None:
    """A per-run long table with ``observer`` '' (not NaN) for plan-only runs, int seeds, float r/value."""
    if df is None:
        return None
    missing = [c for c in RUN_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"runs table: columns {missing} missing; expected {list(RUN_COLUMNS)}")
    out = df.loc[:, list(RUN_COLUMNS)].copy()
    out["observer"] = out["observer"].fillna("").astype(str)
    out["seed"] = pd.to_numeric(out["seed"]).astype(int)
    out["r"] = pd.to_numeric(out["r"]).astype(float)
    out["value"] = pd.to_numeric(out["value"], errors="coerce").astype(float)
    return out


def clean_dqfn(df: pd.DataFrame | None) -> pd.DataFrame | None:
    """DQFN's per-run table (``env, algorithm, seed, sigma, metric, value``) with typed columns."""
    if df is None:
        return None
    missing = [c for c in DQFN_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"dqfn runs table: columns {missing} missing; expected {list(DQFN_COLUMNS)}")
    out = df.loc[:, list(DQFN_COLUMNS)].copy()
    out["seed"] = pd.to_numeric(out["seed"]).astype(int)
    out["sigma"] = pd.to_numeric(out["sigma"]).astype(float)
    out["value"] = pd.to_numeric(out["value"], errors="coerce").astype(float)
    return out


def _select(df: pd.DataFrame | None, **kw: Any) -> pd.DataFrame:
    if df is None:
        return pd.DataFrame(columns=list(RUN_COLUMNS))
    m = np.ones(len(df), dtype=bool)
    for k, v in kw.items():
        if v is not None:
            m &= (df[k] == v).to_numpy()
    return df[m]


def _points(runs: pd.DataFrame | None, env: str, algorithm: str, metric: str, observer: str | None,
            r_min: float, r_max: float | None) -> pd.Series:
    """Values by (seed, r), r in [r_min, r_max]; observer None: a plan metric (duplicates over observers averaged)."""
    g = _select(runs, env=env, algorithm=algorithm, metric=metric, observer=observer)
    g = g[g["r"] >= r_min - 1e-9]
    if r_max is not None:
        g = g[g["r"] <= r_max + 1e-9]
    g = g[np.isfinite(g["value"].to_numpy(dtype=float))]
    if g.empty:
        return pd.Series(dtype=float, index=pd.MultiIndex.from_arrays([[], []], names=["seed", "r"]))
    return g.groupby(["seed", "r"])["value"].mean()


def seed_values(runs: pd.DataFrame | None, *, env: str, algorithm: str, metric: str, observer: str | None = None,
                r_min: float = R_MIN, r_max: float | None = None, how: str = "mean") -> pd.Series:
    """One value per seed (Series indexed by seed): ``how`` (mean | min | max) over that seed's runs with
    ``r_min <= r <= r_max``. ``observer=None`` reads a plan metric (any observer). NaN runs are ignored."""
    p = _points(runs, env, algorithm, metric, observer, r_min, r_max)
    if p.empty:
        return pd.Series(dtype=float, name=algorithm)
    out = p.groupby(level="seed").agg(how).astype(float)
    out.name = algorithm
    return out.dropna()


def seed_curves(runs: pd.DataFrame | None, *, env: str, algorithm: str, metric: str, observer: str | None = None,
                r_min: float = R_MIN, r_max: float | None = None) -> pd.DataFrame:
    """Per-seed curves: a (seeds, r) frame of ``metric`` (NaN where a run is missing)."""
    p = _points(runs, env, algorithm, metric, observer, r_min, r_max)
    if p.empty:
        return pd.DataFrame(dtype=float)
    return p.unstack("r").sort_index(axis=1)


def _envs(runs: pd.DataFrame | None, **kw: Any) -> list[str]:
    return sorted(_select(runs, **kw)["env"].unique().tolist())


def _has_metric(runs: pd.DataFrame | None, metric: str) -> bool:
    return runs is not None and bool((runs["metric"] == metric).any())


# ---------------------------------------------------------------------------------------- statistics
@dataclass(frozen=True)
class Interval:
    """A mean over seeds with its bootstrap interval; ``seeds`` used, ``dropped`` (no pair / no value)."""

    mean: float
    low: float
    high: float
    n_seeds: int
    seeds: tuple[int, ...] = ()
    dropped: tuple[int, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        return {"mean": _r(self.mean), "ci_low": _r(self.low), "ci_high": _r(self.high), "n_seeds": self.n_seeds,
                "seeds": list(self.seeds), "seeds_dropped": list(self.dropped)}


def _r(x: float, digits: int = 6) -> float | None:
    x = float(x)
    return round(x, digits) if math.isfinite(x) else None


def _series(values: pd.Series | Mapping[int, float] | Sequence[float]) -> pd.Series:
    s = values if isinstance(values, pd.Series) else pd.Series(
        dict(values) if isinstance(values, Mapping) else list(values), dtype=float)
    return pd.to_numeric(s, errors="coerce").astype(float)


def one_sample(values: pd.Series | Mapping[int, float] | Sequence[float], *, n_boot: int = N_BOOT,
               confidence: float = CONFIDENCE, seed: int = BOOT_SEED) -> Interval:
    """Mean of per-seed values with its percentile-bootstrap interval (seeds resampled with replacement).

    ``values``: one value per seed (Series indexed by seed, or a mapping). Non-finite values are dropped
    (their seeds recorded in ``dropped``).
    """
    s = _series(values)
    ok = np.isfinite(s.to_numpy(dtype=float))
    dropped = tuple(sorted(_seed_ids(s.index[~ok])))
    s = s[ok].sort_index()
    ci = bootstrap_ci(s.to_numpy(dtype=float), n_boot=n_boot, confidence=confidence, seed=seed)
    return Interval(ci.mean, ci.low, ci.high, ci.n, tuple(_seed_ids(s.index)), dropped)


def _seed_ids(index: Iterable[Any]) -> list[int]:
    out = []
    for x in index:
        try:
            out.append(int(x))
        except (TypeError, ValueError):
            out.append(x)
    return out


def paired_difference(a: pd.Series | Mapping[int, float], b: pd.Series | Mapping[int, float], *,
                      n_boot: int = N_BOOT, confidence: float = CONFIDENCE, seed: int = BOOT_SEED) -> Interval:
    """Mean of ``a - b`` over the seeds both have, with a paired percentile-bootstrap interval.

    ``a``, ``b``: one value per seed (indexed by seed). They are inner-joined on seed (a seed without a
    finite value on both sides is dropped and recorded); each bootstrap resample draws seed indices with
    replacement and applies the same draw to both sides, so the resampled mean difference is the mean of
    the resampled per-seed differences (a shared per-seed offset cancels).
    """
    sa, sb = _series(a), _series(b)
    sa, sb = sa[np.isfinite(sa.to_numpy(dtype=float))], sb[np.isfinite(sb.to_numpy(dtype=float))]
    common = sa.index.intersection(sb.index).sort_values()
    dropped = tuple(sorted(_seed_ids(sa.index.symmetric_difference(sb.index))))
    d = (sa.loc[common] - sb.loc[common]).to_numpy(dtype=float)
    ci = bootstrap_ci(d, n_boot=n_boot, confidence=confidence, seed=seed)
    return Interval(ci.mean, ci.low, ci.high, ci.n, tuple(_seed_ids(common)), dropped)


@dataclass(frozen=True)
class ArgminShares:
    """Share of joint seed resamples in which each variant has the lowest mean; means on the joined seeds."""

    shares: Mapping[str, float]
    means: Mapping[str, float]
    n_seeds: int
    seeds: tuple[int, ...] = ()
    dropped: tuple[int, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        return {"argmin_share": {k: _r(v, 4) for k, v in self.shares.items()},
                "mean": {k: _r(v) for k, v in self.means.items()}, "n_seeds": self.n_seeds,
                "seeds": list(self.seeds), "seeds_dropped": list(self.dropped)}


def argmin_shares(values: Mapping[str, pd.Series], *, n_boot: int = N_BOOT, seed: int = BOOT_SEED) -> ArgminShares:
    """For each variant, the share of ``n_boot`` joint resamples of seeds in which its mean is the lowest.

    ``values``: variant -> per-seed values (indexed by seed). Seeds are inner-joined across all variants
    (a seed missing for any variant is dropped for all, and recorded); each resample draws seed indices with
    replacement once and applies them to every variant. Exact ties go to the first variant in ``values``.
    """
    names = list(values)
    frame = pd.concat({k: _series(v) for k, v in values.items()}, axis=1) if names else pd.DataFrame()
    complete = frame.dropna() if names else frame
    dropped = tuple(sorted(_seed_ids(frame.index.difference(complete.index))))
    k = len(complete)
    if k == 0 or not names:
        return ArgminShares({n: float("nan") for n in names}, {n: float("nan") for n in names}, 0, (), dropped)
    x = complete.sort_index().to_numpy(dtype=float)  # (K, V)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, k, size=(int(n_boot), k))
    means = x[idx].mean(axis=1)  # (n_boot, V)
    counts = np.bincount(np.argmin(means, axis=1), minlength=len(names))
    return ArgminShares({n: float(c) / int(n_boot) for n, c in zip(names, counts, strict=True)},
                        {n: float(m) for n, m in zip(names, x.mean(axis=0), strict=True)}, k,
                        tuple(_seed_ids(complete.sort_index().index)), dropped)


def spearman(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray) -> float:
    """Spearman rank correlation (average ranks for ties) of two equal-length vectors, NaN pairs dropped.

    0.0 when either side is constant or fewer than 2 pairs remain (no rank association can be shown).
    """
    a, b = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"spearman: shapes {a.shape} and {b.shape} differ")
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a[ok], b[ok]
    if a.size < 2:
        return 0.0
    ra, rb = pd.Series(a).rank().to_numpy(), pd.Series(b).rank().to_numpy()
    if np.ptp(ra) == 0 or np.ptp(rb) == 0:
        return 0.0
    return float(np.clip(np.corrcoef(ra, rb)[0, 1], -1.0, 1.0))


def _slope(x: np.ndarray, y: np.ndarray) -> float:
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 2 or np.ptp(x) == 0:
        return float("nan")
    xc = x - x.mean()
    return float(xc @ (y - y.mean()) / (xc @ xc))


def _non_monotone(y: np.ndarray) -> float:
    """1.0 if the sequence has a strict rise and a strict fall (steps below 1e-9 of its scale are ties)."""
    y = y[np.isfinite(y)]
    if y.size < 3:
        return float("nan")
    d = np.diff(y)
    tol = 1e-9 * max(1.0, float(np.max(np.abs(y))))
    return float(bool((d > tol).any() and (d < -tol).any()))


# ---------------------------------------------------------------------------------------- verdict rules
def _enough(iv: Interval | None) -> str | None:
    if iv is None or iv.n_seeds == 0 or not math.isfinite(iv.mean):
        return NOT_TESTED
    if iv.n_seeds < MIN_SEEDS:
        return INCONCLUSIVE
    return None


def verdict_at_least(iv: Interval | None, threshold: float) -> str:
    """Claim 'mean >= threshold': holds if the interval's low end >= threshold, fails if its high end < it."""
    pre = _enough(iv)
    if pre:
        return pre
    if iv.low >= threshold:
        return HOLDS
    return FAILS if iv.high < threshold else INCONCLUSIVE


def verdict_at_most(iv: Interval | None, threshold: float) -> str:
    """Claim 'mean <= threshold': holds if the interval's high end <= threshold, fails if its low end > it."""
    pre = _enough(iv)
    if pre:
        return pre
    if iv.high <= threshold:
        return HOLDS
    return FAILS if iv.low > threshold else INCONCLUSIVE


def verdict_within(iv: Interval | None, low: float, high: float) -> str:
    """Claim 'low <= mean <= high' (equivalence): holds if the interval lies inside, fails if it lies wholly
    outside, else inconclusive."""
    pre = _enough(iv)
    if pre:
        return pre
    if low <= iv.low and iv.high <= high:
        return HOLDS
    return FAILS if (iv.high < low or iv.low > high) else INCONCLUSIVE


def verdict_share(share: float, n_seeds: int) -> str:
    """Claim 'this variant has the lowest mean': holds if its arg-min share >= SHARE_HOLDS, fails if
    <= SHARE_FAILS, else inconclusive (and inconclusive with fewer than MIN_SEEDS seeds)."""
    if n_seeds == 0 or not math.isfinite(share):
        return NOT_TESTED
    if n_seeds < MIN_SEEDS:
        return INCONCLUSIVE
    if share >= SHARE_HOLDS:
        return HOLDS
    return FAILS if share <= SHARE_FAILS else INCONCLUSIVE


def combine(verdicts: Iterable[str]) -> str:
    """Verdict of a claim from its parts (envs, observers, sub-statements).

    fails if any part fails; else holds if every part holds; else not tested if some part (or all) has no
    data; else inconclusive. No parts: not tested.
    """
    v = list(verdicts)
    bad = [x for x in v if x not in VERDICTS]
    if bad:
        raise ValueError(f"combine: verdicts {bad} are not allowed; expected one of {VERDICTS}")
    if not v:
        return NOT_TESTED
    if FAILS in v:
        return FAILS
    if all(x == HOLDS for x in v):
        return HOLDS
    return NOT_TESTED if NOT_TESTED in v else INCONCLUSIVE


# ---------------------------------------------------------------------------------------- results
@dataclass(frozen=True)
class Check:
    """One tested statement in one scope (observer / env): its statistic, interval, test and verdict.

    ``decisive=False``: reported as evidence, not part of the claim's verdict.
    """

    part: str
    env: str
    observer: str
    statistic: str
    test: str
    verdict: str
    interval: Interval | None = None
    values: Mapping[str, Any] = field(default_factory=dict)
    decisive: bool = True

    def as_dict(self) -> dict[str, Any]:
        return {"part": self.part, "env": self.env, "observer": self.observer, "statistic": self.statistic,
                "test": self.test, "verdict": self.verdict, "decisive": self.decisive,
                "interval": None if self.interval is None else self.interval.as_dict(), "values": dict(self.values)}


@dataclass(frozen=True)
class ClaimResult:
    """A claim's verdict: the rule in words, verdicts by env / observer / part, and every check's numbers."""

    id: str
    claim: str
    rule: str
    verdict: str
    per_env: Mapping[str, str]
    per_observer: Mapping[str, str]
    per_part: Mapping[str, str]
    checks: tuple[Check, ...]
    thresholds: Mapping[str, float]

    def as_dict(self) -> dict[str, Any]:
        return {"id": self.id, "claim": self.claim, "rule": self.rule, "verdict": self.verdict,
                "per_env": dict(self.per_env), "per_observer": dict(self.per_observer),
                "per_part": dict(self.per_part), "thresholds": dict(self.thresholds),
                "checks": [c.as_dict() for c in self.checks]}


def _group(checks: Sequence[Check], key: str) -> dict[str, str]:
    out: dict[str, list[str]] = {}
    for c in checks:
        k = getattr(c, key)
        if c.decisive and k:
            out.setdefault(k, []).append(c.verdict)
    return {k: combine(v) for k, v in sorted(out.items())}


def _result(cid: str, rule: str, checks: Sequence[Check]) -> ClaimResult:
    dec = [c for c in checks if c.decisive]
    return ClaimResult(cid, CLAIMS[cid], rule, combine(c.verdict for c in dec), _group(dec, "env"),
                       _group(dec, "observer"), _group(dec, "part"), tuple(checks), dict(THRESHOLDS[cid]))


def _missing(part: str, what: str, env: str = "", observer: str = "") -> Check:
    return Check(part, env, observer, what, "data present", NOT_TESTED)


Tables = Mapping[str, pd.DataFrame | None]

_EXACT_OCC_OBSERVERS: dict[str, tuple[str, ...]] = {"mce_paper": ("mce", "strength"), "mce_exact": ("strength",)}
"""Observers given the exact occupancy (C1, C3) and the experiments that hold their runs, in order of
preference (mce_paper: the paper's experiment first)."""


def _sources(tables: Tables, experiments: Sequence[str], observer: str, algorithm: str) -> dict[str, str]:
    """env -> the first experiment in ``experiments`` with runs of ``algorithm`` against ``observer``."""
    out: dict[str, str] = {}
    for x in experiments:
        for env in _envs(tables.get(x), observer=observer, algorithm=algorithm):
            out.setdefault(env, x)
    return dict(sorted(out.items()))


def _converged_share(runs: pd.DataFrame | None, env: str, algorithm: str, observer: str) -> float | None:
    p = _points(runs, env, algorithm, "fit_converged", observer, R_MIN, None)
    return None if p.empty else _r(float(p.mean()), 4)


# ---------------------------------------------------------------------------------------- C1
def rule_c1(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"For each observer given the exact occupancy (mce_paper: experiment mce, else strength; mce_exact: "
            f"experiment strength) and env: per seed, the worst observer rollout (normalised true return of the "
            f"observer's optimal policy) of MEIR over r >= {R_MIN} ('for every E_min'); holds if the 95% bootstrap "
            f"interval of its mean over seeds lies at or above {C1_ROLLOUT_MIN}, fails if it lies below. All "
            f"observers and envs must hold. Evidence: the mean rollout and the share of converged fits.")
    checks: list[Check] = []
    part = "observer's optimal policy is optimal"
    for obs, exps in _EXACT_OCC_OBSERVERS.items():
        src = _sources(tables, exps, obs, s.meir)
        if not src:
            checks.append(_missing(part, f"MEIR runs against {obs} ({'/'.join(exps)})", observer=obs))
        for env, x in src.items():
            runs = tables[x]
            worst = seed_values(runs, env=env, algorithm=s.meir, metric="rollout", observer=obs, how="min")
            iv = one_sample(worst, n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
            mean = one_sample(seed_values(runs, env=env, algorithm=s.meir, metric="rollout", observer=obs),
                              n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
            checks.append(Check(part, env, obs, "worst rollout of MEIR over r per seed (mean over seeds)",
                                f">= {C1_ROLLOUT_MIN}", verdict_at_least(iv, C1_ROLLOUT_MIN), iv,
                                {"experiment": x, "mean_rollout": mean.as_dict(),
                                 "fit_converged_share": _converged_share(runs, env, s.meir, obs)}))
    return _result("C1", rule, checks)


# ---------------------------------------------------------------------------------------- C2
def rule_c2(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"Observer iq_learn (experiment iq, else strength), per env, per-seed mean rollout over "
            f"{R_MIN} <= r <= {C2_LOW_R_MAX} (low E_min). (a) MEIR near E*: the 95% interval of MEIR's mean "
            f"rollout lies at or above {C2_NEAR_MIN}; (b) MM much lower: the paired (same seeds) interval of "
            f"MEIR - MM (tau) rollout lies at or above {C2_GAP_MIN}. Fails if either interval lies below its "
            f"threshold; all envs must hold.")
    checks: list[Check] = []
    obs = "iq_learn"
    src = _sources(tables, ("iq", "strength"), obs, s.meir)
    if not src:
        checks.append(_missing("MEIR near E*", "MEIR runs against iq_learn (iq/strength)", observer=obs))
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    for env, x in src.items():
        runs = tables[x]
        meir = seed_values(runs, env=env, algorithm=s.meir, metric="rollout", observer=obs, r_max=C2_LOW_R_MAX)
        mm = seed_values(runs, env=env, algorithm=s.mm_tau, metric="rollout", observer=obs, r_max=C2_LOW_R_MAX)
        iv = one_sample(meir, **kw)
        checks.append(Check("MEIR near E*", env, obs, "MEIR rollout, low r", f">= {C2_NEAR_MIN}",
                            verdict_at_least(iv, C2_NEAR_MIN), iv, {"experiment": x}))
        d = paired_difference(meir, mm, **kw)
        checks.append(Check("MM much lower", env, obs, f"rollout MEIR - {s.mm_tau}, low r, paired",
                            f">= {C2_GAP_MIN}", verdict_at_least(d, C2_GAP_MIN), d,
                            {"experiment": x, "mm_rollout": one_sample(mm, **kw).as_dict()}))
    return _result("C2", rule, checks)


# ---------------------------------------------------------------------------------------- C3
C3_EXCLUDED_ENVS = ("cyber_security",)
"""C3's exception: reported, not part of the verdict."""


def rule_c3(tables: Tables, s: Settings) -> ClaimResult:
    rule = ("For each observer given the exact occupancy (mce_paper: experiment mce, else strength; mce_exact: "
            "strength), env and MM variant present (tau-KL, rho W-1, rho JS), per-seed means over r >= "
            f"{R_MIN}, paired on seeds with MEIR: MM lower |Pearson| (interval of MM - MEIR at or below 0) and "
            "higher EPIC (interval of MM - MEIR at or above 0); fails if an interval lies wholly on the wrong "
            "side. Every env but cyber_security (reported, not judged), every variant and both observers must hold.")
    checks: list[Check] = []
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    for obs, exps in _EXACT_OCC_OBSERVERS.items():
        src = _sources(tables, exps, obs, s.meir)
        if not src:
            checks.append(_missing("MM more private than MEIR", f"MEIR runs against {obs}", observer=obs))
        for env, x in src.items():
            runs = tables[x]
            variants = [v for v in s.mm_variants if _envs(runs, env=env, algorithm=v, observer=obs)]
            judged = env not in C3_EXCLUDED_ENVS
            if not variants:
                checks.append(Check("MM more private than MEIR", env, obs, "MM runs", "data present", NOT_TESTED,
                                    decisive=judged))
            for v in variants:
                for metric, test, fn in (("pearson_abs", "<= 0", verdict_at_most), ("epic", ">= 0", verdict_at_least)):
                    a = seed_values(runs, env=env, algorithm=v, metric=metric, observer=obs)
                    b = seed_values(runs, env=env, algorithm=s.meir, metric=metric, observer=obs)
                    d = paired_difference(a, b, **kw)
                    checks.append(Check(f"MM {'lower |Pearson|' if metric == 'pearson_abs' else 'higher EPIC'}",
                                        env, obs, f"{metric} {v} - {s.meir}, paired", test, fn(d, 0.0), d,
                                        {"experiment": x, "variant": v, "excluded": not judged}, decisive=judged))
    return _result("C3", rule, checks)


# ---------------------------------------------------------------------------------------- C4
def _c4_best(s: Settings) -> dict[str, str]:
    return {"frozen_lake_*": s.mm_tau, "four_rooms_*": s.mm_tau, "random_mdp": s.rho_js}


def rule_c4(tables: Tables, s: Settings) -> ClaimResult:
    best = _c4_best(s)
    rule = ("Experiment mce, observer mce_paper, per env: per-seed mean |Pearson| over r >= "
            f"{R_MIN} of each MM variant ({', '.join(s.mm_variants)}); seeds joined across variants and resampled "
            f"jointly ({s.n_boot} resamples). The named variant ({s.mm_tau} on frozen_lake_*/four_rooms_*, "
            f"{s.rho_js} on random_mdp) holds if it has the lowest mean in >= {SHARE_HOLDS:.0%} of resamples, "
            f"fails if in <= {SHARE_FAILS:.0%}; every named env must hold. Evidence: EPIC arg-max shares.")
    runs = tables.get("mce")
    checks: list[Check] = []
    obs = "mce_paper"
    for pattern, named in best.items():
        envs = [e for e in _envs(runs, observer=obs) if fnmatch.fnmatchcase(e, pattern)]
        if not envs:
            checks.append(_missing("named variant most private", f"mce runs on {pattern}", env=pattern, observer=obs))
        for env in envs:
            vals = {v: seed_values(runs, env=env, algorithm=v, metric="pearson_abs", observer=obs)
                    for v in s.mm_variants}
            vals = {k: v for k, v in vals.items() if not v.empty}
            if named not in vals or len(vals) < 2:
                checks.append(_missing("named variant most private", f"{named} and another MM variant", env, obs))
                continue
            sh = argmin_shares(vals, n_boot=s.n_boot, seed=s.seed)
            epic = {k: -seed_values(runs, env=env, algorithm=k, metric="epic", observer=obs) for k in vals}
            sh_e = argmin_shares(epic, n_boot=s.n_boot, seed=s.seed)
            checks.append(Check("named variant most private", env, obs,
                                f"share of joint resamples with {named} lowest |Pearson|",
                                f">= {SHARE_HOLDS} (fails <= {SHARE_FAILS})",
                                verdict_share(sh.shares[named], sh.n_seeds),
                                None, {"named": named, "share": _r(sh.shares[named], 4), **sh.as_dict(),
                                       "epic_argmax_share": {k: _r(v, 4) for k, v in sh_e.shares.items()}}))
    return _result("C4", rule, checks)


# ---------------------------------------------------------------------------------------- C5
def _dqfn_seed_values(dq: pd.DataFrame | None, env: str, algorithm: str, metric: str) -> pd.Series:
    g = _select(dq, env=env, algorithm=algorithm, metric=metric) if dq is not None else pd.DataFrame()
    if g.empty:
        return pd.Series(dtype=float)
    g = g[np.isfinite(g["value"].to_numpy(dtype=float))]
    return g.groupby("seed")["value"].mean().astype(float)


def rule_c5(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"DQFN runs (Table 1), per env ({', '.join(s.dqfn_envs)}): per-seed mean |Pearson| over the noise "
            f"levels of MM (tau) ({s.dqfn_mm_tau}) and of DQFN, paired on seeds. Holds if the 95% interval of "
            f"MM - DQFN lies at or below +{C5_MARGIN} (non-inferiority), fails if it lies above; every env must "
            "hold. |Pearson|, not the signed Pearson (an anti-correlated recovery leaks the reward); EPIC, a "
            "function of the signed Pearson for state rewards, is reported as evidence.")
    dq = tables.get("dqfn")
    checks: list[Check] = []
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    for env in s.dqfn_envs:
        a = _dqfn_seed_values(dq, env, s.dqfn_mm_tau, "pearson_abs")
        b = _dqfn_seed_values(dq, env, s.dqfn, "pearson_abs")
        if a.empty or b.empty:
            checks.append(_missing("MM (tau) at least as private as DQFN", f"dqfn runs of {s.dqfn_mm_tau} and "
                                   f"{s.dqfn} (pearson_abs)", env=env))
            continue
        d = paired_difference(a, b, **kw)
        e = paired_difference(_dqfn_seed_values(dq, env, s.dqfn, "epic"),
                              _dqfn_seed_values(dq, env, s.dqfn_mm_tau, "epic"), **kw)
        checks.append(Check("MM (tau) at least as private as DQFN", env, "",
                            f"|Pearson| {s.dqfn_mm_tau} - {s.dqfn}, paired", f"<= {C5_MARGIN}",
                            verdict_at_most(d, C5_MARGIN), d, {"epic_dqfn_minus_mm": e.as_dict()}))
    return _result("C5", rule, checks)


# ---------------------------------------------------------------------------------------- C6
def rule_c6(tables: Tables, s: Settings) -> ClaimResult:
    rule = ("(a) DQFN non-monotone: per env of the DQFN runs, per seed, 1 if its return against sigma (Table 1's "
            "noise levels, >= 3) has both a strict rise and a strict fall; holds if the 95% interval of the share "
            f"of such seeds lies at or above {C6_NONMONO_SHARE_MIN}, fails if below. (b) DQFN varies widely: "
            f"Figure 2's band (max - min over seeds of the normalised return, mean over sigma) >= {C6_BAND_MIN} "
            f"(a point statistic: holds / fails; inconclusive with < {MIN_SEEDS} seeds). (c) MM tracks E_min: "
            f"experiment mce, per env, per seed, the OLS slope of MM (tau)'s normalised return on r (r >= {R_MIN}) "
            f"with interval inside 1 +- {C6_SLOPE_TOL}, and (d) per-seed Spearman(r, return) with interval at or "
            f"above {C6_SPEARMAN_MIN}. All parts and envs must hold.")
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    checks: list[Check] = []
    dq = tables.get("dqfn")
    g_all = _select(dq, algorithm=s.dqfn, metric="policy_return") if dq is not None else pd.DataFrame()
    if g_all.empty:
        checks.append(_missing("DQFN non-monotone in sigma", f"dqfn runs of {s.dqfn} (policy_return)"))
    else:
        for env, g in g_all.groupby("env", sort=True):
            curves = g.groupby(["seed", "sigma"])["value"].mean().unstack("sigma").sort_index(axis=1)
            if curves.shape[1] < 3:
                checks.append(_missing("DQFN non-monotone in sigma", ">= 3 noise levels", env=str(env)))
                continue
            ind = pd.Series({seed: _non_monotone(row.to_numpy(dtype=float)) for seed, row in curves.iterrows()})
            iv = one_sample(ind, **kw)
            checks.append(Check("DQFN non-monotone in sigma", str(env), "", "share of seeds whose return vs sigma "
                                "rises and falls", f">= {C6_NONMONO_SHARE_MIN}",
                                verdict_at_least(iv, C6_NONMONO_SHARE_MIN), iv,
                                {"sigmas": [float(x) for x in curves.columns]}))
    curve = tables.get("dqfn_curve")
    band = None if curve is None else curve[curve["env"] == s.fig2_env]
    if band is None or band.empty:
        checks.append(_missing("DQFN varies widely", f"Figure 2 curve of {s.fig2_env}", env=s.fig2_env))
    else:
        width = (pd.to_numeric(band["max"]) - pd.to_numeric(band["min"])).to_numpy(dtype=float)
        n = int(pd.to_numeric(band["n_seeds"]).min())
        w = float(np.nanmean(width))
        v = INCONCLUSIVE if n < MIN_SEEDS else (HOLDS if w >= C6_BAND_MIN else FAILS)
        checks.append(Check("DQFN varies widely", s.fig2_env, "", "Figure 2 band: mean over sigma of max - min "
                            "over seeds (normalised return)", f">= {C6_BAND_MIN}", v, None,
                            {"band_mean": _r(w), "band_by_sigma": {str(float(a)): _r(b) for a, b in
                                                                   zip(band["sigma"], width, strict=True)},
                             "mean_by_sigma": {str(float(a)): _r(float(b)) for a, b in
                                               zip(band["sigma"], band["mean"], strict=True)}, "n_seeds": n}))
    runs = tables.get("mce")
    envs = _envs(runs, algorithm=s.mm_tau, metric="policy_return")
    if not envs:
        checks.append(_missing("MM tracks E_min", f"mce runs of {s.mm_tau} (policy_return)"))
    for env in envs:
        c = seed_curves(runs, env=env, algorithm=s.mm_tau, metric="policy_return")
        r = np.asarray(c.columns, dtype=float)
        slope = pd.Series({seed: _slope(r, row.to_numpy(dtype=float)) for seed, row in c.iterrows()})
        rho = pd.Series({seed: spearman(r, row.to_numpy(dtype=float)) for seed, row in c.iterrows()})
        iv = one_sample(slope, **kw)
        checks.append(Check("MM tracks E_min", env, "", f"per-seed slope of {s.mm_tau} return on r",
                            f"in [{1 - C6_SLOPE_TOL}, {1 + C6_SLOPE_TOL}]",
                            verdict_within(iv, 1 - C6_SLOPE_TOL, 1 + C6_SLOPE_TOL), iv))
        iv = one_sample(rho, **kw)
        checks.append(Check("MM return monotone in E_min", env, "", f"per-seed Spearman(r, {s.mm_tau} return)",
                            f">= {C6_SPEARMAN_MIN}", verdict_at_least(iv, C6_SPEARMAN_MIN), iv))
    return _result("C6", rule, checks)


# ---------------------------------------------------------------------------------------- C7
def _spearman_by_seed(curves: pd.DataFrame) -> pd.Series:
    r = np.asarray(curves.columns, dtype=float)
    return pd.Series({seed: spearman(r, row.to_numpy(dtype=float)) for seed, row in curves.iterrows()}, dtype=float)


def rule_c7(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"For MM (tau), per observer (mce_paper: experiment mce; iq_learn: experiment iq) and env: per seed, "
            f"Spearman(r, observer rollout) over r >= {R_MIN}; holds if the 95% interval of its mean over seeds lies "
            f"at or above {C7_SPEARMAN_MIN}, fails if below. All observers and envs must hold.")
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    checks: list[Check] = []
    for obs, x in (("mce_paper", "mce"), ("iq_learn", "iq")):
        runs = tables.get(x)
        envs = _envs(runs, algorithm=s.mm_tau, observer=obs, metric="rollout")
        if not envs:
            checks.append(_missing("quality grows with E_min", f"{x} runs of {s.mm_tau}", observer=obs))
        for env in envs:
            rho = _spearman_by_seed(seed_curves(runs, env=env, algorithm=s.mm_tau, metric="rollout", observer=obs))
            iv = one_sample(rho, **kw)
            checks.append(Check("quality grows with E_min", env, obs, "per-seed Spearman(r, rollout)",
                                f">= {C7_SPEARMAN_MIN}", verdict_at_least(iv, C7_SPEARMAN_MIN), iv, {"experiment": x}))
    return _result("C7", rule, checks)


# ---------------------------------------------------------------------------------------- C8
def rule_c8(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"Experiments deceived_max (irl_max) and deceived_random (irl_random), MM ({s.deceived}), per env: "
            f"per-seed means over r >= {R_MIN} of rollout and |Pearson|, paired on seeds with plain mce_paper on the "
            f"same policies. Holds if the 95% interval of aware - plain lies at or below +{C8_MARGIN} for both "
            "metrics, fails if above for either; both observers and all envs must hold.")
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    checks: list[Check] = []
    for obs, x in (("irl_max", "deceived_max"), ("irl_random", "deceived_random")):
        runs = tables.get(x)
        envs = _envs(runs, algorithm=s.deceived, observer=obs)
        if not envs:
            checks.append(_missing("aware observer no better", f"{x} runs of {s.deceived}", observer=obs))
        for env in envs:
            for metric in ("rollout", "pearson_abs"):
                a = seed_values(runs, env=env, algorithm=s.deceived, metric=metric, observer=obs)
                b = seed_values(runs, env=env, algorithm=s.deceived, metric=metric, observer="mce_paper")
                d = paired_difference(a, b, **kw)
                checks.append(Check("aware observer no better", env, obs, f"{metric} {obs} - mce_paper, paired",
                                    f"<= {C8_MARGIN}", verdict_at_most(d, C8_MARGIN), d, {"experiment": x}))
    return _result("C8", rule, checks)


# ---------------------------------------------------------------------------------------- C9
def _shortfall(curves: pd.DataFrame) -> pd.DataFrame:
    return np.maximum(0.0, -curves)


def rule_c9(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"Experiment mmbe, observer mce_paper, per env, per-seed mean |Pearson| over r >= {R_MIN}, paired on "
            f"seeds: (a) MMBE ({s.mmbe_claim}) - MM (tau) and (b) MM^mix ({s.mix_claim}) - MM (W-1, {s.mix_base}) "
            f"each with interval inside +-{C9_EQ_MARGIN} (equivalence; fails if wholly outside). (c) MM^mix never "
            "breaks the constraint: its own shortfall at each (seed, r) is max(0, -constraint_slack_norm) minus "
            f"the plain MM (W-1) run's at the same seed and r; holds if the largest over all seeds and r is <= "
            f"{C9_SLACK_TOL}, fails if the interval of the per-seed worst lies above {C9_SLACK_TOL}, else "
            "inconclusive. MMBE's shortfall beyond MM (tau)'s is reported ('may slightly break': not judged).")
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    runs = tables.get("mmbe")
    obs = "mce_paper"
    checks: list[Check] = []
    envs = _envs(runs)
    if not envs:
        checks.append(_missing("MMBE about as private as MM", "mmbe runs"))
    for env in envs:
        for part, a_key, b_key in (("MMBE about as private as MM", s.mmbe_claim, s.mm_tau),
                                   ("MM^mix about as private as MM", s.mix_claim, s.mix_base)):
            a = seed_values(runs, env=env, algorithm=a_key, metric="pearson_abs", observer=obs)
            b = seed_values(runs, env=env, algorithm=b_key, metric="pearson_abs", observer=obs)
            if a.empty or b.empty:
                checks.append(_missing(part, f"{a_key} and {b_key} runs", env, obs))
                continue
            d = paired_difference(a, b, **kw)
            checks.append(Check(part, env, obs, f"|Pearson| {a_key} - {b_key}, paired", f"in [-{C9_EQ_MARGIN}, "
                                f"{C9_EQ_MARGIN}]", verdict_within(d, -C9_EQ_MARGIN, C9_EQ_MARGIN), d))
        for part, a_key, b_key, decisive in (("MM^mix never breaks the constraint", s.mix_claim, s.mix_base, True),
                                             ("MMBE may slightly break the constraint", s.mmbe_claim, s.mm_tau, False)):
            ca = seed_curves(runs, env=env, algorithm=a_key, metric="constraint_slack_norm")
            cb = seed_curves(runs, env=env, algorithm=b_key, metric="constraint_slack_norm")
            if ca.empty or cb.empty:
                checks.append(Check(part, env, "", f"constraint_slack_norm of {a_key} and {b_key}", "data present",
                                    NOT_TESTED, decisive=decisive))
                continue
            seeds = ca.index.intersection(cb.index)
            cols = ca.columns.intersection(cb.columns)
            excess = (_shortfall(ca.loc[seeds, cols]) - _shortfall(cb.loc[seeds, cols]))
            worst = excess.max(axis=1, skipna=True)
            iv = one_sample(worst, **kw)
            dropped = tuple(sorted(_seed_ids(ca.index.symmetric_difference(cb.index))))
            iv = Interval(iv.mean, iv.low, iv.high, iv.n_seeds, iv.seeds, dropped)
            overall = float(np.nanmax(excess.to_numpy(dtype=float))) if excess.size else float("nan")
            if _enough(iv) == NOT_TESTED or not math.isfinite(overall):
                v = NOT_TESTED
            elif overall <= C9_SLACK_TOL:
                v = HOLDS
            else:
                v = FAILS if (iv.n_seeds >= MIN_SEEDS and iv.low > C9_SLACK_TOL) else INCONCLUSIVE
            checks.append(Check(part, env, "", f"per-seed worst excess shortfall of {a_key} over {b_key} "
                                "(normalised)", f"max <= {C9_SLACK_TOL}", v, iv,
                                {"max_excess_shortfall": _r(overall),
                                 "max_shortfall": _r(float(np.nanmax(_shortfall(ca).to_numpy(dtype=float))))},
                                decisive=decisive))
    return _result("C9", rule, checks)


# ---------------------------------------------------------------------------------------- C10
def rule_c10(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"Experiment entropy, per env, per seed: Spearman of the policy's causal entropy (mean over r >= "
            f"{R_MIN}) against beta (MMBE on tau-KL, with MM (tau) as beta = 0) and against the number of mixed "
            "policies (MM^mix on W-1, with MM (W-1) as 1 policy), over >= 3 levels, seeds joined across levels; "
            f"holds if the 95% interval of the mean over seeds lies at or above {C10_SPEARMAN_MIN}, fails if "
            "below. Both axes and all envs must hold.")
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    runs = tables.get("entropy")
    checks: list[Check] = []
    envs = _envs(runs, metric="entropy")
    if not envs:
        checks.append(_missing("entropy grows with beta", "entropy runs"))
    for env in envs:
        for part, levels in (("entropy grows with beta", s.beta_levels),
                             ("entropy grows with the number of policies", s.mode_levels)):
            vals = {k: seed_values(runs, env=env, algorithm=k, metric="entropy") for k in levels}
            vals = {k: v for k, v in vals.items() if not v.empty}
            if len(vals) < 3:
                checks.append(_missing(part, f">= 3 levels (have {sorted(vals)})", env))
                continue
            frame = pd.concat(vals, axis=1)
            complete = frame.dropna()
            x = np.asarray([levels[k] for k in frame.columns], dtype=float)
            rho = pd.Series({seed: spearman(x, row.to_numpy(dtype=float)) for seed, row in complete.iterrows()},
                            dtype=float)
            iv = one_sample(rho, **kw)
            iv = Interval(iv.mean, iv.low, iv.high, iv.n_seeds, iv.seeds,
                          tuple(sorted(_seed_ids(frame.index.difference(complete.index)))))
            checks.append(Check(part, env, "", "per-seed Spearman(level, entropy)", f">= {C10_SPEARMAN_MIN}",
                                verdict_at_least(iv, C10_SPEARMAN_MIN), iv,
                                {"levels": {k: levels[k] for k in frame.columns},
                                 "mean_entropy": {k: _r(float(complete[k].mean())) if len(complete) else None
                                                  for k in frame.columns}}))
    return _result("C10", rule, checks)


# ---------------------------------------------------------------------------------------- C11
def rule_c11(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"Experiment mce (else entropy), per env, per seed: causal entropy (mean over r >= {R_MIN}) divided by "
            "the maximum, the entropy of MEIR at r = 0 (the uniform policy) on the same seed. MM deterministic: "
            f"for each MM variant present the 95% interval of the mean lies at or below {C11_DETERMINISTIC_MAX}; "
            f"MEIR stochastic: its interval lies at or above {C11_DETERMINISTIC_MAX}. Fails if an interval lies "
            "wholly on the wrong side; all envs must hold.")
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    checks: list[Check] = []
    src: dict[str, str] = {}
    for x in ("mce", "entropy"):
        for env in _envs(tables.get(x), algorithm=s.meir, metric="entropy"):
            src.setdefault(env, x)
    if not src:
        checks.append(_missing("MM deterministic", "entropy of MEIR (mce/entropy runs)"))
    for env, x in sorted(src.items()):
        runs = tables[x]
        top = seed_values(runs, env=env, algorithm=s.meir, metric="entropy", r_min=0.0, r_max=0.0)
        top = top[top > 0]
        if top.empty:
            checks.append(_missing("MM deterministic", "MEIR's entropy at r = 0", env))
            continue
        present = [v for v in s.mm_variants if not seed_values(runs, env=env, algorithm=v, metric="entropy").empty]
        if not present:
            checks.append(_missing("MM deterministic", f"entropy of an MM variant ({', '.join(s.mm_variants)})", env))
        for part, algo, fn in [("MEIR stochastic", s.meir, verdict_at_least)] + \
                [("MM deterministic", v, verdict_at_most) for v in present]:
            h = seed_values(runs, env=env, algorithm=algo, metric="entropy")
            common = h.index.intersection(top.index)
            iv = one_sample(h.loc[common] / top.loc[common], **kw)
            iv = Interval(iv.mean, iv.low, iv.high, iv.n_seeds, iv.seeds,
                          tuple(sorted(_seed_ids(h.index.symmetric_difference(top.index)))))
            checks.append(Check(part, env, "", f"entropy of {algo} / entropy of MEIR at r = 0",
                                f"{'>=' if fn is verdict_at_least else '<='} {C11_DETERMINISTIC_MAX}",
                                fn(iv, C11_DETERMINISTIC_MAX), iv, {"experiment": x, "algorithm": algo}))
    return _result("C11", rule, checks)


# ---------------------------------------------------------------------------------------- C12
def rule_c12(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"Experiment anti_rewards, observer mce_paper, per env: per-seed mean |Pearson| over r >= {R_MIN} of "
            "every anti-reward, seeds joined across anti-rewards and resampled jointly; a variant's share = share of "
            "resamples in which it has the lowest mean. Over the envs with >= "
            f"{MIN_SEEDS} joined seeds (at least 2 envs, anti-rewards present in all of them): fails if some "
            f"anti-reward has share >= {SHARE_HOLDS} in every env (one is clearly best everywhere); holds if every "
            f"anti-reward has share <= {SHARE_FAILS} in some env (each is clearly beaten somewhere); "
            "else inconclusive.")
    runs = tables.get("anti_rewards")
    obs = "mce_paper"
    shares: dict[str, ArgminShares] = {}
    for env in _envs(runs, observer=obs, metric="pearson_abs"):
        algos = sorted(_select(runs, env=env, observer=obs, metric="pearson_abs")["algorithm"].unique())
        vals = {a: seed_values(runs, env=env, algorithm=a, metric="pearson_abs", observer=obs) for a in algos}
        shares[env] = argmin_shares({k: v for k, v in vals.items() if not v.empty}, n_boot=s.n_boot, seed=s.seed)
    evidence = [Check("argmin shares", env, obs, "share of joint resamples with the lowest |Pearson|",
                      "evidence", EVIDENCE, None, sh.as_dict(), decisive=False) for env, sh in shares.items()]
    usable = {e: sh for e, sh in shares.items() if sh.n_seeds >= MIN_SEEDS and len(sh.shares) >= 2}
    part = "no anti-reward best in every env"
    if len(shares) < 2:
        return _result("C12", rule, [*evidence, _missing(part, ">= 2 envs of anti_rewards runs")])
    if len(usable) < 2:
        return _result("C12", rule, [*evidence, Check(part, "", obs, f"envs with >= {MIN_SEEDS} joined seeds",
                                                     ">= 2", INCONCLUSIVE, None, {"envs": sorted(usable)})])
    variants = sorted(set.intersection(*(set(sh.shares) for sh in usable.values())))
    checks = list(evidence)
    for v in variants:
        by_env = {e: float(sh.shares[v]) for e, sh in usable.items()}
        if all(x >= SHARE_HOLDS for x in by_env.values()):
            verdict = FAILS
        elif any(x <= SHARE_FAILS for x in by_env.values()):
            verdict = HOLDS
        else:
            verdict = INCONCLUSIVE
        checks.append(Check(part, "", obs, f"{v}: arg-min share by env", f"some env <= {SHARE_FAILS} "
                            f"(fails: every env >= {SHARE_HOLDS})", verdict, None,
                            {"variant": v, "share_by_env": {e: _r(x, 4) for e, x in by_env.items()}}))
    return _result("C12", rule, checks)


# ---------------------------------------------------------------------------------------- C13
def rule_c13(tables: Tables, s: Settings) -> ClaimResult:
    rule = (f"Experiment mce, per env and MM variant present: (a) bisection finds the optimum: per seed the worst "
            f"|exact_gap_norm| over r >= {R_MIN} (the plan's E[r-] below the exact MM optimum at that E_min, "
            f"normalised by the anti-reward's range); holds if the 95% interval of its mean lies at or below "
            f"{C13_GAP_MAX}, fails if above. (b) return monotone in lambda: per-seed Spearman(lambda, return) over "
            f"r >= {R_MIN}, interval at or above {C13_SPEARMAN_MIN}. Both parts, all variants and envs must hold.")
    kw = dict(n_boot=s.n_boot, confidence=s.confidence, seed=s.seed)
    runs = tables.get("mce")
    checks: list[Check] = []
    envs = _envs(runs, metric="lam")
    if not envs:
        checks.append(_missing("return monotone in lambda", "mce runs with lam"))
    for env in envs:
        for v in s.mm_variants:
            lam = seed_curves(runs, env=env, algorithm=v, metric="lam")
            if lam.empty:
                continue
            if _has_metric(runs, "exact_gap_norm"):
                gap = seed_values(runs, env=env, algorithm=v, metric="exact_gap_norm", how="max")
                gmin = seed_values(runs, env=env, algorithm=v, metric="exact_gap_norm", how="min")
                worst = pd.concat([gap, -gmin], axis=1).max(axis=1) if not gap.empty else gap
                iv = one_sample(worst, **kw)
                checks.append(Check("bisection finds the MM optimum", env, "", f"per-seed worst |exact_gap_norm| "
                                    f"of {v}", f"<= {C13_GAP_MAX}", verdict_at_most(iv, C13_GAP_MAX), iv,
                                    {"variant": v}))
            else:
                checks.append(Check("bisection finds the MM optimum", env, "", f"exact_gap_norm of {v}",
                                    "data present", NOT_TESTED, None, {"variant": v}))
            ret = seed_curves(runs, env=env, algorithm=v, metric="policy_return")
            seeds, cols = lam.index.intersection(ret.index), lam.columns.intersection(ret.columns)
            rho = pd.Series({sd: spearman(lam.loc[sd, cols].to_numpy(dtype=float),
                                          ret.loc[sd, cols].to_numpy(dtype=float)) for sd in seeds}, dtype=float)
            iv = one_sample(rho, **kw)
            checks.append(Check("return monotone in lambda", env, "", f"per-seed Spearman(lambda, return) of {v}",
                                f">= {C13_SPEARMAN_MIN}", verdict_at_least(iv, C13_SPEARMAN_MIN), iv, {"variant": v}))
    return _result("C13", rule, checks)


RULES = {"C1": rule_c1, "C2": rule_c2, "C3": rule_c3, "C4": rule_c4, "C5": rule_c5, "C6": rule_c6, "C7": rule_c7,
         "C8": rule_c8, "C9": rule_c9, "C10": rule_c10, "C11": rule_c11, "C12": rule_c12, "C13": rule_c13}
"""Claim id -> its rule ``(tables, settings) -> ClaimResult``."""


# ---------------------------------------------------------------------------------------- evaluate
def _clean_tables(tables: Mapping[str, pd.DataFrame | None]) -> dict[str, pd.DataFrame | None]:
    out: dict[str, pd.DataFrame | None] = {}
    for k, df in tables.items():
        if df is None:
            out[k] = None
        elif k == "dqfn":
            out[k] = clean_dqfn(df)
        elif k == "dqfn_curve":
            out[k] = df.copy()
        else:
            out[k] = clean_runs(df)
    return out


def evaluate(tables: Mapping[str, pd.DataFrame | None], settings: Settings | None = None,
             claims: Sequence[str] | None = None) -> list[ClaimResult]:
    """Every claim's verdict from the per-run tables.

    ``tables``: experiment name (mce, anti_rewards, iq, deceived_max, deceived_random, mmbe, entropy,
    strength) -> its runs table; ``"dqfn"`` -> dqfn_runs; ``"dqfn_curve"`` -> dqfn_noise_curve. A missing
    table or metric makes the claims that need it "not tested". ``claims``: a subset of ids (default all).
    """
    s = settings or Settings()
    t = _clean_tables(tables)
    ids = list(claims) if claims is not None else list(RULES)
    unknown = [c for c in ids if c not in RULES]
    if unknown:
        raise ValueError(f"claims: {unknown} unknown; expected ids among {list(RULES)}")
    return [RULES[c](t, s) for c in ids]


# ---------------------------------------------------------------------------------------- rendering
def to_dict(results: Sequence[ClaimResult]) -> dict[str, Any]:
    """``{claim id: ClaimResult.as_dict()}`` (JSON-able: floats rounded, NaN -> None)."""
    return {r.id: r.as_dict() for r in results}


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _fmt(iv: Interval | None, values: Mapping[str, Any]) -> tuple[str, str]:
    if iv is not None:
        if iv.n_seeds == 0 or not math.isfinite(iv.mean):
            return "-", "0"
        drop = f" (dropped {', '.join(map(str, iv.dropped))})" if iv.dropped else ""
        return f"{iv.mean:.3f} [{iv.low:.3f}, {iv.high:.3f}]", f"{iv.n_seeds}{drop}"
    if "share" in values:
        return f"share {values['share']:.3f}", str(values.get("n_seeds", ""))
    if "share_by_env" in values:
        return ", ".join(f"{e}: {x:.3f}" for e, x in values["share_by_env"].items() if x is not None), ""
    if "argmin_share" in values:
        best = sorted(((x, k) for k, x in values["argmin_share"].items() if x is not None), reverse=True)[:3]
        return ", ".join(f"{k} {x:.3f}" for x, k in best), str(values.get("n_seeds", ""))
    if "band_mean" in values:
        return f"{values['band_mean']:.3f}" if values["band_mean"] is not None else "-", str(values.get("n_seeds", ""))
    return "-", ""


def render_markdown(results: Sequence[ClaimResult], settings: Settings | None = None) -> str:
    """claims.md: a summary table, then per claim its wording, its rule in words, verdicts by scope, numbers."""
    s = settings or Settings()
    lines = [
        "# Claims C1-C13: verdicts by pre-registered rules", "",
        "Generated by `workflow/scripts/claims.py` with `reward_privacy.claims` (rules and thresholds are module "
        "constants, unit-tested in `tests/claims/test_claims_rules.py`); the numbers are in `claims.json`.", "",
        f"Each claim is decided by a fixed rule, stated below before its numbers. Per-seed values are, unless a rule "
        f"says otherwise, the mean over the constraint grid r >= {R_MIN} of one seed's runs. Intervals are 95% "
        f"percentile bootstraps over seeds ({s.n_boot} resamples, seed {s.seed}); two sides are compared on the "
        "seeds both have, resampled jointly. **holds** / **fails**: the interval lies on the claim's / the other "
        f"side of the threshold; **inconclusive**: it straddles the threshold (or fewer than {MIN_SEEDS} seeds); "
        "**not tested**: the data are missing. A claim over several envs, observers or parts holds if every part "
        "holds, fails if any fails.", "",
        "| id | verdict | claim |", "|---|---|---|"]
    for r in results:
        lines.append(f"| {r.id} | **{r.verdict}** | {_cell(r.claim)} |")
    lines.append("")
    for r in results:
        lines += [f"## {r.id}: {r.verdict}", "", f"**Claim.** {r.claim}", "", f"**Rule.** {r.rule}", ""]
        scopes = []
        if r.per_observer:
            scopes.append("by observer: " + ", ".join(f"{k} {v}" for k, v in r.per_observer.items()))
        if r.per_env:
            scopes.append("by env: " + ", ".join(f"{k} {v}" for k, v in r.per_env.items()))
        if len(r.per_part) > 1:
            scopes.append("by part: " + ", ".join(f"{k} {v}" for k, v in r.per_part.items()))
        if scopes:
            lines += ["**Verdicts.** " + "; ".join(scopes) + ".", ""]
        lines += ["| part | observer | env | statistic | estimate [95% CI] | n seeds | test | verdict |",
                  "|---|---|---|---|---|---|---|---|"]
        for c in r.checks:
            est, n = _fmt(c.interval, c.values)
            verdict = c.verdict if c.decisive else ("evidence" if c.verdict == EVIDENCE
                                                     else f"({c.verdict}; not judged)")
            lines.append(f"| {_cell(c.part)} | {_cell(c.observer or '-')} | {_cell(c.env or '-')} | "
                         f"{_cell(c.statistic)} | {_cell(est)} | {_cell(n)} | {_cell(c.test)} | {_cell(verdict)} |")
        lines.append("")
    return "\n".join(lines)
