"""TabularMDP: validation of every field, derived views, and the .npz round trip."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from conftest import random_tabular_mdp

from reward_privacy.mdp import TabularMDP, load_npz, rbf_features, save_npz, state_features


def _parts(rng: np.random.Generator, S: int = 5, A: int = 3) -> dict:
    P = rng.random((S, A, S))
    P /= P.sum(-1, keepdims=True)
    start = np.full(S, 1.0 / S)
    return dict(P=P, reward=rng.normal(size=S), gamma=0.9, horizon=7, start=start)


# ---------------------------------------------------------------- validation
def _bad_P_rows(d):
    d["P"] = d["P"].copy()
    d["P"][1, 2, 0] += 0.01
    return d


def _neg_P(d):
    P = d["P"].copy()
    P[0, 0, 0] -= 0.5
    P[0, 0, 1] += 0.5  # row still sums to 1
    d["P"] = P
    return d


def _set(arr_key, idx, value):
    def f(d):
        a = np.array(d[arr_key], dtype=float)
        a[idx] = value
        d[arr_key] = a
        return d

    return f


def _key(k, v):
    def f(d):
        d[k] = v(d) if callable(v) else v
        return d

    return f


BAD = {
    "row_not_stochastic": (_bad_P_rows, "P", "sums to"),
    "negative_P": (_neg_P, "P", "negative"),
    "nan_P": (_set("P", (0, 0, 0), np.nan), "P", "NaN"),
    "inf_P": (_set("P", (0, 1, 2), np.inf), "P", "NaN or inf"),
    "P_2d": (_key("P", lambda d: d["P"][:, 0, :]), "P", "shape"),
    "P_not_square": (_key("P", lambda d: d["P"][:, :, :-1]), "P", "shape"),
    "P_empty": (_key("P", np.zeros((0, 2, 0))), "P", "shape"),
    "nan_reward": (_set("reward", 2, np.nan), "reward", "NaN"),
    "inf_reward": (_set("reward", 0, -np.inf), "reward", "inf"),
    "reward_shape": (_key("reward", np.zeros(4)), "reward", "shape (4,)"),
    "reward_sa_shape": (_key("reward", np.zeros((5, 2))), "reward", "shape (5, 2)"),
    "start_shape": (_key("start", np.full(4, 0.25)), "start", "shape"),
    "start_not_summing": (_key("start", np.full(5, 0.3)), "start", "distribution"),
    "start_negative": (_key("start", np.array([1.5, -0.5, 0, 0, 0])), "start", "distribution"),
    "start_nan": (_key("start", np.array([np.nan, 1, 0, 0, 0])), "start", "distribution"),
    "gamma_above": (_key("gamma", 1.5), "gamma", "[0, 1]"),
    "gamma_below": (_key("gamma", -0.1), "gamma", "[0, 1]"),
    "gamma_nan": (_key("gamma", float("nan")), "gamma", "[0, 1]"),
    "gamma_string": (_key("gamma", "high"), "gamma", "not a number"),
    "gamma_one_infinite": (lambda d: {**d, "gamma": 1.0, "horizon": None}, "gamma", "infinite"),
    "horizon_zero": (_key("horizon", 0), "horizon", "0"),
    "horizon_negative": (_key("horizon", -3), "horizon", "-3"),
    "horizon_float": (_key("horizon", 2.5), "horizon", "2.5"),
    "horizon_bool": (_key("horizon", True), "horizon", "True"),
    "grid_wrong_size": (_key("grid_shape", (2, 3)), "grid_shape", "(2, 3)"),
    "grid_three_dims": (_key("grid_shape", (5, 1, 1)), "grid_shape", "(5, 1, 1)"),
    "baseline_unknown": (_key("baseline", "median"), "baseline", "median"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_validation_names_field(case: str, rng: np.random.Generator) -> None:
    mutate, field, fragment = BAD[case]
    d = mutate(_parts(rng))
    with pytest.raises(ValueError) as exc:
        TabularMDP(**d)
    msg = str(exc.value)
    assert msg.startswith(f"{field}:"), msg
    assert fragment in msg, msg


def test_valid_inputs_accepted_and_frozen(rng: np.random.Generator) -> None:
    d = _parts(rng)
    d["P"][0, 0] = np.eye(5)[0] * (1 - 5e-9) + 1e-9  # within the 1e-8 row tolerance
    m = TabularMDP(**{**d, "horizon": np.int64(7), "grid_shape": (5, 1), "baseline": "zero"})
    assert m.horizon == 7 and isinstance(m.horizon, int)
    assert m.grid_shape == (5, 1)
    assert m.n_states == 5 and m.n_actions == 3
    with pytest.raises(ValueError):
        m.P[0, 0, 0] = 0.5  # read-only arrays
    with pytest.raises(AttributeError):
        m.gamma = 0.5  # frozen dataclass
    inf = TabularMDP(**{**d, "horizon": None, "gamma": 0.0})
    assert inf.horizon is None
    TabularMDP(**{**d, "gamma": 1.0})  # gamma 1 is fine with a finite horizon


def test_reward_views(rng: np.random.Generator) -> None:
    m = random_tabular_mdp(rng, n_states=6, n_actions=4)
    assert m.reward_sa.shape == (6, 4)
    np.testing.assert_array_equal(m.reward_sa, np.repeat(m.reward[:, None], 4, axis=1))
    np.testing.assert_array_equal(m.state_reward, m.reward)
    msa = random_tabular_mdp(rng, n_states=6, n_actions=4, state_reward=False)
    np.testing.assert_array_equal(msa.reward_sa, msa.reward)
    np.testing.assert_allclose(msa.state_reward, msa.reward.mean(axis=1))


def test_replace_revalidates(small_mdp: TabularMDP) -> None:
    m2 = small_mdp.replace(gamma=0.5)
    assert m2.gamma == 0.5 and small_mdp.gamma == 0.9
    with pytest.raises(ValueError, match="^gamma:"):
        small_mdp.replace(gamma=2.0)


def test_grid_coords(rng: np.random.Generator) -> None:
    m = random_tabular_mdp(rng, n_states=6).replace(grid_shape=(2, 3))
    np.testing.assert_array_equal(m.grid_coords(), [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]])
    with pytest.raises(ValueError, match="^grid_shape:"):
        random_tabular_mdp(rng).grid_coords()


def test_features() -> None:
    X = rbf_features(20)
    assert X.shape == (20, 50)
    # A normal density of the state index: the peak value for a centre on a state is 1/sqrt(2 pi 0.25).
    mu = np.linspace(0, 20, 50)
    k = int(np.argmin(np.abs(mu - 10)))
    np.testing.assert_allclose(X[10, k], np.exp(-((10 - mu[k]) ** 2) / 0.5) / np.sqrt(np.pi / 2))
    assert np.linalg.matrix_rank(X) == 20  # S <= 50: full rank (original_code.md 0.1)
    assert np.linalg.matrix_rank(rbf_features(169)) == 50
    np.testing.assert_array_equal(state_features(7, "onehot"), np.eye(7))
    with pytest.raises(ValueError, match="kind"):
        state_features(7, "fourier")


# --------------------------------------------------------------------- .npz I/O
@pytest.mark.parametrize("horizon", [40, None])
@pytest.mark.parametrize("state_reward", [True, False])
def test_npz_round_trip(tmp_path, rng: np.random.Generator, horizon, state_reward: bool) -> None:
    m = random_tabular_mdp(rng, horizon=horizon, state_reward=state_reward)
    m = m.replace(name="rt/seed=3", baseline="zero", grid_shape=(3, 4))
    f1, f2 = tmp_path / "a.npz", tmp_path / "sub" / "b.npz"
    m.save(f1)
    m.save(f2)
    assert hashlib.sha256(f1.read_bytes()).digest() == hashlib.sha256(f2.read_bytes()).digest()
    back = TabularMDP.load(f1)
    for field in ("P", "reward", "start"):
        np.testing.assert_array_equal(getattr(back, field), getattr(m, field))
    assert (back.gamma, back.horizon, back.name, back.grid_shape, back.baseline) == (
        m.gamma, m.horizon, m.name, m.grid_shape, m.baseline
    )
    # Saving the loaded copy gives the same bytes again.
    f3 = tmp_path / "c.npz"
    back.save(f3)
    assert f3.read_bytes() == f1.read_bytes()
    assert not list(tmp_path.glob(".*tmp*"))  # the atomic write left no temporary file


def test_npz_minimal_keys(tmp_path, rng: np.random.Generator) -> None:
    """The CLI's documented format: P, R, start, gamma, horizon (0 = infinite)."""
    d = _parts(rng)
    save_npz(tmp_path / "m.npz", P=d["P"], R=d["reward"], start=d["start"], gamma=0.9, horizon=0)
    m = TabularMDP.load(tmp_path / "m.npz")
    assert m.horizon is None and m.name == "" and m.baseline == "uniform" and m.grid_shape is None


