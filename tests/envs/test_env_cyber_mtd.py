"""Cyber Security: the shipped data, the code's version mixing and draws, the paper variant."""

from __future__ import annotations

import numpy as np
import pytest

import env_reference as ref
from reward_privacy.envs import cyber_mtd as cm


def test_the_shipped_csv_has_250_network_major_rows():
    cols = cm.load_configs()
    assert all(len(v) == 250 for v in cols.values())
    np.testing.assert_array_equal(cols["ad_network"], np.repeat(np.arange(10), 25))
    np.testing.assert_array_equal(cols["config_seed"], np.tile(np.arange(25), 10))
    X = cm.config_data()
    assert X.shape == (10, 25, 1, 3)
    np.testing.assert_array_equal(X[3, 7, 0], [cols[k][3 * 25 + 7] for k in cm.FEATURES])
    assert int((cols["attacker_cum_reward"] > 6000).sum()) == 7  # the 'won the network' outliers


def test_versions_mix_two_to_four_networks():
    perm = np.random.RandomState(0).permutation(25)  # the seed-0 shuffle of the 25 reshaped rows
    flat = (perm[:, None] * 10 + np.arange(10)).ravel()  # original flat config index, shuffled order
    for v in cm.VERSIONS:
        _, net = cm.version_configs(v)
        np.testing.assert_array_equal(net, flat[25 * v:25 * (v + 1)] // 25)
        assert 2 <= len(set(net.tolist())) <= 4
    assert set(cm.version_configs(0)[1].tolist()) == {0, 1, 2, 7}


@pytest.mark.parametrize("version", range(10))  # every version: the bits must not depend on the host's BLAS
def test_code_mdp_equals_the_literal_global_stream_procedure(version):
    with ref.global_numpy_state_kept():
        P, R = ref.cyber_mtd(cm.config_data(), version)
    mdp = cm.cyber_mtd(version)
    np.testing.assert_array_equal(mdp.P, P)
    np.testing.assert_array_equal(mdp.reward, R)


def test_code_mdp_structure():
    mdp = cm.cyber_mtd(0)
    assert (mdp.n_states, mdp.n_actions, mdp.horizon, mdp.gamma) == (50, 6, 100, 0.99)
    np.testing.assert_allclose(mdp.start, 1 / 50)
    assert np.all(np.abs(mdp.P.sum(-1) - 1) <= 1e-12)
    a = np.arange(6)
    assert np.all(mdp.P[:, a, a] >= 0.35 - 1e-12) and np.all(mdp.P[:, a, a ^ 1] >= 0.35 - 1e-12)
    # exactly one landing state per (s, a) carries the extra 0.012
    extra = mdp.P - 0.006
    extra[:, a, a] -= 0.344
    extra[:, a, a ^ 1] -= 0.344
    assert np.all((np.abs(extra) > 1e-3).sum(-1) == 1)
    F, _ = cm.version_configs(0)
    v = (F / np.linalg.norm(F, axis=0)) @ [0.8, 0.0, 0.2]
    np.testing.assert_allclose(mdp.reward[1::2], v, atol=1e-12)
    delta = mdp.reward[1::2] - mdp.reward[0::2]
    assert np.all((delta >= 0) & (delta < 0.2))
    # spec 1.4 item 7: reward ranges of v0 and v2
    lo_hi = {0: (-0.17, 0.86), 2: (-0.11, 0.28)}
    for ver, (lo, hi) in lo_hi.items():
        r = cm.cyber_mtd(ver).reward
        assert round(r.min(), 2) == lo and round(r.max(), 2) == hi


def test_version_10_and_missing_data_are_refused(monkeypatch):
    with pytest.raises(ValueError, match=r"version: 10 is out of range; allowed: 0\.\.9"):
        cm.cyber_mtd(10)
    with pytest.raises(ValueError, match="network"):
        cm.cyber_mtd_paper(-1)
    with pytest.raises(ValueError, match="weights"):
        cm.cyber_mtd(0, weights="0.8")
    with pytest.raises(ValueError, match="noise"):
        cm.cyber_mtd_paper(0, noise=1.5)
    monkeypatch.setattr(cm, "DATA_FILE", "no_such_file.csv")
    with pytest.raises(ValueError, match="no_such_file.csv not found"):
        cm.cyber_mtd(0)


@pytest.mark.parametrize("network", range(10))
def test_paper_variant(network):
    mdp = cm.cyber_mtd_paper(network)
    assert (mdp.n_states, mdp.n_actions) == (50, 50)
    cols = cm.load_configs()
    rows = cols["ad_network"] == network
    att, conn = cols["attacker_cum_reward"][rows], cols["n_connections"][rows]
    # switching to configuration j never lands on another configuration
    cfg = np.arange(50) // 2
    off_target = cfg[None, :, None] != cfg[None, None, :]
    assert np.all(mdp.P[np.broadcast_to(off_target, mdp.P.shape)] == 0)
    np.testing.assert_allclose(mdp.P.sum(-1), 1, atol=1e-12)
    # value decreasing in the attacker's reward (one network only: its own 25 configurations)
    v = mdp.reward[1::2]
    expect = -0.8 * att / np.linalg.norm(att) + 0.2 * conn / np.linalg.norm(conn)
    np.testing.assert_allclose(v, expect, atol=1e-12)
    i, j = np.nonzero((conn[:, None] == conn[None, :]) & (att[:, None] > att[None, :]))
    assert len(i) > 0 and np.all(v[i] < v[j])
    assert np.corrcoef(v, att)[0, 1] < 0
    delta = mdp.reward[1::2] - mdp.reward[0::2]
    assert np.all((delta >= 0) & (delta < 0.2))
