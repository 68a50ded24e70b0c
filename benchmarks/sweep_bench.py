"""Sweep benchmark: wall time of 20 x 20 Schelleng sweeps (1-s cells, 6 hairs, Helmholtz start,
analysis and Zarr storage included, into a temporary store), as an A/B of two source trees run
interleaved in one session, each measurement in a fresh process.

    python3 benchmarks/sweep_bench.py                          # this tree alone, both cases, 2 workers
    python3 benchmarks/sweep_bench.py --against OLD_SRC        # A/B: OLD_SRC against this tree
    python3 benchmarks/sweep_bench.py --against OLD_SRC --rounds 3 --workers 1,2 --case friction-curve

Cases (CASES): ``friction-curve``, beta 0.02-0.3 x force 1 mN-2 N, log-spaced (issue 13); and
``enhanced-thermal``, beta 0.02-0.3 x force 0.2 mN-5 N (the grid of sweep.grid, issue 6). Each
round runs every case and worker count on both trees, alternating which tree goes first, so
that both see the same load; a start-up run (2 x 2 cells of START_S: import, plans, store,
workers, first kernel calls; the process's whole wall time) opens each round per tree, after the
libraries' own floor (``floor``: numpy, Zarr and one cached Numba function, none of our code), and
each case with 2 workers after what the machine gives two threads (``ceiling``). Prints
every measurement and, per case, the range of each tree's wall time, of the ratio old / new
within a round, and of 2 workers against 1. The machine is shared: read ratios from one session, not figures from another day.
Results: benchmarks/RESULTS.md, section "Sweep".
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1] / "src"
START_S = 0.3          # s per cell of the start-up run (2 x 2 cells; the analysis reads 10.6 periods, 0.15 s of cello-D)
CASES = {"friction-curve": ("0.001:2", "0.02:0.3"), "enhanced-thermal": ("0.0002:5", "0.02:0.3")}

SETUP = """
import json, os, sys, tempfile, time
t0 = time.perf_counter()
from bowedstring.sweep import Sweep, parse_range, run_sweep
friction, forces, betas, count, duration, extra = sys.argv[1:7]
sweep = Sweep("schelleng", (parse_range("force", f"{forces}:{count}"), parse_range("beta", f"{betas}:{count}")),
              {"hairs": 6, "friction": friction, "duration": float(duration)})
"""
CODE = SETUP + """
workers = int(extra)
with tempfile.TemporaryDirectory(prefix="bowedstring-sweep-bench-") as folder:
    t1 = time.perf_counter()
    report = run_sweep(sweep, os.path.join(folder, "bench.zarr"), workers=workers)
    t2 = time.perf_counter()
cpu = os.times()
print(json.dumps({"cells": report.cells, "wall_s": t2 - t1, "process_s": t2 - t0,
                  "cpu_s": cpu.user + cpu.system + cpu.children_user + cpu.children_system}))
"""


FLOOR_CASE = "start-up floor"
FLOOR_MODULE = """
from numba import njit


@njit(cache=True, nogil=True)
def one(x):
    return x + 1.0
