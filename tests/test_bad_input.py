"""Bad input, one row each: a clear error that names the field (or the item) and writes nothing.

Rows go through the command line (exit code 2 and a message on stderr, no output file), the library
API (a ValueError naming the field) and the workflow's config validation (a dry run that fails with
the offending key named, before any job runs).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from reward_privacy import envs
from reward_privacy.cli import main
from reward_privacy.mdp import TabularMDP, save_npz

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def _good_arrays(S: int = 5, A: int = 2, H: int = 6) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    P = rng.random((S, A, S))
    P /= P.sum(-1, keepdims=True)
    start = np.zeros(S)
    start[0] = 1.0
    return {"P": P, "R": rng.uniform(-1, 1, S), "start": start, "gamma": np.float64(0.9), "horizon": np.int64(H)}


def _write_mdp(path: Path, **changes: object) -> Path:
    d = _good_arrays() | changes
    save_npz(path, **d)
    return path


@pytest.fixture(scope="module")
def good_mdp(tmp_path_factory) -> Path:
    return _write_mdp(tmp_path_factory.mktemp("mdp") / "good.npz")


def _bad_P_rowsum():
    P = _good_arrays()["P"].copy()
    P[1, 0, :] *= 1.5
    return P


def _bad_P_negative():
    P = _good_arrays()["P"].copy()
    P[2, 1, 0] -= 2.0 * P[2, 1, 0] + 0.1
    P[2, 1, 1] += 2.0 * abs(P[2, 1, 0]) + 0.0  # keep the row near 1; the negative entry is the fault
    return P


def _nan_reward():
    R = _good_arrays()["R"].copy()
    R[3] = np.nan
    return R


def _inf_reward():
    R = _good_arrays()["R"].copy()
    R[0] = np.inf
    return R


# (row id, changes to the MDP file, field the message must start with)
MDP_FILE_ROWS = [
    ("non-stochastic P", {"P": _bad_P_rowsum()}, "P:"),
    ("negative probability", {"P": _bad_P_negative()}, "P:"),
    ("NaN reward", {"R": _nan_reward()}, "reward:"),
    ("inf reward", {"R": _inf_reward()}, "reward:"),
    ("reward of the wrong shape", {"R": np.zeros(7)}, "reward:"),
    ("start of the wrong shape", {"start": np.ones(3) / 3}, "start:"),
    ("start not a distribution", {"start": np.array([0.5, 0.5, 0.5, 0.0, 0.0])}, "start:"),
    ("gamma above 1", {"gamma": np.float64(1.5)}, "gamma:"),
    ("gamma below 0", {"gamma": np.float64(-0.1)}, "gamma:"),
    ("fractional horizon", {"horizon": np.float64(2.5)}, "horizon"),
]


@pytest.mark.parametrize(("changes", "field"), [r[1:] for r in MDP_FILE_ROWS], ids=[r[0] for r in MDP_FILE_ROWS])
def test_bad_mdp_file_is_refused_by_the_cli(tmp_path, capsys, changes, field):
    mdp = _write_mdp(tmp_path / "bad.npz", **changes)
    out = tmp_path / "out.npz"
    assert main(["solve", "--mdp", str(mdp), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert field in err, err
    assert not out.exists()
    assert not list(tmp_path.glob(".out.npz*"))  # no temporary left behind either


def test_horizon_zero_is_refused_by_the_api():
    d = _good_arrays()
    with pytest.raises(ValueError, match=r"^horizon: 0 is not allowed"):
        TabularMDP(d["P"], d["R"], 0.9, 0, d["start"])


@pytest.mark.parametrize("kind", ["truncated", "garbage", "missing keys"])
def test_unreadable_npz(tmp_path, capsys, good_mdp, kind):
    bad = tmp_path / "bad.npz"
    if kind == "truncated":
        bad.write_bytes(good_mdp.read_bytes()[:200])
    elif kind == "garbage":
        bad.write_bytes(b"not a zip file at all" * 10)
    else:
        save_npz(bad, P=np.eye(3)[:, None, :])
    out = tmp_path / "out.npz"
    assert main(["solve", "--mdp", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and ("npz" in err or "missing keys" in err), err
    assert not out.exists()


def test_missing_mdp_file(tmp_path, capsys):
    out = tmp_path / "out.npz"
    assert main(["solve", "--mdp", str(tmp_path / "nope.npz"), "--out", str(out)]) == 2
    assert "no such file" in capsys.readouterr().err
    assert not out.exists()


# ---------------------------------------------------------------------- planner inputs
@pytest.fixture(scope="module")
def fl_mdp(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("fl") / "fl.npz"
    envs.make("frozen_lake_5x5", 0).save(path)
    return path


PLAN_ROWS = [
    ("E_min above E*", ["--planner", "mm", "--anti-reward", "tau_kl", "--e-min", "1e6"], "feasible"),
    ("E_min not finite", ["--planner", "mm", "--anti-reward", "tau_kl", "--e-min=nan"], "finite"),
    ("negative beta", ["--planner", "mmbe", "--anti-reward", "tau_kl", "--fraction", "0.5", "--beta=-1"], "beta"),
    ("zero modes", ["--planner", "mm_mix", "--anti-reward", "w1_linear", "--fraction", "0.5", "--modes", "0"],
     "modes"),
    ("fraction outside [0, 1]", ["--planner", "meir", "--fraction", "1.5"], "fraction"),
]


@pytest.mark.parametrize(("args", "word"), [r[1:] for r in PLAN_ROWS], ids=[r[0] for r in PLAN_ROWS])
def test_bad_plan_arguments(tmp_path, capsys, fl_mdp, args, word):
    out = tmp_path / "plan.npz"
    rc = main(["plan", "--mdp", str(fl_mdp), *args, "--seed", "0", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert word in err, err
    assert not out.exists()


UNKNOWN_NAME_ROWS = [
    ("unknown planner", ["plan", "--planner", "mm_typo", "--fraction", "0.5", "--seed", "0"], "mm_typo"),
    ("unknown anti-reward", ["plan", "--planner", "mm", "--anti-reward", "kl_typo", "--fraction", "0.5",
                             "--seed", "0"], "kl_typo"),
    ("unknown observer", ["observe", "--observer", "mce_typo", "--seed", "0"], "mce_typo"),
    ("seed given as a string", ["plan", "--planner", "meir", "--fraction", "0.5", "--seed", "abc"], "--seed"),
]


@pytest.mark.parametrize(("args", "word"), [r[1:] for r in UNKNOWN_NAME_ROWS], ids=[r[0] for r in UNKNOWN_NAME_ROWS])
def test_unknown_names_on_the_command_line(tmp_path, capsys, fl_mdp, args, word):
    out = tmp_path / "x.npz"
    extra = ["--mdp", str(fl_mdp), "--out", str(out)]
    if args[0] == "observe":
        extra += ["--policy", str(fl_mdp)]
    with pytest.raises(SystemExit) as exc:
        main([*args, *extra])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert word in err and "choose from" in err or "invalid int" in err, err
    assert not out.exists()


def test_unknown_environment(tmp_path, capsys):
    out = tmp_path / "env.npz"
    assert main(["env", "four_rooms_typo", "--seed", "0", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "four_rooms_typo" in err and "random_mdp" in err, err  # lists what exists
    assert not out.exists()


def test_cyber_version_out_of_range():
    with pytest.raises(ValueError, match="version"):
        envs.make("cyber_mtd", 10)


def test_missing_cyber_data_file(monkeypatch):
    from reward_privacy.envs import cyber_mtd

    monkeypatch.setattr(cyber_mtd, "DATA_FILE", "no_such_file.csv")
    with pytest.raises(ValueError, match="no_such_file.csv not found"):
        envs.make("cyber_mtd", 0)


# ------------------------------------------------------------------------- workflow config
def _config_with(tmp_path: Path, edit) -> Path:
    cfg = yaml.safe_load((REPO / "config" / "paper.yaml").read_text())
    edit(cfg)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def _set(path: list, value):
    def edit(cfg):
        node = cfg
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return edit


def _del(path: list):
    def edit(cfg):
        node = cfg
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]
    return edit


CONFIG_ROWS = [
    ("unknown environment in config", _set(["envs", "random_mdp", "make"], "random_typo"), "random_typo"),
    ("unknown planner in config", _set(["algorithms", "meir", "planner"], "meir_typo"), "meir_typo"),
    ("unknown anti-reward in config", _set(["algorithms", "mm_tau_kl", "anti_reward"], "kl_typo"), "kl_typo"),
    ("unknown observer in an experiment", _set(["experiments", "mce", "observers"], ["mce_typo"]), "mce_typo"),
    ("config key of the wrong type", _set(["grid", "min_fraction"], "a tenth"), "a tenth"),
    ("unknown config key (typo)", _set(["grid", "fractionz"], [0.5]), "fractionz"),
    ("seeds given as strings", _set(["experiments", "mce", "envs", "random_mdp"], ["9", "54"]), "'9'"),
    ("empty seed list", _set(["experiments", "mce", "envs", "random_mdp"], []), "random_mdp"),
    ("negative beta in config", _set(["algorithms", "mmbe_tau_kl_b01", "beta"], -0.1), "-0.1"),
    ("zero modes in config", _set(["algorithms", "mm_mix_w1_n5", "n_modes"], 0), "n_modes"),
]


@pytest.mark.parametrize(("edit", "word"), [r[1:] for r in CONFIG_ROWS], ids=[r[0] for r in CONFIG_ROWS])
def test_bad_config_fails_before_any_job(tmp_path, edit, word):
    bad = _config_with(tmp_path, edit)
    res = subprocess.run(
        [SNAKEMAKE, "-n", "--snakefile", str(REPO / "Snakefile"), "--configfile", str(bad),
         "--replace-workflow-config", "--directory", str(tmp_path / "run"), "--cores", "1"],
        capture_output=True, text=True, timeout=300, cwd=REPO,
    )
    assert res.returncode != 0
    text = res.stdout + res.stderr
    assert word in text, text[-3000:]
    assert not (tmp_path / "run" / "results").exists()
