"""How the benchmark scripts write ``benchmarks/results/``: each JSON names the command that regenerates it.

``command(script)`` is the invocation as run from the repository root with the Makefile's virtual
environment (``.venv/bin/python benchmarks/bench_x.py`` plus the arguments given);
``write_json(path, obj, script)`` adds it as the top-level ``"command"`` (and the machine as ``"host"``) and writes the file atomically
(a temporary file in the same folder, then a rename), so a killed benchmark never leaves half a file.
Not a benchmark itself: ``make bench`` runs ``benchmarks/bench_*.py`` only.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
PYTHON = ".venv/bin/python"  # the Makefile's interpreter, relative to the repository root

__all__ = ["PYTHON", "ROOT", "command", "write_json", "write_text"]


def command(script: str | os.PathLike, argv: Sequence[str] | None = None) -> str:
    """``.venv/bin/python benchmarks/<script> <argv...>`` (``argv`` defaults to ``sys.argv[1:]``; shell-quoted)."""
    rel = Path(script).resolve().relative_to(ROOT).as_posix()
    args = list(sys.argv[1:] if argv is None else argv)
    return shlex.join([PYTHON, rel, *args])


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically (temporary file beside it, then ``os.replace``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(
    path: str | os.PathLike, obj: dict[str, Any], script: str | os.PathLike, *, argv: Sequence[str] | None = None,
    **dumps: Any,
) -> str:
    """Write ``obj`` with ``"command"`` set to :func:`command` and ``"host"`` (the machine the numbers came
    from, ``reward_privacy.run_provenance.host_info``; unless ``obj`` has one) as JSON, atomically; returns
    the command.

    ``dumps`` go to ``json.dumps`` (default: ``indent=2, sort_keys=True``).
    """
    from reward_privacy.run_provenance import host_info

    cmd = command(script, argv)
    text = json.dumps({"host": host_info(), **obj, "command": cmd}, **{"indent": 2, "sort_keys": True, **dumps}) + "\n"
    write_text(path, text)
    return cmd
