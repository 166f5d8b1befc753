"""Progress bars for long loops: a tqdm bar when asked for, a no-op object otherwise.

The library is quiet by default: every long-running function takes ``progress: bool = False`` and
passes it to :func:`bar`. The command line turns bars on with :func:`auto` (standard error is a
terminal), so Snakemake rule logs, CI and pipes never receive one. A bar never touches a random
stream or the order of any computation; it only writes to standard error.
"""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["MININTERVAL", "NullBar", "auto", "bar"]

MININTERVAL = 0.5  # seconds between two redraws of a bar


class NullBar:
    """The disabled bar: the tqdm methods the library calls, doing nothing."""

    disable = True

    def update(self, n: float = 1) -> None:
        """Do nothing."""

    def set_postfix_str(self, s: str = "", refresh: bool = True) -> None:
        """Do nothing."""

    def close(self) -> None:
        """Do nothing."""

    def __enter__(self) -> NullBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def auto() -> bool:
    """Whether the command line shows bars: standard error is an interactive terminal."""
    stream = sys.stderr
    try:
        return bool(stream is not None and stream.isatty())
    except (AttributeError, ValueError):  # replaced by an object without isatty, or closed
        return False


def bar(total: int | None, desc: str, enabled: bool, *, unit: str = "it") -> Any:
    """A tqdm bar of ``total`` steps on standard error when ``enabled``, else a :class:`NullBar`.

    The bar redraws at most every :data:`MININTERVAL` seconds and disappears when closed
    (``leave=False``), so a command's own output lines stay as they are.
    """
    if not enabled:
        return NullBar()
    from tqdm import tqdm  # imported only when a bar is shown

    return tqdm(total=total, desc=desc, unit=unit, mininterval=MININTERVAL, leave=False,
                dynamic_ncols=True, file=sys.stderr)
