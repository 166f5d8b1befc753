"""workflow/snakemake_timers.py: Snakemake's scheduler starts a new wake-up timer on every call (pinned
here), the installed replacement keeps one pending at most, and both Snakefiles install it."""

from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "workflow"))

import snakemake_timers  # noqa: E402
from snakemake.scheduling import job_scheduler  # noqa: E402


class _Loop:
    """The two attributes of a JobScheduler that its re-evaluation timer touches."""

    def __init__(self) -> None:
        self._open_jobs = threading.Semaphore(0)


def _wakeups(loop: _Loop, wait: float = 0.3) -> int:
    """How many times the timers released the loop's semaphore within ``wait`` seconds."""
    time.sleep(wait)
    n = 0
    while loop._open_jobs.acquire(blocking=False):
        n += 1
    return n


def test_stock_scheduler_starts_a_timer_per_call():
    # Snakemake's behaviour that the fix works around: three passes, three wake-ups (each one a new pass,
    # which starts a timer again: the chains add up).
    assert snakemake_timers.STOCK is not None
    loop = _Loop()
    for _ in range(3):
        snakemake_timers.STOCK(loop, 0.02)
    assert _wakeups(loop) == 3


def test_schedule_once_keeps_one_timer_pending():
    loop = _Loop()
    for _ in range(3):
        snakemake_timers.schedule_once(loop, 0.02)
    assert _wakeups(loop) == 1
    # after the wake-up, the pass it woke may start the next timer
    snakemake_timers.schedule_once(loop, 0.02)
    snakemake_timers.schedule_once(loop, 0.02)
    assert _wakeups(loop) == 1


def test_schedule_once_chain_wakes_once_per_delay():
    # A pass per wake-up, each starting a timer, and extra passes (finished jobs) in between: one chain.
    loop = _Loop()
    stop = time.monotonic() + 0.5
    passes = 0
    snakemake_timers.schedule_once(loop, 0.05)
    while time.monotonic() < stop:
        if loop._open_jobs.acquire(timeout=0.01):
            passes += 1
            snakemake_timers.schedule_once(loop, 0.05)
        snakemake_timers.schedule_once(loop, 0.05)  # a pass woken by something else
    assert 5 <= passes <= 11


@pytest.mark.parametrize("snakefile", ["Snakefile", "workflow/beyond.smk"])
def test_snakefiles_install_the_fix(snakefile):
    text = (REPO / snakefile).read_text()
    assert "import snakemake_timers" in text and "snakemake_timers.install()" in text


def test_install_replaces_the_method():
    saved = job_scheduler.JobScheduler._schedule_reevalutation
    try:
        snakemake_timers.install()
        assert job_scheduler.JobScheduler._schedule_reevalutation is snakemake_timers.schedule_once
    finally:
        job_scheduler.JobScheduler._schedule_reevalutation = saved
