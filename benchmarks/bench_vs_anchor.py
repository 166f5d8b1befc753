"""The authors' code against ours through a side-by-side anchor: their CPU seconds per Table 3 cell were
measured alternately with one commit of ours (the anchor) on the reference day; this script times the
anchor and the current tree alternately today, so the host's speed of the day cancels.

    ratio = (authors' CPU-s / anchor's CPU-s, both on the reference day)
            x (anchor's CPU-s / ours, both today)

``bench_vs_reference.py`` divides the authors' reference-day seconds by today's seconds directly, which
moves with the host (the same code's cell took 2.9 to 5.8 CPU-s on different days). Here each factor is
a ratio of two measurements taken side by side. The anchor-over-ours factor is given twice: in CPU
seconds, and in user-mode CPU cycles from the performance counters (``_anchor_worker.py``), which do
not count the time the host takes the core away nor change with its clock. On this machine they spread
as much as the CPU seconds (1.1-1.7x between calls on a noisy day, at a constant rate per CPU second
within a run), so the noise within a run is contention for the shared caches and memory. The reference
day's factor exists in CPU seconds only.

The anchor is the commit whose cells the reference was measured against (``ANCHOR``; both sides' runs
were recorded with the reference, and ``REFERENCE_DAY_CPU_S`` holds the fastest of each: three runs
per cell, two for Four Rooms 9x9 on seeds 11 and 15). Its ``src/`` is extracted with ``git archive`` into a temporary folder; both trees run the same
harness (``_anchor_worker.py``), each in its own process with one thread, one call at a time,
alternately (anchor then ours, then ours then anchor, ...), after a warm-up call each on the cell's first
seed. Per cell every call is recorded, with two estimates of the anchor-over-ours factor: the fastest
call of each side, and the median over the ``--repeats`` pairs of calls next to each other in time (the
host's slow spells last seconds to minutes, so a pair shares one; this is the headline figure). The two
sides' mean |Pearson| must agree (the same work).

For the cells whose time is the MCE-IRL fits (``FLOOR_CELLS``) each round also times the current tree's
floor (``_floor.py``): the calls of the cell's fits whose bits the tables depend on and that only the
libraries can compute with those bits (the kernel's BLAS products on a dense P, its exp / log
polynomials, the reward net's products, Adam's square roots), replayed alone with the cell's shapes and
iteration counts. ``max_chained_ratio`` is the chained ratio of a tree whose cell cost no more than its
floor: an upper bound on what keeping the committed numbers allows.

Run: ``.venv/bin/python benchmarks/bench_vs_anchor.py`` -> ``benchmarks/results/vs_anchor.json``
(about 15 minutes at 5 repeats on a slow day; needs the git history).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from _results import ROOT, host_speed, write_json  # noqa: E402  (benchmarks/_results.py)

# main when the reference was measured: after 8de9431 (whose 83.8-min profile it quotes), before 8386dcd (no exact MM yet)
ANCHOR = "3d6d526"
SEEDS = {"random_mdp": [9, 54, 105, 189, 202], "frozen_lake_5x5": [0, 3, 12, 39, 46], "four_rooms_9x9": [11, 15]}
# (env, algorithm) -> (the authors' CPU-s, the anchor's CPU-s): fastest runs, measured alternately that day
REFERENCE_DAY_CPU_S = {("random_mdp", "meir"): (37.9, 3.83), ("random_mdp", "tau_kl"): (60.1, 5.65),
                       ("frozen_lake_5x5", "w1"): (80.5, 9.20), ("four_rooms_9x9", "meir"): (633.1, 41.7)}
# cells whose time is the MCE-IRL fits: their floor (the pinned calls alone, _floor.py) is timed too
FLOOR_CELLS = {("random_mdp", "meir"), ("random_mdp", "tau_kl"), ("four_rooms_9x9", "meir")}
OUT = Path(__file__).resolve().parent / "results" / "vs_anchor.json"
WORKER = Path(__file__).resolve().parent / "_anchor_worker.py"


def chained_ratio(authors_ref_day: float, anchor_ref_day: float, anchor_today: float, ours_today: float) -> float:
    """The authors' CPU-s over ours, through the anchor: (authors / anchor) that day x (anchor / ours) today."""
    for name, v in (("authors_ref_day", authors_ref_day), ("anchor_ref_day", anchor_ref_day),
                    ("anchor_today", anchor_today), ("ours_today", ours_today)):
        if not (v > 0 and v != float("inf")):
            raise ValueError(f"{name}: {v!r}; expected CPU seconds > 0")
    return (authors_ref_day / anchor_ref_day) * (anchor_today / ours_today)


