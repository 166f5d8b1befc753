"""How the benchmark scripts write ``benchmarks/results/``: each JSON names the command that regenerates it.

``command(script)`` is the invocation as run from the repository root with the Makefile's virtual
environment (``.venv/bin/python benchmarks/bench_x.py`` plus the arguments given);
``write_json(path, obj, script)`` adds it as the top-level ``"command"``, the machine as ``"host"`` and
its speed at that moment as ``"host_speed"`` (:func:`host_speed`), and writes the file atomically (a
temporary file in the same folder, then a rename), so a killed benchmark never leaves half a file.

``host_speed()`` times a fixed workload that uses none of this library (NumPy BLAS and elementwise,
torch batched products, plain Python; one thread, CPU seconds, fastest of 3). The same code's CPU time
varies by up to 2x between days on a shared virtual machine; two results files' times are comparable
only as far as their ``host_speed`` agree. It is an indication, not a calibration: on one machine its
parts themselves moved by up to 1.7x within minutes (the plain-Python part most).
``python benchmarks/_results.py`` prints it.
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

__all__ = ["PYTHON", "ROOT", "command", "host_speed", "write_json", "write_text"]


def command(script: str | os.PathLike, argv: Sequence[str] | None = None) -> str:
    """``.venv/bin/python benchmarks/<script> <argv...>`` (``argv`` defaults to ``sys.argv[1:]``; shell-quoted)."""
    rel = Path(script).resolve().relative_to(ROOT).as_posix()
    args = list(sys.argv[1:] if argv is None else argv)
    return shlex.join([PYTHON, rel, *args])


def host_speed(repeats: int = 3) -> dict[str, float]:
    """CPU seconds (fastest of ``repeats``) of four fixed pieces of work, one thread each: ``blas`` 200
    products of 200 x 200 float64 matrices (NumPy's BLAS), ``elementwise`` 10 passes of exp and log over
    10^6 float64 in [1, 2] (NumPy), ``torch`` 100 batched float64 products (11, 81, 50) x (11, 50, 256), ``python``
    3 x 10^6 iterations of a plain loop; ``total`` their sum. Larger means a slower host."""
    import time

    import numpy as np
    import torch
    from threadpoolctl import threadpool_limits

    rng = np.random.default_rng(0)
    M, C = rng.normal(size=(200, 200)), np.empty((200, 200))
    x, y = rng.uniform(1.0, 2.0, 10**6), np.empty(10**6)
    a = torch.from_numpy(rng.normal(size=(11, 81, 50)))
    b = torch.from_numpy(rng.normal(size=(11, 50, 256)))
    c = torch.empty((11, 81, 256), dtype=torch.float64)

    # every output is preallocated: a fresh process's page faults would otherwise be timed too
    def blas() -> None:
        for _ in range(200):
            np.matmul(M, M, out=C)

    def elementwise() -> None:
        for _ in range(10):
            np.exp(x, out=y)
            np.log(y, out=y)

    def torch_bmm() -> None:
        for _ in range(100):
            torch.bmm(a, b, out=c)

    def python() -> None:
        t = 0
        for i in range(3 * 10**6):
            t += i

    out = {}
    n_threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with threadpool_limits(1):
            for name, f in (("blas", blas), ("elementwise", elementwise), ("torch", torch_bmm), ("python", python)):
                f()
                times = []
                for _ in range(repeats):
                    c0 = time.process_time()
                    f()
                    times.append(time.process_time() - c0)
                out[name] = min(times)
    finally:
        torch.set_num_threads(n_threads)
    out["total"] = sum(out.values())
    return out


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
    """Write ``obj`` with ``"command"`` set to :func:`command`, ``"host"`` (the machine the numbers came
    from, ``reward_privacy.run_provenance.host_info``) and ``"host_speed"`` (:func:`host_speed`, measured
    now; each unless ``obj`` has one) as JSON, atomically; returns the command.

    ``dumps`` go to ``json.dumps`` (default: ``indent=2, sort_keys=True``).
    """
    from reward_privacy.run_provenance import host_info

    cmd = command(script, argv)
    head = {"host": obj["host"] if "host" in obj else host_info(),
            "host_speed": obj["host_speed"] if "host_speed" in obj else host_speed()}
    text = json.dumps({**head, **obj, "command": cmd}, **{"indent": 2, "sort_keys": True, **dumps}) + "\n"
    write_text(path, text)
    return cmd


if __name__ == "__main__":
    print(json.dumps(host_speed(), indent=2))
