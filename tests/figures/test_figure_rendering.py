"""Figure builders: grid decoration of Four Rooms, and byte-stable renders of the new figures."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from reward_privacy import envs, plotting, replication  # noqa: E402
from reward_privacy.envs.four_rooms import four_rooms, room_index  # noqa: E402
from test_replication_cells import FIX, fixture_cells  # noqa: E402


def decor_of(mdp):
    return plotting.grid_decor(mdp.P, mdp.start, mdp.state_reward, mdp.grid_shape)


@pytest.mark.parametrize(("seed", "room_size", "n_doors"),
                         [(0, 4, None), (0, 4, "random"), (3, 4, "random"), (11, 4, None), (43, 6, None),
                          (5, 6, "random")])
def test_grid_decor_recovers_four_rooms_layout(seed, room_size, n_doors):
    mdp, lay = four_rooms(seed, room_size, n_doors, return_layout=True)
    d = decor_of(mdp)
    m = room_size
    np.testing.assert_array_equal(d.wall, lay.wall)
    door = np.zeros_like(lay.wall)
    door[lay.vertical_doors, m] = True
    door[m, lay.horizontal_doors] = True
    np.testing.assert_array_equal(d.door, door)
    rooms = room_index(lay.wall, m, m)
    assert len(d.room_means) == 4
    r = mdp.state_reward.reshape(mdp.grid_shape)
    # each decor room is one layout room, and its mean is that room's mean true reward
    for k in range(4):
        ids = np.unique(rooms[d.room == k])
        assert ids.size == 1 and ids[0] >= 0
        assert d.room_means[k] == pytest.approx(r[rooms == ids[0]].mean())


def test_grid_decor_without_walls_is_empty():
    fl = envs.make("frozen_lake_5x5", 0)
    d = decor_of(fl)
    assert not d.wall.any() and not d.door.any() and d.room_means.size == 0
    with pytest.raises(ValueError, match="match grid"):
        plotting.grid_decor(fl.P, fl.start, fl.state_reward, (4, 4))


def test_constraint_level():
    assert plotting.constraint_level(0.5, 1.0, 0.0) == 0.5
    assert plotting.constraint_level(2.0, 3.0, 1.0) == 0.5
    assert np.isnan(plotting.constraint_level(1.0, 1.0, 1.0))


def test_figure_legend_collects_labels_of_every_panel():
    fig, axes = plt.subplots(1, 2)
    axes[0].plot([0, 1], label="shared")
    axes[0].plot([0, 1], label="IRL^max on MM")
    axes[1].plot([0, 1], label="shared")
    axes[1].plot([0, 1], label="IRL^random on MM")
    plotting.figure_legend(fig, axes)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    plt.close(fig)
    assert labels == ["shared", "IRL^max on MM", "IRL^random on MM"]


def four_rooms_fixture():
    """An occupancy table and compare JSON shaped like fig3's inputs, on Four Rooms 9x9 seed 0."""
    mdp = four_rooms(0, 4)
    rows, cols = mdp.grid_shape
    s = np.arange(mdp.n_states)
    rng = np.random.default_rng(0)
    occ = pd.concat([pd.DataFrame({"algorithm": name, "state": s, "row": s // cols, "col": s % cols,
                                   "occupancy": rng.random(mdp.n_states) * mdp.start * 100})
                     for name in ("dqfn", "mm_tau", "meir")], ignore_index=True)
    meta = {"e_min": 0.4, "e_star": 1.0, "e_hat": 0.0, "sigma": 0.5, "seed": 0,
            "rows": {"dqfn": {"policy_return": 0.4}, "mm_tau": {"policy_return": 0.41}, "meir": {"policy_return": 0.5}},
            "clipped": {"meir": "E_dp below E_hat"}}
    return mdp, occ, meta


def render_twice(tmp_path, build):
    out = []
    for name in ("a", "b"):
        plotting.setup()
        out.append(plotting.savefig(build(), tmp_path / name))
    for pa, pb in zip(*out, strict=True):
        assert pa.read_bytes() == pb.read_bytes() and pa.stat().st_size > 1000
    return out[0]


def test_occupancy_figure_is_byte_stable_and_annotated(tmp_path):
    mdp, occ, meta = four_rooms_fixture()
    decor = decor_of(mdp)

    def build():
        return plotting.occupancy_figure(occ, decor, meta, names={"dqfn": "DQFN"}, env_label="four_rooms_9x9")

    render_twice(tmp_path, build)
    fig = build()
    texts = {t.get_text() for ax in fig.axes for t in ax.texts}
    title = fig._suptitle.get_text()
    n_images = sum(len(ax.images) for ax in fig.axes)
    n_cbar = len(fig.axes) - 3
    plt.close(fig)
    assert {f"{m:+.2f}" for m in decor.room_means} <= texts  # room means written
    assert "E_min = E_dp = 0.4 (r = 0.40)" in title and "sigma 0.5" in title
    assert n_images == 3 and n_cbar == 1


def test_occupancy_figure_without_decor_or_meta(tmp_path):
    _, occ, _ = four_rooms_fixture()
    render_twice(tmp_path, lambda: plotting.occupancy_figure(occ))


def test_replication_scatter_is_byte_stable_and_coloured_by_verdict(tmp_path):
    cells = fixture_cells()
    render_twice(tmp_path, lambda: plotting.replication_scatter(cells, replication.TOLERANCE,
                                                               labels=replication.VERDICT_LABELS))
    fig = plotting.replication_scatter(cells, replication.TOLERANCE, labels=replication.VERDICT_LABELS)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    colours = {matplotlib.colors.to_hex(line.get_color()) for ax in fig.axes for line in ax.lines
               if line.get_marker() not in (None, "None", "")}
    plt.close(fig)
    assert "protocol effect (3)" in legend and "within tolerance (3)" in legend
    assert "unexplained miss (1)" in legend and "not drawn: 1 cells without a value" in legend
    assert colours == {plotting.VERDICT_COLORS[v] for v in ("within", "documented", "protocol", "unexplained")}


def test_observer_strength_figure_is_byte_stable(tmp_path):
    s = pd.read_csv(FIX / "strength_summary.csv", keep_default_na=False, na_values=[""])
    t = replication.observer_strength_table(s)
    render_twice(tmp_path, lambda: plotting.observer_strength_figure(t, observers=["mce_paper", "iq_learn", "irl_max"]))
    fig = plotting.observer_strength_figure(t)
    n_rows = len({ax.get_subplotspec().rowspan.start for ax in fig.axes})
    plt.close(fig)
    assert n_rows == 4  # three metrics and the fit-convergence row (present for mce_paper)
