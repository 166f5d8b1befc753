"""The registry and the ``env`` subcommand: names, errors, determinism, global RNG, the spec's seeds."""

from __future__ import annotations

import numpy as np
import pytest

import env_reference as ref
from reward_privacy import envs
from reward_privacy.cli import main
from reward_privacy.mdp import TabularMDP

# original_code.md section 10 (seeds.txt), as (name, seeds, params)
SPEC_SEEDS = [
    ("frozen_lake_5x5", [0, 3, 12, 39, 46, 1, 2, 4], {}),
    ("frozen_lake_10x10", [0, 1, 2, 3, 4], {}),
    ("four_rooms_9x9", [11, 15, 18, 76, 79, 0, 1, 2, 3, 4], {}),
    ("four_rooms_13x13", [43, 76, 78, 79, 83], {}),
    ("random_mdp", [9, 54, 105, 189, 202, 0, 1, 2, 3, 4], {}),
    ("random_mdp", [0, 1, 2, 3, 4], {"n_actions": "4"}),  # DQFN's a_size 4
    ("cyber_security", list(range(10)), {}),
]
CASES = [(n, s, p) for n, seeds, p in SPEC_SEEDS for s in seeds]


def _same(a: TabularMDP, b: TabularMDP) -> None:
    for k, v in a.to_arrays().items():
        np.testing.assert_array_equal(b.to_arrays()[k], v, err_msg=k)


def test_names_and_aliases():
    ns = envs.names()
    for n in ("random_mdp", "frozen_lake", "four_rooms", "four_rooms_minigrid", "cyber_mtd", "cyber_mtd_paper",
              "frozen_lake_5x5", "frozen_lake_10x10", "four_rooms_9x9", "four_rooms_13x13", "cyber_security"):
        assert n in ns
    assert envs.make("four_rooms_13x13", 43).n_states == 169
    assert envs.make("frozen_lake_10x10", 0).n_states == 100
    _same(envs.make("cyber_security", 3), envs.make("cyber_mtd", 3))


def test_errors_list_what_exists():
    with pytest.raises(ValueError, match="unknown; known: random_mdp, frozen_lake"):
        envs.make("frozen", 0)
    with pytest.raises(ValueError, match=r"params: \['bogus'\] not accepted .*allowed: \['size'\]"):
        envs.make("frozen_lake", 0, bogus=1)
    with pytest.raises(ValueError, match="conflicts"):
        envs.make("four_rooms_9x9", 0, room_size=6)
    with pytest.raises(ValueError, match="version: 10"):
        envs.make("cyber_mtd", 10)
    with pytest.raises(ValueError, match="size: 40 is out of range; allowed: 3..20"):
        envs.make("frozen_lake", 0, size=40)


@pytest.mark.parametrize("name", envs.BASE_NAMES)
def test_make_is_deterministic_and_leaves_global_numpy_state_alone(name, tmp_path):
    with ref.global_numpy_state_kept():
        np.random.seed(1234)
        before = np.random.get_state()
        a = envs.make(name, 1)
        after = np.random.get_state()
    assert before[0] == after[0] and np.array_equal(before[1], after[1]) and before[2:] == after[2:]
    b = envs.make(name, 1)
    a.save(tmp_path / "a.npz")
    b.save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    assert np.all(np.abs(np.asarray(a.P_csr.sum(axis=1)) - 1) <= 1e-8)  # dense or sparse P
    assert a.features("rbf50").shape == (a.n_states, 50) and a.features("onehot").shape == (a.n_states,) * 2


@pytest.mark.parametrize("name,seed,params", CASES, ids=[f"{n}-{s}{'-a4' if p else ''}" for n, s, p in CASES])
def test_cli_writes_each_spec_environment(name, seed, params, tmp_path, capsys):
    out = tmp_path / "env.npz"
    argv = ["env", name, "--seed", str(seed), "--out", str(out)]
    for k, v in params.items():
        argv += ["--param", f"{k}={v}"]
    assert main(argv) == 0
    loaded = TabularMDP.load(out)
    _same(loaded, envs.make(name, seed, **{k: int(v) for k, v in params.items()}))
    assert loaded.name in capsys.readouterr().out


def test_cli_params_and_errors(tmp_path, capsys):
    out = tmp_path / "m.npz"
    assert main(["env", "four_rooms", "--seed", "11", "--param", "room_size=6", "--param", "n_doors=random",
                 "--out", str(out)]) == 0
    assert TabularMDP.load(out).grid_shape == (13, 13)
    assert main(["env", "four_rooms_minigrid", "--seed", "2", "--out", str(out)]) == 0
    assert TabularMDP.load(out).n_states == 361
    assert main(["env", "nope", "--seed", "0", "--out", str(out)]) == 2
    assert "known:" in capsys.readouterr().err
    assert main(["env", "frozen_lake", "--seed", "0", "--param", "size", "--out", str(out)]) == 2
    assert "key=value" in capsys.readouterr().err
