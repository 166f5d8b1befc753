"""Atomic, deterministic file writers shared by the workflow scripts and notebooks.

- ``write_json``: sorted keys, fixed float formatting by ``json`` (repr, shortest round-trip), a final
  newline; numpy scalars/arrays are turned into plain Python first, non-finite floats into ``null``.
- ``write_csv``: a ``pandas.DataFrame`` (or list of dict rows) with ``float_format="%.6g"``-free
  ``repr`` floats, ``\\n`` line ends, no index.
- ``write_text``: any text, atomically.
All writes go to a temporary file in the same folder and are renamed into place, so a killed job never
leaves a half-written output that Snakemake would take for complete.
"""

from __future__ import annotations

import io
import json
import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from reward_privacy.mdp import atomic_write_bytes

__all__ = ["jsonable", "read_json", "write_csv", "write_json", "write_text"]


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy types turned into Python ones and NaN/inf into ``None`` (recursively)."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if obj is None or isinstance(obj, (int, str)):
        return obj
    raise ValueError(f"jsonable: value of type {type(obj).__name__} ({obj!r:.80}) is not JSON-serialisable; "
                     "expected dict, list, tuple, numpy array/scalar, float, int, str, bool or None")


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def write_json(path: str | os.PathLike, obj: Any) -> None:
    """Write ``obj`` as JSON with sorted keys and a 1-space indent, atomically and deterministically."""
    text = json.dumps(jsonable(obj), sort_keys=True, indent=1, allow_nan=False)
    write_text(path, text + "\n")


def read_json(path: str | os.PathLike) -> Any:
    """Read a JSON file; a missing or unparsable file raises with the path in the message."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None


def write_csv(path: str | os.PathLike, rows: Any, columns: Iterable[str] | None = None) -> None:
    """Write a DataFrame (or a list of dict rows) as CSV atomically: no index, ``\\n`` line ends.

    ``columns`` fixes the column order (and is required to be a subset of the data's columns).
    Floats are written with ``repr`` (shortest round-trip), so equal values give equal bytes.
    """
    import pandas as pd

    df = rows if isinstance(rows, pd.DataFrame) else pd.DataFrame(list(rows))
    if columns is not None:
        columns = list(columns)
        missing = [c for c in columns if c not in df.columns]
        if missing:
            raise ValueError(f"write_csv: columns {missing} are not in the data; it has {list(df.columns)}")
        df = df[columns]
    buf = io.StringIO()
    df.to_csv(buf, index=False, lineterminator="\n")
    write_text(path, buf.getvalue())