class Worker:
    """One ``_anchor_worker.py`` process with ``src`` first on its path."""

    def __init__(self, src: Path):
        env = dict(os.environ, PYTHONPATH=str(src), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
        self.proc = subprocess.Popen([sys.executable, str(WORKER)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     text=True, env=env, cwd=str(ROOT))

    def call(self, env: str, algo: str, seeds: list[int], floor: bool = False) -> dict:
        req = {"env": env, "algo": algo, "seeds": seeds, **({"floor": True} if floor else {})}
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"worker on {self.proc.args} exited with {self.proc.wait()}")
        return json.loads(line)

    def close(self) -> None:
        self.proc.stdin.write("\n")
        self.proc.stdin.close()
        self.proc.wait()


def measure(anchor_src: Path, ours_src: Path, repeats: int) -> list[dict]:
    """Per cell: every call's CPU-s on each side, the fastest, and the chained ratio."""
    sides = {"anchor": Worker(anchor_src), "ours": Worker(ours_src)}
    try:
        for (env, algo) in REFERENCE_DAY_CPU_S:
            for w in sides.values():
                w.call(env, algo, SEEDS[env][:1])  # warm-up: numba compilation and caches, torch
        calls = {key: {"anchor": [], "ours": []} for key in REFERENCE_DAY_CPU_S}
        for k in range(repeats):
            for env, algo in REFERENCE_DAY_CPU_S:
                for side in (("anchor", "ours") if k % 2 == 0 else ("ours", "anchor")):  # neither always first
                    calls[(env, algo)][side].append(sides[side].call(env, algo, SEEDS[env]))
                if (env, algo) in FLOOR_CELLS:  # next to the pair in time
                    calls[(env, algo)].setdefault("floor", []).append(sides["ours"].call(env, algo, SEEDS[env], True))
    finally:
        for w in sides.values():
            w.close()
    rows = []
    for (env, algo), (authors, anchor_day) in REFERENCE_DAY_CPU_S.items():
        a, o = calls[(env, algo)]["anchor"], calls[(env, algo)]["ours"]
        pa, po = a[-1]["mean_abs_pearson"], o[-1]["mean_abs_pearson"]
        if a[-1]["skipped_seeds"] != o[-1]["skipped_seeds"] or abs(pa - po) > 1e-9:
            raise RuntimeError(f"{env} {algo}: the anchor and ours did different work "
                               f"(|pearson| {pa} vs {po}, skipped {a[-1]['skipped_seeds']} vs {o[-1]['skipped_seeds']})")
        ta, to = min(c["cpu_s"] for c in a), min(c["cpu_s"] for c in o)
        paired = [x["cpu_s"] / y["cpu_s"] for x, y in zip(a, o)]  # calls next to each other in time
        row = {"env": env, "algorithm": algo, "seeds": SEEDS[env],
               "authors_cpu_s_reference_day": authors, "anchor_cpu_s_reference_day": anchor_day,
               "anchor_cpu_s": ta, "cpu_s": to, "anchor_cpu_s_runs": [c["cpu_s"] for c in a],
               "cpu_s_runs": [c["cpu_s"] for c in o], "speedup_over_anchor": ta / to,
               "speedup_over_anchor_paired": paired, "speedup_over_anchor_median": float(np.median(paired)),
               "direct_ratio": authors / to, "chained_ratio": chained_ratio(authors, anchor_day, ta, to),
               "chained_ratio_median": chained_ratio(authors, anchor_day, float(np.median(paired)), 1.0),
               "mean_abs_pearson": po, "skipped_seeds": o[-1]["skipped_seeds"]}
        if all(c["cycles"] for c in a + o):  # the counters were available on both sides
            ya, yo = min(c["cycles"] for c in a), min(c["cycles"] for c in o)
            row.update({"anchor_cycles": ya, "cycles": yo, "anchor_cycles_runs": [c["cycles"] for c in a],
                        "cycles_runs": [c["cycles"] for c in o], "anchor_instructions": a[-1]["instructions"],
                        "instructions": o[-1]["instructions"], "speedup_over_anchor_cycles": ya / yo,
                        "chained_ratio_cycles": chained_ratio(authors, anchor_day, ya, yo)})
        if "floor" in calls[(env, algo)]:
            row.update(floor_row(authors, anchor_day, a, o, calls[(env, algo)]["floor"]))
        rows.append(row)
    return rows


def floor_row(authors: float, anchor_day: float, a: list[dict], o: list[dict], f: list[dict]) -> dict:
    """The floor's entries of a cell's row: its CPU-s per round, its share of ours (median of the rounds)
    and the highest chained ratio a bit-identical tree could reach if everything but the floor cost
    nothing (the median over rounds of anchor / floor, each round's calls next to each other in time)."""
    anchor_over_floor = [x["cpu_s"] / y["cpu_s"] for x, y in zip(a, f)]
    return {"floor_cpu_s_runs": [c["cpu_s"] for c in f], "floor_run_iterations": f[-1]["run_iterations"],
            "floor_share_of_ours": float(np.median([y["cpu_s"] / x["cpu_s"] for x, y in zip(o, f)])),
            "anchor_over_floor_paired": anchor_over_floor,
            "max_chained_ratio": chained_ratio(authors, anchor_day, float(np.median(anchor_over_floor)), 1.0)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="timed calls per cell and side (the headline: the median ratio of adjacent pairs)")
    ap.add_argument("--anchor", default=ANCHOR, help="the anchor commit (the reference day's figures are its)")
    args = ap.parse_args()
    if args.repeats < 1:
        ap.error(f"--repeats: {args.repeats}; must be >= 1")
    if args.anchor != ANCHOR:
        ap.error(f"--anchor: {args.anchor!r}; the reference-day figures were measured against {ANCHOR} only")
    got = subprocess.run(["git", "-C", str(ROOT), "archive", args.anchor, "src"], capture_output=True)
    if got.returncode != 0:  # a shallow clone or a tarball has no such commit
        print(f"--anchor: commit {args.anchor} is not in this checkout's git history "
              f"({got.stderr.decode().strip()}); clone the repository with its history", file=sys.stderr)
        return 2
    archive = got.stdout
    speed_at_start = host_speed()
    with tempfile.TemporaryDirectory(prefix="anchor_") as tmp:
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        rows = measure(Path(tmp) / "src", ROOT / "src", args.repeats)
    for r in rows:
        cyc = (f"; cycles {r['anchor_cycles'] / 1e9:.2f} G / {r['cycles'] / 1e9:.2f} G "
               f"(x{r['speedup_over_anchor_cycles']:.2f}, authors x{r['chained_ratio_cycles']:.1f} chained)"
               if "cycles" in r else "")
        print(f"{r['env']:16s} {r['algorithm']:7s} anchor {r['anchor_cpu_s']:7.2f} ours {r['cpu_s']:7.2f} CPU-s "
              f"(x{r['speedup_over_anchor']:.2f}, paired median x{r['speedup_over_anchor_median']:.2f}; authors "
              f"x{r['chained_ratio']:.1f} chained, x{r['chained_ratio_median']:.1f} by the median, "
              f"x{r['direct_ratio']:.1f} direct){cyc}")
        if "max_chained_ratio" in r:
            print(f"{'':24s} floor (pinned calls alone) {min(r['floor_cpu_s_runs']):7.2f} CPU-s, "
                  f"{r['floor_share_of_ours']:.0%} of ours: at most x{r['max_chained_ratio']:.1f} chained")
    out = {"cells": rows, "anchor": args.anchor, "repeats": args.repeats,
           "min_chained_ratio": min(r["chained_ratio"] for r in rows),
           "min_chained_ratio_median": min(r["chained_ratio_median"] for r in rows),
           "min_chained_ratio_cycles": (min(r["chained_ratio_cycles"] for r in rows)
                                        if all("cycles" in r for r in rows) else None),
           "min_direct_ratio": min(r["direct_ratio"] for r in rows),
           "min_max_chained_ratio": min((r["max_chained_ratio"] for r in rows if "max_chained_ratio" in r), default=None),
           "host_speed_at_start": speed_at_start}
    write_json(OUT, out, __file__)
    print(f"min chained ratio x{out['min_chained_ratio']:.1f} (fastest CPU-s), "
          f"x{out['min_chained_ratio_median']:.1f} (median of paired CPU-s ratios), "
          f"x{out['min_chained_ratio_cycles'] or float('nan'):.1f} (cycles) -> {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
