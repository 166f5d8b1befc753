"""Snakemake's job scheduler with at most one pending re-evaluation timer.

Snakemake 9 runs a job rate limiter by default (``--max-jobs-per-timespan 100/1s``), and every pass of
``JobScheduler.schedule``'s loop that has ready jobs ends by starting a ``threading.Timer`` that wakes the
loop again after the timespan. A pass woken by that timer starts the next one, and a pass woken by a
finished job starts one more, so each finished job adds a timer chain that never ends while jobs wait:
after n finished jobs the loop runs about n times a second, and each pass stats the inputs of every
ready job. :func:`install` makes the scheduler keep one pending timer at most: the loop still wakes
within the timespan of any pass (all the rate limiter needs), but once a second rather than n times.
"""

from __future__ import annotations

import threading

from snakemake.scheduling import job_scheduler

# Snakemake's own method, kept for the test that pins its behaviour (one new timer per call).
STOCK = getattr(job_scheduler.JobScheduler, "_schedule_reevalutation", None)


def schedule_once(self: job_scheduler.JobScheduler, delay: float) -> None:
    """Wake the scheduler loop after ``delay`` seconds unless a wake-up is already pending."""
    if getattr(self, "_reeval_pending", False):
        return
    self._reeval_pending = True

    def fire() -> None:
        self._reeval_pending = False  # before the release, so the pass it wakes can start the next timer
        self._open_jobs.release()

    timer = threading.Timer(delay, fire)
    timer.daemon = True  # exiting does not wait for a wake-up nobody needs
    timer.start()


def install() -> None:
    """Replace ``JobScheduler._schedule_reevalutation`` (Snakemake's spelling) with :func:`schedule_once`."""
    if STOCK is None:
        raise RuntimeError("snakemake.scheduling.job_scheduler.JobScheduler has no _schedule_reevalutation: "
                           "this snakemake is not the one workflow/snakemake_timers.py was written for")
    job_scheduler.JobScheduler._schedule_reevalutation = schedule_once
