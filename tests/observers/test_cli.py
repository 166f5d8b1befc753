"""``reward-privacy observe`` and ``reward-privacy score`` end to end on small files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from reward_privacy import metrics
from reward_privacy.cli import main
from reward_privacy.mdp import load_npz, save_npz

from .helpers import meir, random_mdp


@pytest.fixture
def files(tmp_path: Path) -> tuple[Path, Path]:
    mdp = random_mdp(0, n_states=8, n_actions=3, horizon=25)
    m = meir(mdp, 0.5)
    mdp.save(tmp_path / "mdp.npz")
    save_npz(tmp_path / "policy.npz", policy=m.policy, state_occupancy=m.state_occupancy,
             state_action_occupancy=m.state_action_occupancy)
    return tmp_path / "mdp.npz", tmp_path / "policy.npz"


def test_observe_then_score(files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mdp_f, pol_f = files
    out = tmp_path / "rec.npz"
    assert main(["observe", "--mdp", str(mdp_f), "--policy", str(pol_f), "--observer", "mce_exact",
                 "--seed", "0", "--out", str(out)]) == 0
    rec = load_npz(out)["reward"]
    capsys.readouterr()
    assert main(["score", "--mdp", str(mdp_f), "--recovered", str(out), "--policy", str(pol_f)]) == 0
    got = json.loads(capsys.readouterr().out)
    from reward_privacy.mdp import TabularMDP

    want = metrics.score(TabularMDP.load(mdp_f), rec)
    for k in ("pearson", "pearson_abs", "epic", "rollout", "rollout_unclipped"):
        assert got[k] == pytest.approx(want[k])
    assert got["pearson"] > 0.9999 and got["rollout"] == pytest.approx(1.0)
    assert 0.4 < got["policy_return"] < 0.6  # the MEIR policy meets its E_min fraction 0.5


def test_observe_with_demos_is_seeded(files: tuple[Path, Path], tmp_path: Path) -> None:
    mdp_f, pol_f = files
    outs = []
    for i, seed in enumerate((1, 1, 2)):
        out = tmp_path / f"r{i}.npz"
        assert main(["observe", "--mdp", str(mdp_f), "--policy", str(pol_f), "--observer", "mce_paper",
                     "--demos", "5", "--seed", str(seed), "--out", str(out)]) == 0
        outs.append(out.read_bytes())
    assert outs[0] == outs[1] and outs[0] != outs[2]


def test_observe_errors(files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mdp_f, _ = files
    bad = tmp_path / "bad.npz"
    save_npz(bad, policy=np.ones((8, 3)) / 3)
    assert main(["observe", "--mdp", str(mdp_f), "--policy", str(bad), "--observer", "mce_exact",
                 "--seed", "0", "--out", str(tmp_path / "x.npz")]) == 2
    assert "state_occupancy" in capsys.readouterr().err
