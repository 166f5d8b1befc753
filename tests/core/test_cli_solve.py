"""`reward-privacy solve`: the file it writes holds the right values; bad input exits 2 and writes nothing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import random_tabular_mdp

from reward_privacy import solvers
from reward_privacy.cli import main
from reward_privacy.mdp import TabularMDP, load_npz, save_npz

REPO = Path(__file__).resolve().parents[2]
KEYS = {"policy", "expected_return", "state_occupancy", "state_action_occupancy", "uniform_return"}


@pytest.fixture
def mdp_file(tmp_path: Path, rng: np.random.Generator) -> Path:
    m = random_tabular_mdp(rng, n_states=8, n_actions=3, horizon=15, gamma=0.95, density=0.5)
    f = tmp_path / "m.npz"
    # The documented minimal format: P, R, start, gamma, horizon.
    save_npz(f, P=m.P, R=m.reward, start=m.start, gamma=m.gamma, horizon=m.horizon)
    return f


def _check_output(mdp_path: Path, out_path: Path, beta: float) -> None:
    m = TabularMDP.load(mdp_path)
    out = load_npz(out_path)
    assert KEYS <= set(out)
    H, S, A = m.horizon, m.n_states, m.n_actions
    assert out["policy"].shape == (H, S, A)
    assert out["state_occupancy"].shape == (S,) and out["state_action_occupancy"].shape == (S, A)
    # Independent recomputation: soft VI at beta, backward evaluation for the return.
    pi = solvers.soft_vi(m, inverse_temperature=beta).policy
    np.testing.assert_allclose(out["policy"], pi, rtol=1e-12)
    V = solvers.policy_evaluation(m, pi)
    assert float(out["expected_return"]) == pytest.approx(m.start @ V[0], rel=1e-10)
    occ = solvers.occupancy(m, pi)
    np.testing.assert_allclose(out["state_occupancy"], occ.state, rtol=1e-12)
    np.testing.assert_allclose(out["state_action_occupancy"], occ.state_action, rtol=1e-12)
    assert out["state_occupancy"].sum() == pytest.approx(solvers.total_mass(m.gamma, H))
    V_uni = solvers.policy_evaluation(m, solvers.uniform_policy(m), stationary=True)
    assert float(out["uniform_return"]) == pytest.approx(m.start @ V_uni[0], rel=1e-10)
    assert float(out["expected_return"]) > float(out["uniform_return"])


def test_solve_in_process(mdp_file: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "deep" / "sol.npz"
    assert main(["solve", "--mdp", str(mdp_file), "--out", str(out)]) == 0
    assert "expected_return=" in capsys.readouterr().out
    _check_output(mdp_file, out, 250.0)
    # Same inputs, same bytes.
    out2 = tmp_path / "sol2.npz"
    assert main(["solve", "--mdp", str(mdp_file), "--out", str(out2)]) == 0
    assert out.read_bytes() == out2.read_bytes()
    # A different inverse temperature changes the policy.
    out3 = tmp_path / "sol3.npz"
    assert main(["solve", "--mdp", str(mdp_file), "--inverse-temperature", "2", "--out", str(out3)]) == 0
    _check_output(mdp_file, out3, 2.0)
    assert float(load_npz(out3)["inverse_temperature"]) == 2.0


def test_solve_subprocess(mdp_file: Path, tmp_path: Path) -> None:
    exe = Path(sys.executable).parent / "reward-privacy"
    if not exe.exists():
        exe = REPO / ".venv" / "bin" / "reward-privacy"
    out = tmp_path / "sol.npz"
    res = subprocess.run([str(exe), "solve", "--mdp", str(mdp_file), "--out", str(out)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    _check_output(mdp_file, out, 250.0)


@pytest.mark.parametrize("case", ["missing", "corrupt", "bad_mdp", "infinite", "bad_beta"])
def test_solve_errors(case: str, mdp_file: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "never.npz"
    args = ["solve", "--mdp", str(mdp_file), "--out", str(out)]
    expect = {"missing": "no such file", "corrupt": "not a readable .npz", "bad_mdp": "P: row",
              "infinite": "horizon: None", "bad_beta": "--inverse-temperature"}[case]
    if case == "missing":
        args[2] = str(tmp_path / "nope.npz")
    elif case == "corrupt":
        mdp_file.write_bytes(mdp_file.read_bytes()[:100])
    elif case in ("bad_mdp", "infinite"):
        d = load_npz(mdp_file)
        if case == "bad_mdp":
            d["P"][2, 1, 0] += 0.3
        else:
            d["horizon"] = np.int64(0)
        save_npz(mdp_file, **d)
    else:
        args += ["--inverse-temperature", "-1"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("reward-privacy solve: error:") and expect in err, err
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [mdp_file]  # no temporary file left either


def test_usage_errors(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["solve", "--out", "x.npz"])
    assert exc.value.code == 2
    assert "--mdp" in capsys.readouterr().err
