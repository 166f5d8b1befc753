"""Regressions for TabularMDP input handling: copies, and named errors for odd types."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy.mdp import TabularMDP


def _parts(S: int = 4, A: int = 2):
    P = np.full((S, A, S), 1.0 / S)
    return P, np.linspace(-1, 1, S), np.full(S, 1.0 / S)


def test_caller_arrays_stay_writable_and_unaliased():
    P, R, mu = _parts()
    mdp = TabularMDP(P, R, 0.9, 5, mu)
    assert P.flags.writeable and R.flags.writeable and mu.flags.writeable
    R[0] = 100.0
    assert mdp.reward[0] == -1.0
    with pytest.raises(ValueError):
        mdp.reward[0] = 3.0  # the MDP's own copy is read-only


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"grid_shape": (-2, -2)}, "grid_shape"),
        ({"grid_shape": 5}, "grid_shape"),
        ({"horizon": "abc"}, "horizon"),
        ({"horizon": [3]}, "horizon"),
        ({"horizon": 2.5}, "horizon"),
        ({"reward": ["a", "b", "c", "d"]}, "reward"),
        ({"P": "not an array"}, "P"),
        ({"start": None}, "start"),
    ],
)
def test_odd_types_name_the_field(changes, field):
    P, R, mu = _parts()
    kw = {"P": P, "reward": R, "gamma": 0.9, "horizon": 5, "start": mu} | changes
    with pytest.raises(ValueError, match=rf"^{field}:"):
        TabularMDP(**kw)


def test_file_with_fractional_or_vector_horizon_is_rejected(tmp_path):
    P, R, mu = _parts()
    d = TabularMDP(P, R, 0.9, 5, mu).to_arrays()
    for bad in (np.float64(2.5), np.array([3, 4])):
        with pytest.raises(ValueError, match="horizon"):
            TabularMDP.from_arrays(d | {"horizon": bad})


def test_atomic_write_removes_a_killed_writers_temporary_but_keeps_a_live_ones(tmp_path):
    """A job killed mid-write leaves ``.NAME.tmpPID``; the rerun's write of the same file removes it."""
    import os
    import subprocess
    import sys

    from reward_privacy.mdp import atomic_write_bytes

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    target = tmp_path / "seed_0.json"
    stale = tmp_path / f".seed_0.json.tmp{dead_pid}"
    live = tmp_path / f".seed_0.json.tmp{os.getppid()}"  # the parent process is alive
    other = tmp_path / f".seed_1.json.tmp{dead_pid}"  # another file's temporary: not ours to remove
    for f in (stale, live, other):
        f.write_bytes(b"half")
    atomic_write_bytes(target, b"whole")
    assert target.read_bytes() == b"whole"
    assert not stale.exists() and live.exists() and other.exists()