"""
FLOOR_CODE = """
import time
t0 = time.perf_counter()
import numpy, zarr
from floor_module import one
one(1.0)
print(time.perf_counter() - t0)
"""


def floor(folder: Path) -> dict:
    """The libraries' own start-up, none of bowedstring's code: a fresh process that imports numpy
    and Zarr and calls one cached Numba function (``FLOOR_MODULE`` in ``folder``, its cache there,
    filled by a first run that is not kept): Numba's import, its first dispatch and what they
    import (scipy.linalg, through numba.np.linalg) are in every start of a sweep. Wall [s] of the
    process and of its code."""
    env = dict(os.environ, PYTHONPATH=str(folder), NUMBA_CACHE_DIR=str(folder / "cache"))
    (folder / "floor_module.py").write_text(FLOOR_MODULE)
    for _ in range(2):
        t0 = time.perf_counter()
        code = float(_last_line(FLOOR_CODE, [], env))
        process = time.perf_counter() - t0
    return {"process_s": process, "code_s": code}


CEILING_CASE = "2-thread ceiling"
CEILING_CELLS = 24
CEILING_CODE = SETUP + """
from concurrent.futures import ThreadPoolExecutor
from bowedstring.stream import run_in_memory
from bowedstring.sweep.cell import cell_plan
every = list(sweep.indices())
plans = [cell_plan(sweep.arguments(i)) for i in every[:: max(1, len(every) // int(extra))][: int(extra)]]
run_in_memory(plans[0])
ratios = []
for _ in range(2):
    t0 = time.perf_counter()
    for plan in plans:
        run_in_memory(plan)
    t1 = time.perf_counter()
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(run_in_memory, plans))
    ratios.append((t1 - t0) / (time.perf_counter() - t1))
print(json.dumps({"ratio": max(ratios), "cells": len(plans)}))
"""


def ceiling(src: Path, friction: str, count: int) -> dict:
    """What this machine gives two threads at this moment: the kernel alone (nogil) on
    CEILING_CELLS cells spread over the case's grid, one thread after another against two at once
    (the better of two tries), in a fresh process on the tree ``src``: the most two workers could
    gain over one, against which to read the sweeps' 1 / 2 workers (a shared machine whose second
    core is busy elsewhere gives less than 2)."""
    return _sweep_process(src, CEILING_CODE, friction, count, 1.0, CEILING_CELLS)


def measure(src: Path, friction: str, count: int, duration: float, workers: int) -> dict:
    """One sweep in a fresh process on the tree ``src``: wall [s] of run_sweep, of the process
    (imports included), and CPU [s] of the process and its children."""
    return _sweep_process(src, CODE, friction, count, duration, workers)


def _sweep_process(src: Path, code: str, friction: str, count: int, duration: float, extra: int) -> dict:
    """The JSON that ``code`` (SETUP and its own lines: the case's count x count sweep of cells of
    ``duration`` [s], and ``extra``) prints in a fresh process on the tree ``src``."""
    forces, betas = CASES[friction]
    env = dict(os.environ, PYTHONPATH=str(src))
    return json.loads(_last_line(code, [friction, forces, betas, str(count), str(duration), str(extra)], env))


def _last_line(code: str, args: list[str], env: dict) -> str:
    """The last line ``python -c code args`` prints, in a fresh process with ``env``."""
    out = subprocess.run([sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip().splitlines()[-1]


def load() -> str:
    return "load %.2f %.2f %.2f" % os.getloadavg()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", type=Path, default=None, help="the src folder of the tree to compare with")
    parser.add_argument("--case", default="both", choices=sorted(CASES) + ["both"])
    parser.add_argument("--workers", default="2", help="comma-separated worker counts, e.g. 1,2")
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--count", type=int, default=20, help="cells along each axis")
    parser.add_argument("--duration", type=float, default=1.0, help="simulated seconds per cell")
    args = parser.parse_args()
    trees = {"new": HERE} if args.against is None else {"old": args.against.resolve(), "new": HERE}
    cases = sorted(CASES) if args.case == "both" else [args.case]
    counts = [int(w) for w in args.workers.split(",")]
    for label, src in trees.items():                    # fill each tree's Numba cache outside the timing
        measure(src, cases[0], 2, START_S, 1)
    results = []

    def record(measurement: dict, **labels) -> None:
        results.append(measurement | labels | {"load": load()})
        print(json.dumps(results[-1]), flush=True)

    with tempfile.TemporaryDirectory(prefix="bowedstring-floor-") as scratch:
        for r in range(args.rounds):
            order = list(trees.items()) if r % 2 == 0 else list(trees.items())[::-1]
            record(floor(Path(scratch)), round=r, tree="libraries", case=FLOOR_CASE)
            for label, src in order:
                record(measure(src, cases[0], 2, START_S, max(counts)), round=r, tree=label, case="start-up",
                       workers=max(counts))
            for case in cases:
                if 2 in counts:
                    record(ceiling(HERE, case, args.count), round=r, tree="new", case=f"{case} {CEILING_CASE}")
                for workers in counts:
                    for label, src in order:
                        record(measure(src, case, args.count, args.duration, workers), round=r, tree=label,
                               case=case, workers=workers)
    summarise(results, trees, ["start-up"] + cases, counts)


def summarise(results: list, trees: dict, cases: list, counts: list) -> None:
    """Ranges of wall time per tree, of old / new within a round, and of 1 / 2 workers."""
    def walls(tree, case, workers):
        key = "process_s" if case == "start-up" else "wall_s"     # start-up: the whole process, imports included
        return {m["round"]: m[key] for m in results
                if m["tree"] == tree and m["case"] == case and m["workers"] == workers}

    def span(values):
        return f"{min(values):.2f}-{max(values):.2f}" if values else "-"

    floors = [m["process_s"] for m in results if m["case"] == FLOOR_CASE]
    print(f"\n{FLOOR_CASE} (a process importing numpy and Zarr and calling one cached Numba function): "
          f"{span(floors)} s")
    print("\n| case | workers | " + " | ".join(f"{t} wall (s)" for t in trees) + " | old / new | 1 / 2 workers (new) |")
    print("|---|---|" + "---|" * len(trees) + "---|---|")
    for case in cases:
        for workers in (counts if case != "start-up" else [max(counts)]):
            w = {t: walls(t, case, workers) for t in trees}
            ratio = [w["old"][r] / w["new"][r] for r in w["new"] if "old" in w and r in w["old"]]
            one, two = walls("new", case, 1), walls("new", case, 2)
            scaling = [one[r] / two[r] for r in two if r in one] if workers == 2 else []
            print(f"| {case} | {workers} | " + " | ".join(span(list(w[t].values())) for t in trees)
                  + f" | {span(ratio)} | {span(scaling)} |")
    for case in cases:
        tries = [m for m in results if m["case"] == f"{case} {CEILING_CASE}"]
        if tries:
            print(f"\n{case}: {CEILING_CASE} (the kernel alone on {tries[0]['cells']} cells, 1 thread / 2 threads): "
                  f"{span([m['ratio'] for m in tries])}")


if __name__ == "__main__":
    main()
