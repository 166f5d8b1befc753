"""Rendered reports kept in the repository: make nbconvert's HTML byte-stable across re-renders.

jupytext gives every cell of a converted notebook a random id, and nbconvert writes it into the HTML
(``id="cell-id=3f348710"``); ``stable_cell_ids`` numbers them in order instead, so the same notebook and
data give the same bytes (a committed report diffs only where its content changed).
"""

from __future__ import annotations

import re

__all__ = ["stable_cell_ids"]

_CELL_ID = re.compile(r'id="cell-id=[^"]*"')


def stable_cell_ids(html: str) -> str:
    """Replace each ``id="cell-id=..."`` by ``id="cell-id=cell-<k>"``, k = 0, 1, ... in document order."""
    counter = iter(range(10**9))
    return _CELL_ID.sub(lambda _: f'id="cell-id=cell-{next(counter)}"', html)
