"""Committed HTML reports: random nbconvert cell ids are numbered, everything else is kept."""

from __future__ import annotations

from reward_privacy.reports import stable_cell_ids


def test_stable_cell_ids_numbers_ids_in_order_and_keeps_the_rest():
    a = '<div class="jp-Cell" id="cell-id=3f348710">x</div><div id="cell-id=c07b72b7"><p id="keep">y</p></div>'
    b = '<div class="jp-Cell" id="cell-id=0a1b2c3d">x</div><div id="cell-id=ffffffff"><p id="keep">y</p></div>'
    assert stable_cell_ids(a) == stable_cell_ids(b)
    assert stable_cell_ids(a) == ('<div class="jp-Cell" id="cell-id=cell-0">x</div>'
                                  '<div id="cell-id=cell-1"><p id="keep">y</p></div>')
    assert stable_cell_ids("no cells") == "no cells"
    assert stable_cell_ids(a.replace(">x<", ">z<")) != stable_cell_ids(b)  # content changes still show
