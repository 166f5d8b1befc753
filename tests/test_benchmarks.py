"""benchmarks/: every results JSON names the command that regenerates it; every script writes one.

Static checks only (no benchmark is run).
"""

from __future__ import annotations

import ast
import json
import re
import shlex
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks"
RESULTS = BENCH / "results"
SCRIPTS = sorted(BENCH.glob("bench_*.py"))
# Results written by something other than a benchmark script: file -> its writer (see benchmarks/README.md).
NOT_FROM_BENCH = {"dag.json": ROOT / "workflow" / "scripts" / "provenance.py"}


def _script_of(command: str) -> Path:
    """The ``benchmarks/bench_*.py`` a ``.venv/bin/python benchmarks/bench_x.py ...`` command runs."""
    words = shlex.split(command)
    assert len(words) >= 2 and words[0] == ".venv/bin/python", command
    return ROOT / words[1]


def test_there_are_scripts_and_results() -> None:
    assert len(SCRIPTS) >= 8 and len(list(RESULTS.glob("*.json"))) >= 9


@pytest.mark.parametrize("path", sorted(RESULTS.glob("*.json")), ids=lambda p: p.name)
def test_results_json_names_the_script_that_regenerates_it(path: Path) -> None:
    data = json.loads(path.read_text())
    assert isinstance(data, dict), path.name
    if path.name in NOT_FROM_BENCH:
        writer = NOT_FROM_BENCH[path.name]
        assert writer.exists() and path.name in writer.read_text(), (path.name, writer)
        return
    assert isinstance(data.get("command"), str), f"{path.name}: no top-level 'command'"
    script = _script_of(data["command"])
    assert script.parent == BENCH and script.name.startswith("bench_") and script.exists(), data["command"]
    assert path.name in script.read_text(), f"{script.name} does not name {path.name}"


def _written_results(script: Path) -> set[str]:
    """The results file names a script's source mentions (string literals ending .json / .csv)."""
    names = set()
    for node in ast.walk(ast.parse(script.read_text())):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            for word in node.value.replace("`", " ").split():
                if word.endswith((".json", ".csv")):
                    names.add(Path(word).name)
    return names


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_each_script_writes_json_with_its_command_atomically(script: Path) -> None:
    src = script.read_text()
    jsons = {n for n in _written_results(script) if n.endswith(".json")}
    assert jsons, f"{script.name} names no results JSON"
    assert any((RESULTS / n).exists() for n in jsons), (script.name, jsons)
    # Results go through benchmarks/_results.py (the command field, temporary file + rename), never a bare write.
    assert "from _results import" in src and "write_json(" in src, script.name
    # open( or .open( (a file), not subprocess.Popen( (a worker process)
    assert ".write_text(" not in src and not re.search(r"(?<!\w)open\(", src), f"{script.name} writes a file directly"
    assert 'if __name__ == "__main__":\n    raise SystemExit(' in src, f"{script.name}: exit status not returned"


def test_every_result_file_is_documented() -> None:
    readme = (BENCH / "README.md").read_text()
    for path in sorted(RESULTS.iterdir()):
        assert f"results/{path.name}" in readme, path.name
    for script in SCRIPTS:
        assert f"`{script.name}`" in readme, script.name


def test_results_helper_adds_the_command_and_replaces_atomically(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(BENCH))
    import _results

    out = tmp_path / "x.json"
    out.write_text("old")
    cmd = _results.write_json(out, {"a": 1}, BENCH / "bench_core.py", argv=["--repeats", "2 words"])
    assert cmd == ".venv/bin/python benchmarks/bench_core.py --repeats '2 words'"
    from reward_privacy.run_provenance import host_info

    got = json.loads(out.read_text())
    speed = got.pop("host_speed")
    assert got == {"a": 1, "command": cmd, "host": host_info()}
    assert sorted(speed) == ["blas", "elementwise", "python", "torch", "total"]
    assert all(v > 0 for v in speed.values()) and speed["total"] == pytest.approx(sum(speed.values()) - speed["total"])
    _results.write_json(out, {"a": 1, "host": "given", "host_speed": {"total": 1.0}}, BENCH / "bench_core.py", argv=[])
    got = json.loads(out.read_text())
    assert got["host"] == "given" and got["host_speed"] == {"total": 1.0}  # what the benchmark recorded wins
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.json"]  # no temporary file left behind
    monkeypatch.setattr(sys, "argv", ["benchmarks/bench_w1.py", "5"])
    assert _results.command(BENCH / "bench_w1.py") == ".venv/bin/python benchmarks/bench_w1.py 5"


def test_chained_ratio_cancels_the_days_host_speed(monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(BENCH))
    from bench_vs_anchor import REFERENCE_DAY_CPU_S, chained_ratio

    # On the reference day's host (anchor as fast as then) the chain is the direct ratio.
    assert chained_ratio(37.9, 3.83, 3.83, 1.9) == pytest.approx(37.9 / 1.9)
    # A host twice as slow today doubles both of today's times and leaves the chain unchanged,
    # while the direct ratio (authors' reference-day seconds over today's) halves.
    assert chained_ratio(37.9, 3.83, 2 * 3.0, 2 * 1.5) == pytest.approx(chained_ratio(37.9, 3.83, 3.0, 1.5))
    assert chained_ratio(60.1, 5.65, 5.65, 5.65) == pytest.approx(60.1 / 5.65)  # no speed-up: the day's ratio
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="ours_today"):
            chained_ratio(37.9, 3.83, 3.0, bad)
    assert all(a > b > 0 for a, b in REFERENCE_DAY_CPU_S.values())  # the authors' code was the slower one
