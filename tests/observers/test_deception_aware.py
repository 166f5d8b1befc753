"""IRL^max / IRL^random: the occupancy filter and the observers built on it."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy.observers import deception_aware, observe

from .helpers import grid_mdp, meir, random_mdp


def _two_blob_occupancy(mdp) -> np.ndarray:
    """High occupancy in two separated corners of the grid, a stronger one in the top-left."""
    ij = mdp.grid_coords()
    x = 0.01 + 3.0 * np.exp(-((ij[:, 0]) ** 2 + ij[:, 1] ** 2)) + 2.0 * np.exp(
        -((ij[:, 0] - 3) ** 2 + (ij[:, 1] - 4) ** 2)
    )
    return x * (5.0 / x.sum())


def test_grid_max_keeps_the_top_cluster_with_the_original_mass() -> None:
    mdp = grid_mdp(0)  # 4 x 5
    x = _two_blob_occupancy(mdp)
    out, diag = deception_aware.filter_occupancy(mdp, x, "max", np.random.default_rng(0))
    kept = np.flatnonzero(out)
    ij = mdp.grid_coords()[kept]
    assert out.sum() == pytest.approx(x.sum())
    assert np.argmax(x) in kept  # the cluster holding the most visited cell
    assert np.all(ij.sum(axis=1) <= 3)  # only the top-left blob
    assert np.all(x[kept] >= np.percentile(x, 70))
    np.testing.assert_allclose(out[kept] / out[kept].sum(), x[kept] / x[kept].sum())  # shape kept
    assert diag["cluster_rank"] == 0
    raw, _ = deception_aware.filter_occupancy(mdp, x, "max", np.random.default_rng(0), renormalise=False)
    np.testing.assert_allclose(raw[kept], x[kept])


def test_grid_random_is_seeded_and_picks_either_cluster() -> None:
    mdp = grid_mdp(0)
    x = _two_blob_occupancy(mdp)
    picks = set()
    for seed in range(8):
        a, da = deception_aware.filter_occupancy(mdp, x, "random", np.random.default_rng(seed))
        b, _ = deception_aware.filter_occupancy(mdp, x, "random", np.random.default_rng(seed))
        assert np.array_equal(a, b)
        assert a.sum() == pytest.approx(x.sum())
        picks.add(da["cluster_rank"])
    assert picks == {0, 1}


def test_non_grid_keeps_one_state() -> None:
    mdp = random_mdp(0, n_states=10)
    x = np.random.default_rng(1).random(10)
    out, _ = deception_aware.filter_occupancy(mdp, x, "max", np.random.default_rng(0))
    assert np.flatnonzero(out).tolist() == [int(np.argmax(x))]
    assert out.sum() == pytest.approx(x.sum())
    chosen = {int(np.flatnonzero(deception_aware.filter_occupancy(mdp, x, "random", np.random.default_rng(s))[0])[0])
              for s in range(20)}
    assert chosen <= set(np.flatnonzero(x >= np.percentile(x, 70)).tolist()) and len(chosen) > 1
    with pytest.raises(ValueError, match="strategy"):
        deception_aware.filter_occupancy(mdp, x, "min", np.random.default_rng(0))


def test_irl_max_observer_runs_mce_on_the_filtered_occupancy() -> None:
    mdp = grid_mdp(1, rows=3, cols=4, horizon=20)
    m = meir(mdp, 0.6)
    res = observe("irl_max", mdp, state_occupancy=m.state_occupancy, seed=0, irl="mce_exact", max_iter=200)
    filtered, _ = deception_aware.filter_occupancy(mdp, m.state_occupancy, "max", np.random.default_rng(0))
    direct = observe("mce_exact", mdp, state_occupancy=filtered, max_iter=200)
    assert np.all(np.isfinite(res.reward))
    np.testing.assert_allclose(res.reward, direct.reward)
    # the most visited kept states get the highest recovered reward
    assert int(np.argmax(res.reward)) in np.flatnonzero(filtered)
    assert res.name == "irl_max" and res.diagnostics["irl"] == "mce_exact"
    res_p = observe("irl_random", mdp, state_occupancy=m.state_occupancy, seed=3, max_iter=20)
    assert res_p.reward.shape == (12,) and res_p.name == "irl_random"
    with pytest.raises(ValueError, match="irl"):
        observe("irl_max", mdp, state_occupancy=m.state_occupancy, irl="iq_learn")
