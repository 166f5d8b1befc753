"""The workbench's helpers: seeded bootstrap, deterministic atomic JSON, byte-stable figures."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from reward_privacy import io_utils, plotting, stats  # noqa: E402


def test_bootstrap_is_seeded_and_brackets_the_mean():
    v = np.random.default_rng(3).normal(0.5, 0.2, size=8)
    a, b = stats.bootstrap_ci(v, seed=1), stats.bootstrap_ci(v, seed=1)
    assert a == b
    assert a.low <= a.mean <= a.high and a.n == 8
    assert a.mean == pytest.approx(v.mean())
    c = stats.bootstrap_ci(v, seed=2)
    assert c != a  # another seed, another interval


def test_bootstrap_coverage_near_nominal():
    """Over many samples of 20 seeds from N(0, 1), the 95% percentile interval covers 0 about 95% of the time."""
    rng = np.random.default_rng(0)
    cover = []
    for k in range(300):
        ci = stats.bootstrap_ci(rng.normal(size=20), n_boot=2000, seed=k)
        cover.append(ci.low <= 0.0 <= ci.high)
    assert 0.88 <= np.mean(cover) <= 0.98


def test_bootstrap_edge_cases_and_errors():
    assert stats.bootstrap_ci(np.array([0.3])) == stats.CI(0.3, 0.3, 0.3, 1)
    assert np.isnan(stats.bootstrap_ci(np.array([np.nan])).mean)
    with pytest.raises(ValueError, match="confidence"):
        stats.bootstrap_ci(np.ones(3), confidence=1.5)
    with pytest.raises(ValueError, match="per_run"):
        stats.seed_means(np.ones(3))


def test_write_json_sorted_deterministic_and_strict(tmp_path):
    p = tmp_path / "x.json"
    io_utils.write_json(p, {"b": np.float64(1.5), "a": np.arange(3), "c": float("nan")})
    first = p.read_bytes()
    io_utils.write_json(p, {"c": float("nan"), "a": [0, 1, 2], "b": 1.5})
    assert p.read_bytes() == first
    assert list(json.loads(first)) == ["a", "b", "c"] and json.loads(first)["c"] is None
    assert not list(tmp_path.glob(".x.json.tmp*"))
    with pytest.raises(ValueError, match="not JSON-serialisable"):
        io_utils.write_json(tmp_path / "y.json", {"f": object()})
    assert not (tmp_path / "y.json").exists()


def test_read_json_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        io_utils.read_json(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        io_utils.read_json(bad)


def test_figures_are_byte_stable(tmp_path):
    def draw(stem):
        plotting.setup()
        fig, ax = plt.subplots(figsize=(3, 2))
        x = np.linspace(0, 1, 11)
        plotting.band(ax, x, x**2, x**2 - 0.1, x**2 + 0.1, label="band")
        plotting.threshold_diagonal(ax)
        return plotting.savefig(fig, stem)

    a = draw(tmp_path / "a")
    b = draw(tmp_path / "b")
    for pa, pb in zip(a, b, strict=True):
        assert pa.read_bytes() == pb.read_bytes() and pa.stat().st_size > 1000
