"""``reward-privacy baseline dqfn`` writes the policy, occupancies, return and curve."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy import envs, solvers
from reward_privacy.cli import main
from reward_privacy.mdp import load_npz


def test_baseline_dqfn_cli(tmp_path) -> None:
    mdp = envs.make("frozen_lake", 0, size=5)
    mdp.save(tmp_path / "m.npz")
    argv = ["baseline", "dqfn", "--mdp", str(tmp_path / "m.npz"), "--sigma", "0.5", "--seed", "2",
            "--timesteps", "800", "--learning-starts", "200", "--target-update", "100",
            "--out", str(tmp_path / "d.npz")]
    assert main(argv) == 0
    d = load_npz(tmp_path / "d.npz", required=("policy", "state_occupancy", "state_action_occupancy",
                                               "expected_return", "curve"))
    assert d["policy"].shape == (25, 4)
    occ = solvers.occupancy(mdp, d["policy"], stationary=True)
    np.testing.assert_allclose(d["state_action_occupancy"], occ.state_action)
    assert float(d["expected_return"]) == pytest.approx(solvers.expected_return(occ.state_action, mdp.reward_sa))
    assert d["curve"].ndim == 2 and d["curve"].shape[1] == 2
    first = (tmp_path / "d.npz").read_bytes()
    assert main(argv) == 0
    assert (tmp_path / "d.npz").read_bytes() == first  # seeded end to end: same bytes


def test_baseline_dqfn_cli_bad_sigma(tmp_path, capsys) -> None:
    mdp = envs.make("frozen_lake", 0, size=5)
    mdp.save(tmp_path / "m.npz")
    rc = main(["baseline", "dqfn", "--mdp", str(tmp_path / "m.npz"), "--sigma", "-1", "--out", str(tmp_path / "d.npz")])
    assert rc == 2 and "sigma" in capsys.readouterr().err
