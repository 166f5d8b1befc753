"""protocol (measured effects of the switches) and evidence (recomputed deviation measurements)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from reward_privacy import evidence, protocol

REPO = Path(__file__).resolve().parents[2]


def _runs(values: dict[int, list[float]], env="e", algo="a", metric="pearson_abs", rs=(0.0, 0.5, 1.0)):
    rows = [{"env": env, "algorithm": algo, "observer": "o", "seed": s, "r": r, "metric": metric, "value": v}
            for s, vs in values.items() for r, v in zip(rs, vs)]
    return pd.DataFrame(rows)


def test_skip_effect_drops_exactly_the_skipped_seeds_and_ignores_r0():
    runs = _runs({0: [9.0, 0.2, 0.4], 1: [9.0, 0.6, 0.8], 2: [9.0, 1.0, 1.0]})
    skipped = pd.DataFrame([{"env": "e", "algorithm": "a", "seed": 2}])
    out = protocol.skip_effect(runs, skipped, switch="s", table="t", rows={"row": "a"},
                               metrics={"pearson": "pearson_abs"})
    assert len(out) == 1
    e = out.iloc[0]
    assert e["paper_profile_value"] == pytest.approx((0.3 + 0.7 + 1.0) / 3)  # r = 0 is not averaged
    assert e["alternative_value"] == pytest.approx(0.5)
    assert e["delta"] == pytest.approx(0.5 - 2.0 / 3)
    assert (e["n_seeds_paper"], e["n_seeds_alt"]) == (3, 2)
    none = protocol.skip_effect(runs, skipped.iloc[:0], switch="s", table="t", rows={"row": "a"},
                                metrics={"pearson": "pearson_abs"})
    assert none.empty
    assert "no printed cell moves" in protocol.effect_summary(none, "s")
    every = protocol.skip_effect(runs, pd.DataFrame([{"env": "e", "algorithm": "a", "seed": s} for s in range(3)]),
                                 switch="s", table="t", rows={"row": "a"}, metrics={"pearson": "pearson_abs"})
    assert np.isnan(every.iloc[0]["alternative_value"]) and every.iloc[0]["n_seeds_alt"] == 0
    assert "lose every seed" in protocol.effect_summary(every, "s")


def test_table_delta_and_point_delta():
    now = pd.DataFrame({"env": ["x", "y"], "algorithm": ["a", "a"], "metric": ["pearson"] * 2, "mean": [0.1, 0.2],
                        "n_seeds": [5, 5]})
    before = now.assign(mean=[0.3, 0.2])
    d = protocol.table_delta(now, before, switch="s", table="t", envs=["x"], how="h")
    assert d["delta"].tolist() == pytest.approx([0.2])
    runs_now = _runs({0: [0.1, 0.5, 0.5], 1: [0.3, 0.5, 0.5]}, algo="meir")
    runs_before = _runs({0: [0.9, 0.5, 0.5]}, algo="meir")
    p = protocol.point_delta(runs_now, runs_before, switch="m", algorithm="meir", r=0.0, metric="pearson_abs",
                             how="h")
    assert p.iloc[0]["delta"] == pytest.approx(0.9 - 0.2)
    assert "no table cell moves" in protocol.effect_summary(p, "m")
    md = protocol.render(pd.concat([d, p]), config_protocol={"kl_skip_check": "rho_star"})
    assert all(f"`{x.key}`" in md for x in protocol.DIFFERENCES)
    assert "`rho_star`" in md


def test_every_switch_of_the_schema_is_listed():
    import yaml

    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "config.schema.yaml").read_text())
    switches = set(schema["properties"]["protocol"]["properties"])
    assert switches == {d.key for d in protocol.DIFFERENCES if d.switch}
    for name, spec in schema["properties"]["protocol"]["properties"].items():
        assert spec["default"] == spec["enum"][1], f"{name}: the library default is the second (our) value"
    paper = yaml.safe_load((REPO / "config" / "paper.yaml").read_text())["protocol"]
    assert all(paper[k] == schema["properties"]["protocol"]["properties"][k]["enum"][0] for k in switches)


def test_evidence_measures_and_checks(tmp_path):
    runs = _runs({0: [1.0, 1.0, 0.0], 1: [0.0, 0.0, 0.0]}, metric="fit_converged")
    runs.to_csv(tmp_path / "runs.csv", index=False)
    spec = {"file": "runs.csv", "where": {"metric": "fit_converged"}, "r_min": 0.1, "stat": "share", "value": 0.25}
    assert evidence.measure(spec, tmp_path) == pytest.approx(0.25)
    assert evidence.measure({**spec, "stat": "count"}, tmp_path) == 1.0
    assert evidence.measure({**spec, "stat": "n_seeds"}, tmp_path) == 2.0
    assert evidence.measure({**spec, "r_min": None, "stat": "n"}, tmp_path) == 6.0
    assert np.isnan(evidence.measure({**spec, "where": {"metric": "nope"}}, tmp_path))
    ok = evidence.check({"status": "established", "reason": "r", "evidence": [spec]}, tmp_path)
    assert ok[0].ok
    bad = evidence.check({"status": "established", "reason": "r", "evidence": [{**spec, "value": 0.5}]}, tmp_path)
    assert not bad[0].ok
    with pytest.raises(ValueError, match="needs at least one"):
        evidence.check({"status": "established", "reason": "r"}, tmp_path)
    with pytest.raises(ValueError, match="status"):
        evidence.check({"status": "maybe", "reason": "r"}, tmp_path)
    with pytest.raises(ValueError, match="stat"):
        evidence.measure({**spec, "stat": "median"}, tmp_path)
    assert evidence.describe({"status": "argued", "reason": "because"}).startswith("**argued**")
