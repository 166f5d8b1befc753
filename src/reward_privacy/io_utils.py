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

__all__ = ["jsonable", "load_dataclass", "read_json", "save_dataclass", "write_csv", "write_json", "write_text"]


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


# ------------------------------------------------------------------ frozen dataclasses <-> .npz
_JSON_KEY = "__json__"


def save_dataclass(path: str | os.PathLike, obj: Any) -> None:
    """Save a dataclass instance: array-like fields as arrays, the others (dicts, str, None) as JSON.

    Deterministic bytes (``mdp.save_npz``); read back with ``load_dataclass(path, type(obj))``.
    """
    import dataclasses

    from reward_privacy.mdp import save_npz

    if not dataclasses.is_dataclass(obj):
        raise ValueError(f"save_dataclass: obj of type {type(obj).__name__} is not a dataclass instance")
    arrays: dict[str, np.ndarray] = {}
    other: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, (np.ndarray, float, int, np.floating, np.integer)) and not isinstance(v, bool):
            arrays[f.name] = np.asarray(v)
        else:
            other[f.name] = jsonable(v)
    arrays[_JSON_KEY] = np.asarray(json.dumps(other, sort_keys=True))
    save_npz(path, **arrays)


def load_dataclass(path: str | os.PathLike, cls: type) -> Any:
    """Rebuild ``cls(**fields)`` from ``save_dataclass``'s file; 0-d arrays become Python floats/ints."""
    from reward_privacy.mdp import load_npz

    d = load_npz(path)
    other = json.loads(str(d.pop(_JSON_KEY))) if _JSON_KEY in d else {}
    kwargs: dict[str, Any] = {}
    for k, v in d.items():
        kwargs[k] = v.item() if v.ndim == 0 else v
    kwargs.update(other)
    return cls(**kwargs)


# ------------------------------------------------------------------ small text tables
def _cells(df: Any) -> tuple[list[str], list[list[str]]]:
    cols = [str(c) for c in df.columns]
    rows = [["" if (isinstance(v, float) and not math.isfinite(v)) or v is None else str(v) for v in r]
            for r in df.itertuples(index=False, name=None)]
    return cols, rows


def table_markdown(df: Any, title: str = "", note: str = "") -> str:
    """A DataFrame as a GitHub-markdown table (cells as ``str``), with an optional title and note."""
    cols, rows = _cells(df)
    lines = [f"## {title}", ""] if title else []
    lines += ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    lines += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in rows]
    if note:
        lines += ["", note]
    return "\n".join(lines) + "\n"


def _tex_escape(s: str) -> str:
    for a, b in (("\\", r"\textbackslash{}"), ("_", r"\_"), ("%", r"\%"), ("&", r"\&"), ("#", r"\#")):
        s = s.replace(a, b)
    return s


def table_latex(df: Any, caption: str = "", note: str = "") -> str:
    """A DataFrame as a LaTeX ``tabular`` (booktabs rules), cells escaped."""
    cols, rows = _cells(df)
    lines = [r"\begin{table}[t]", r"\centering"]
    if caption:
        lines.append(r"\caption{" + _tex_escape(caption) + "}")
    lines += [r"\begin{tabular}{" + "l" * len(cols) + "}", r"\toprule",
              " & ".join(_tex_escape(c) for c in cols) + r" \\", r"\midrule"]
    lines += [" & ".join(_tex_escape(c) for c in r) + r" \\" for r in rows]
    lines += [r"\bottomrule", r"\end{tabular}"]
    if note:
        lines.append(r"\par\footnotesize " + _tex_escape(note))
    lines.append(r"\end{table}")
    return "\n".join(lines) + "\n"
