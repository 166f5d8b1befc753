"""The authors' ``temporary_seed`` semantics on a local legacy ``numpy.random.RandomState``.

The authors' generators draw from numpy's *global* legacy stream inside ``temporary_seed(seed)``
(``original_code.md`` section 0.4):

- on entry: ``backup = randint(2**32 - 1, dtype=uint32)`` from the current stream, then ``seed(seed)``;
- on exit: ``seed(backup)``.

Nesting therefore matters: after an inner block exits, the stream continues from ``seed(b)`` where ``b``
was drawn from the *outer* seeded stream. :class:`LegacyStream` reproduces exactly this on its own
``RandomState`` so that the global numpy state is never touched. The stream's state before the
outermost block (the "ambient" state) only decides what happens after that block exits, which no
generator here uses; it is fixed (``RandomState(0)``) so every call is deterministic.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import numpy as np

__all__ = ["LegacyStream"]

_BACKUP_HIGH = 2**32 - 1  # the authors' exclusive bound for the backup draw


class LegacyStream:
    """A private stand-in for numpy's global legacy stream (``np.random.*`` functions)."""

    def __init__(self, ambient_seed: int = 0) -> None:
        self.rs = np.random.RandomState(ambient_seed)

    @contextlib.contextmanager
    def temporary_seed(self, seed: int) -> Iterator[np.random.RandomState]:
        """``with stream.temporary_seed(seed) as rs:`` - the authors' context manager, locally."""
        backup = self.rs.randint(_BACKUP_HIGH, dtype=np.uint32)
        self.rs.seed(int(seed))
        try:
            yield self.rs
        finally:
            self.rs.seed(int(backup))
