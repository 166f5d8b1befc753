"""Progress bars: quiet by default and off a terminal, written when asked for, never change a result."""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pytest

from reward_privacy import progress, solvers
from reward_privacy.cli import main
from reward_privacy.mdp import TabularMDP, save_npz

from conftest import random_tabular_mdp

ROOT = Path(__file__).resolve().parents[2]
DQFN_TINY = dict(total_timesteps=1_200, learning_starts=300, target_update_interval=200, train_horizon=25,
                 curve_every=400)


class _Tty(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


@pytest.fixture(scope="module")
def mdp() -> TabularMDP:
    return random_tabular_mdp(np.random.default_rng(5), n_states=9, n_actions=3, horizon=25)


@pytest.fixture(scope="module")
def demo(mdp: TabularMDP) -> np.ndarray:
    """The state occupancy of a soft-optimal policy (a demonstration every MCE-IRL observer accepts)."""
    return solvers.solve(mdp, inverse_temperature=2.0).state_occupancy


def _quiet_then_loud(capsys: pytest.CaptureFixture[str], fn, desc: str):
    """Run ``fn(progress)`` off, then on; assert nothing / a bar named ``desc`` on stderr; both results."""
    capsys.readouterr()
    off = fn(False)
    err_off = capsys.readouterr().err
    on = fn(True)
    err_on = capsys.readouterr().err
    assert err_off == "", err_off
    assert desc in err_on and "%|" in err_on, err_on
    return off, on


def test_disabled_bar_writes_nothing_and_auto_follows_the_terminal(monkeypatch, capsys) -> None:
    with progress.bar(10, "quiet", False) as b:
        b.update(3)
        b.set_postfix_str("x")
    assert isinstance(b, progress.NullBar) and capsys.readouterr().err == ""
    assert progress.auto() is False  # pytest's captured stderr is not a terminal
    monkeypatch.setattr("sys.stderr", _Tty())
    assert progress.auto() is True
    monkeypatch.setattr("sys.stderr", None)
    assert progress.auto() is False


def test_enabled_bar_writes_to_stderr(capsys) -> None:
    with progress.bar(4, "loud", True) as b:
        b.update(4)
    err = capsys.readouterr().err
    assert "loud" in err and "0/4" in err  # drawn when made; redrawn at most every MININTERVAL s
    assert err.endswith("\r")  # cleared when closed: the command's own output lines follow


def test_mce_paper_same_floats_with_and_without_bar(mdp, demo, capsys) -> None:
    from reward_privacy.observers import mce_paper

    occ = np.stack([demo, demo[::-1] + 0.01])

    def fit(p: bool) -> mce_paper.BatchFit:
        return mce_paper.fit_batch_info(mdp, occ, [0, 1], max_iter=40, progress=p)

    off, on = _quiet_then_loud(capsys, fit, "MCE-IRL (2 runs)")
    for f in ("rewards", "n_iter", "converged", "linf", "grad_norm"):
        assert getattr(off, f).tobytes() == getattr(on, f).tobytes(), f
    assert off.n_iter.max() == 40  # the loop ran its iterations (not a trivial early stop)


@pytest.mark.parametrize("method", ["newton", "lbfgs"])
def test_mce_exact_same_floats_with_and_without_bar(mdp, demo, capsys, method: str) -> None:
    from reward_privacy.observers import mce_exact

    off, on = _quiet_then_loud(capsys, lambda p: mce_exact.fit(mdp, demo, method=method, progress=p),
                               f"MCE-IRL exact ({method})")
    assert off[0].tobytes() == on[0].tobytes() and off[1] == on[1]


def test_mce_imitation_same_floats_with_and_without_bar(mdp, demo, capsys) -> None:
    from reward_privacy.observers import mce_imitation

    off, on = _quiet_then_loud(capsys, lambda p: mce_imitation.train(mdp, demo, seed=2, max_iter=15, progress=p),
                               "MCE-IRL (imitation)")
    assert off[0].tobytes() == on[0].tobytes() and off[2] == on[2]


def test_iq_learn_same_floats_with_and_without_bar(mdp, capsys) -> None:
    from reward_privacy.observers import iq_learn
    from reward_privacy.rollout import sample_trajectories

    pi = solvers.solve(mdp, inverse_temperature=2.0).policy
    tr = [sample_trajectories(mdp, pi, 4, np.random.default_rng(b)) for b in range(2)]
    off, on = _quiet_then_loud(capsys, lambda p: iq_learn.fit_batch(mdp, tr, [0, 1], n_updates=60, progress=p),
                               "IQ-Learn (2 runs)")
    for a, b in zip(off, on):
        assert a.reward.tobytes() == b.reward.tobytes() and a.diagnostics == b.diagnostics


def test_dqfn_same_floats_with_and_without_bar(mdp, capsys) -> None:
    from reward_privacy.baselines import dqfn

    off, on = _quiet_then_loud(capsys, lambda p: dqfn.train(mdp, sigma=1.0, seed=3, progress=p, **DQFN_TINY),
                               "DQFN sigma=1 seed=3")
    for f in ("policy", "state_occupancy", "curve"):
        assert getattr(off, f).tobytes() == getattr(on, f).tobytes(), f
    assert off.diagnostics["n_updates"] == on.diagnostics["n_updates"] > 0


def test_dqfn_batched_same_floats_with_and_without_bar(mdp, capsys) -> None:
    from reward_privacy.baselines import dqfn_batched

    off, on = _quiet_then_loud(
        capsys, lambda p: dqfn_batched.train_batch(mdp, sigmas=[0.0, 1.0], seeds=[0, 1], progress=p, **DQFN_TINY),
        "DQFN (2 runs in lockstep)",
    )
    for a, b in zip(off, on):
        assert a.policy.tobytes() == b.policy.tobytes() and a.curve.tobytes() == b.curve.tobytes()
        assert a.diagnostics["final_loss"] == b.diagnostics["final_loss"]


@pytest.mark.parametrize("name", ["mce_paper", "mce_imitation", "mce_exact", "irl_max", "irl_random", "iq_learn"])
def test_every_observer_takes_progress(mdp, demo, capsys, name: str) -> None:
    from reward_privacy import observers
    from reward_privacy.rollout import sample_trajectories

    if name == "iq_learn":
        pi = solvers.solve(mdp, inverse_temperature=2.0).policy
        kw = dict(trajectories=sample_trajectories(mdp, pi, 4, np.random.default_rng(0)), n_updates=30)
    else:
        kw = dict(state_occupancy=demo, max_iter=20)
    off, on = _quiet_then_loud(capsys, lambda p: observers.observe(name, mdp, seed=1, progress=p, **kw),
                               "IQ-Learn" if name == "iq_learn" else "MCE-IRL")
    assert off.reward.tobytes() == on.reward.tobytes()


def test_cli_observe_quiet_off_a_terminal_and_shows_a_bar_on_one(mdp, demo, tmp_path, monkeypatch, capsys) -> None:
    mdp.save(tmp_path / "mdp.npz")
    save_npz(tmp_path / "pol.npz", state_occupancy=demo)
    argv = ["observe", "--mdp", str(tmp_path / "mdp.npz"), "--policy", str(tmp_path / "pol.npz"),
            "--observer", "mce_exact", "--out"]
    capsys.readouterr()
    assert main(argv + [str(tmp_path / "a.npz")]) == 0
    quiet = capsys.readouterr()
    assert quiet.err == "" and "observer=mce_exact" in quiet.out
    monkeypatch.setattr(progress, "auto", lambda: True)  # as if stderr were a terminal
    assert main(argv + [str(tmp_path / "b.npz")]) == 0
    loud = capsys.readouterr()
    assert "MCE-IRL exact" in loud.err and "MCE-IRL" not in loud.out
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_cli_baseline_dqfn_quiet_off_a_terminal(mdp, tmp_path, capsys) -> None:
    mdp.save(tmp_path / "mdp.npz")
    capsys.readouterr()
    assert main(["baseline", "dqfn", "--mdp", str(tmp_path / "mdp.npz"), "--sigma", "0", "--timesteps", "400",
                 "--learning-starts", "200", "--target-update", "100", "--out", str(tmp_path / "d.npz")]) == 0
    assert capsys.readouterr().err == ""


def test_workflow_scripts_never_turn_bars_on() -> None:
    # Rule logs keep their own progress lines only: no script asks for a bar or runs the CLI.
    offenders = []
    for f in sorted((ROOT / "workflow" / "scripts").glob("*.py")):
        text = f.read_text()
        if re.search(r"progress\s*=\s*(True|progress\.auto)|progress\.auto\(|reward_privacy\.cli|from tqdm", text):
            offenders.append(f.name)
    assert offenders == []
