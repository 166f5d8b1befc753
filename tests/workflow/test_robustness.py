"""The smoke DAG survives SIGKILL mid-run, and --cores 1 gives the same bytes as --cores 2."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

from workflow_helpers import DETERMINISM_TARGETS, REPO, SNAKEMAKE, smoke_run


def _outputs(root: Path) -> dict[str, bytes]:
    """Every .csv / .json / .npz the table branch wrote under results/ and paper_tables/."""
    out = {}
    for sub in ("results", "paper_tables"):
        for p in (root / sub).rglob("*"):
            if p.is_file() and p.suffix in (".csv", ".json", ".npz") and "benchmarks" not in p.parts:
                out[str(p.relative_to(root))] = p.read_bytes()
    return out


def _partial_files(root: Path) -> list[str]:
    """Temporary files of an atomic write (``.NAME.tmpPID``) left anywhere in the outputs."""
    return [str(p) for sub in ("results", "paper_tables") for p in (root / sub).rglob(".*.tmp*")]


def test_cores_1_equals_cores_2(tmp_path, smoke_dir_again) -> None:
    res = subprocess.run(
        [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), *DETERMINISM_TARGETS, "--cores", "1",
         "--configfile", str(REPO / "config" / "smoke.yaml"), "--directory", str(tmp_path), "--quiet", "rules"],
        capture_output=True, text=True, timeout=900,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    one, two = _outputs(tmp_path), _outputs(smoke_dir_again)
    assert len(one) >= 20 and set(one) == set(two)
    assert [k for k in one if one[k] != two[k]] == []


def test_sigkill_mid_run_then_rerun_equals_uninterrupted(tmp_path, smoke_dir_again) -> None:
    cmd = [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), *DETERMINISM_TARGETS, "--cores", "2",
           "--configfile", str(REPO / "config" / "smoke.yaml"), "--directory", str(tmp_path), "--quiet", "rules"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 600
    try:  # kill once some private policies exist but before the tables do
        while time.monotonic() < deadline and proc.poll() is None:
            if len(list((tmp_path / "results" / "policies").rglob("*.npz"))) >= 3:
                break
            time.sleep(0.2)
        assert proc.poll() is None, "the run finished before it could be interrupted"
        os.killpg(proc.pid, signal.SIGKILL)  # snakemake and every job it started
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert not (tmp_path / "paper_tables" / "table3_vs_meir.csv").exists()
    # What snakemake tells a user after a kill: remove the stale lock, rerun the incomplete jobs.
    unlock = subprocess.run([*cmd, "--unlock"], capture_output=True, text=True, timeout=300)
    assert unlock.returncode == 0, unlock.stderr[-3000:]
    res = subprocess.run([*cmd, "--rerun-incomplete"], capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _partial_files(tmp_path) == []
    killed, clean = _outputs(tmp_path), _outputs(smoke_dir_again)
    assert set(killed) == set(clean)
    assert [k for k in killed if killed[k] != clean[k]] == []