def test_load_errors(tmp_path, small_mdp: TabularMDP) -> None:
    good = tmp_path / "good.npz"
    small_mdp.save(good)
    data = good.read_bytes()
    trunc = tmp_path / "trunc.npz"
    trunc.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="trunc.npz: not a readable .npz"):
        TabularMDP.load(trunc)
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"\x00not a zip file at all" * 10)
    with pytest.raises(ValueError, match="junk.npz: not a readable .npz"):
        TabularMDP.load(junk)
    with pytest.raises(FileNotFoundError, match="no such file"):
        TabularMDP.load(tmp_path / "missing.npz")
    partial = tmp_path / "partial.npz"
    save_npz(partial, P=small_mdp.P, R=small_mdp.reward)
    with pytest.raises(ValueError, match=r"missing keys \['start', 'gamma', 'horizon'\]"):
        TabularMDP.load(partial)
    with pytest.raises(ValueError, match="missing keys"):
        load_npz(partial, required=("P", "zzz"))
    bad = tmp_path / "bad.npz"
    P = small_mdp.P.copy()
    P[0, 0, 0] += 0.1
    save_npz(bad, P=P, R=small_mdp.reward, start=small_mdp.start, gamma=0.9, horizon=5)
    with pytest.raises(ValueError, match=r"^P: row P\[0, 0, :\] sums to"):
        TabularMDP.load(bad)
