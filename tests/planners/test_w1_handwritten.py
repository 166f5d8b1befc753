"""The hand-written W-1 trainer (``anti_rewards._w1_once``) against the torch autograd + Adam reference
(``anti_rewards._w1_once_torch``): same initial draws, same numbers.

The torch reference runs with one torch thread: MKL's summation order for some product shapes depends
on the thread count (so the reference itself differs between thread counts), and the hand-written
path always runs with one (as the pipeline's OMP_NUM_THREADS=1 jobs do).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from reward_privacy import anti_rewards, envs, planners

torch = pytest.importorskip("torch")

TOL = 1e-9


@pytest.fixture
def one_torch_thread() -> Iterator[None]:
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(n)


@pytest.fixture(scope="module")
def problems() -> dict[str, tuple]:
    out = {}
    for env, seed in (("random_mdp", 9), ("frozen_lake_5x5", 0)):
        mdp = envs.make(env, seed)
        ref = planners.reference(mdp)
        out[f"{env}-{seed}"] = (mdp, np.asarray(ref.rho_stoch_sa), ref)
    return out


def _both(mdp, x_star, seed, **kw):
    ref = anti_rewards._w1_once_torch(mdp, x_star, seed, **kw)
    fast = anti_rewards._w1_once(mdp, x_star, seed, **kw)
    return ref, fast


def _assert_same(ref, fast):
    (r_ref, e_ref, ef_ref), (r_fast, e_fast, ef_fast) = ref, fast
    assert r_fast.shape == r_ref.shape
    assert np.max(np.abs(r_fast - r_ref)) <= TOL
    assert abs(e_fast - e_ref) <= TOL
    assert abs(ef_fast - ef_ref) <= TOL


@pytest.mark.parametrize("problem", ["random_mdp-9", "frozen_lake_5x5-0"])
@pytest.mark.parametrize("hidden", [None, 32], ids=["linear", "nn"])
@pytest.mark.parametrize("action_encoding", [False, True], ids=["state", "state-action"])
def test_matches_torch_reference_short(problems, one_torch_thread, problem, hidden, action_encoding):
    mdp, x_star, _ = problems[problem]
    kw = dict(hidden=hidden, action_encoding=action_encoding, n_outer=5, n_inner=20, lr=0.1, norm=10.0)
    ref, fast = _both(mdp, x_star, 20240611, **kw)
    _assert_same(ref, fast)
    # The training moved the reward (not a vacuous comparison of two initial nets).
    r0, _, _ = anti_rewards._w1_once(mdp, x_star, 20240611, **{**kw, "n_outer": 1, "n_inner": 1})
    assert np.max(np.abs(fast[0] - r0)) > 1e-3


def test_matches_torch_reference_full_size(problems, one_torch_thread):
    """The authors' 51 x 150 steps (where a last-bit difference would have grown: the training
    amplifies a 1-ulp perturbation of the inputs to 1e-2 or more in r-)."""
    mdp, x_star, _ = problems["frozen_lake_5x5-0"]
    kw = dict(hidden=None, action_encoding=False, n_outer=51, n_inner=150, lr=0.1, norm=10.0)
    _assert_same(*_both(mdp, x_star, 7, **kw))


def test_default_path_and_no_side_effects(problems):
    """``make`` uses the hand-written path; it leaves torch's thread count and global RNG as it found
    them, and its numbers do not depend on the caller's thread count."""
    mdp, x_star, ref = problems["random_mdp-9"]
    kw = dict(hidden=32, action_encoding=True, n_outer=2, n_inner=10, lr=0.1, norm=10.0)
    n_threads = torch.get_num_threads()
    rng_state = torch.random.get_rng_state()
    a = anti_rewards.make("w1_nn", mdp, ref, rng=np.random.default_rng(3),
                          action_encoding=True, n_outer=2, n_inner=10)
    assert torch.get_num_threads() == n_threads
    assert torch.equal(torch.random.get_rng_state(), rng_state)
    seed = int(a.diagnostics["torch_seed"])
    results = []
    for threads in (1, 2):
        torch.set_num_threads(threads)
        try:
            results.append(anti_rewards._w1_once(mdp, x_star, seed, **kw)[0])
        finally:
            torch.set_num_threads(n_threads)
    np.testing.assert_array_equal(results[0], results[1])
    np.testing.assert_array_equal(a.reward, results[0])
