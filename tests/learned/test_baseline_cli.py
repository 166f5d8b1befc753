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


def test_dqfn_compare_tau_kl_at_e_dp() -> None:
    from reward_privacy import observers
    from reward_privacy import experiments as dqfn_compare
    from reward_privacy.baselines import dqfn

    mdp = envs.make("frozen_lake", 0, size=5)
    res = dqfn.train(mdp, sigma=0.5, seed=0, total_timesteps=1500, learning_starts=300, target_update_interval=200)
    out = dqfn_compare.compare(mdp, res, observer="mce_exact", anti_rewards={"tau_kl": {}})
    assert out["e_dp"] == pytest.approx(res.expected_return)
    # MM meets its (clipped) constraint E_min = E_dp
    assert out["tau_kl_e_min"] >= min(out["e_dp"], out["e_star"]) - 1e-9
    assert out["tau_kl_return"] == pytest.approx(out["tau_kl_e_min"], abs=1e-3)
    # the DQFN score is the observer's on the DQFN policy's exact state occupancy
    rec = observers.observe("mce_exact", mdp, state_occupancy=res.state_occupancy, seed=0)
    assert out["dqfn_pearson"] == pytest.approx(np.corrcoef(rec.state_reward, mdp.reward)[0, 1], abs=1e-9)
