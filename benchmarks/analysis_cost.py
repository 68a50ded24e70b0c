"""Cost of bowedstring.analyze against the simulation it analyses (issue 4, item 8), and of
everything a sweep cell does outside the kernel (issue 13, item 3).

    python3 benchmarks/analysis_cost.py [repeats]

First table: cello-D, beta 0.1, 0.5 N, 0.05 m/s, 6 hairs, friction curve, 1 simulated s, every
output; a Helmholtz start (the analysis reads the final periods) and a start from rest (it also
reads the whole stick/slip record for the transient). Best of ``repeats`` (default 7) CPU times
of ``simulate`` (the kernel loaded from the Numba cache first) and of ``analyze`` on its result.

Second table: a sample of SAMPLE cells spread over the 20 x 20 friction-curve Schelleng sweep of
benchmarks/sweep_bench.py (beta 0.02-0.3 x 1 mN-2 N, 1-s cells, 6 hairs), per cell: the whole
cell as a sweep worker runs it (sweep.cell.run_cell: plan, kernel, the figures a store keeps),
the kernel alone (stream.run_in_memory on its plan: the outputs allocated and filled), and what
is outside the kernel, measured directly: run_cell with stream.run_in_memory replaced by a
function that hands back that cell's outputs (so the kernel's time, and its noise on a shared
machine, is not in it), and of that the plan (sweep.cell.cell_plan where the tree has it, else
build_plan; this beta's reflection kernels already designed, as in a sweep after its first cell
at each beta) and the rest (analysis, tails; before issue 13, Dataset and simulate's checks).
Best of ``repeats`` per cell, averaged over the sample. The one-off designs of the reflection
kernels (once per beta) are shown apart, and so is the store's writing of these cells' figures
(process CPU time, the Zarr writes included), as a cost per store (the one-chunk arrays) and
per cell (its waveform and maps): a sweep stores its completed cells at most every 2 s. Only functions that every tree since issue 6 has (or
their fallbacks), so that the script runs on an older tree for an A/B.
"""

import sys
import time

import bowedstring as bs
import bowedstring.run
import bowedstring.sweep.cell as cell
from bowedstring.run import build_plan
from bowedstring.stream import run_in_memory
from bowedstring.sweep import Sweep, parse_range
from bowedstring.sweep.cell import run_cell

CASE = {"string": "cello-D", "beta": 0.1, "force": 0.5, "speed": 0.05, "hairs": 6, "duration": 1.0}
SWEEP = Sweep("schelleng", (parse_range("force", "0.001:2:20"), parse_range("beta", "0.02:0.3:20")),
              {"hairs": 6, "friction": "friction-curve", "duration": 1.0})
SAMPLE = 12                                                      # cells, every 400 // SAMPLE-th in C order


def best(call, repeats: int, **arguments) -> tuple[float, object]:
    """(shortest CPU time of this thread [s], last result) of ``repeats`` calls of
    ``call(**arguments)``: CPU time rather than wall time, so that other jobs on a shared machine
    inflate it less (they still slow its caches)."""
    times, result = [], None
    for _ in range(repeats):
        t0 = time.thread_time()
        result = call(**arguments)
        times.append(time.thread_time() - t0)
    return min(times), result


def sweep_cells(repeats: int) -> None:
    """Per-cell costs of the sample of SWEEP's cells (second table of the module docstring)."""
    cells = list(SWEEP.indices())[:: len(list(SWEEP.indices())) // SAMPLE][:SAMPLE]
    make_plan = getattr(cell, "cell_plan", None) or (lambda arguments: build_plan(**arguments))
    total = {"designs": 0.0, "plan": 0.0, "kernel": 0.0, "cell": 0.0, "outside": 0.0}
    for index in cells:
        arguments = SWEEP.arguments(index)
        t0 = time.thread_time()
        make_plan(arguments)                                     # designs this beta's kernels (cached)
        first = time.thread_time() - t0
        t_plan, plan = best(make_plan, repeats, arguments=arguments)
        t_kernel, outputs = best(run_in_memory, repeats, plan=plan)
        t_cell, _ = best(run_cell, repeats, arguments=arguments)
        with recorded(outputs):
            t_outside, _ = best(run_cell, repeats, arguments=arguments)
        total["designs"] += first - t_plan
        total["plan"] += t_plan
        total["kernel"] += t_kernel
        total["cell"] += t_cell
        total["outside"] += t_outside
    per = {k: v / len(cells) * 1e3 for k, v in total.items()}
    per["store"], per["store per cell"] = (t * 1e3 for t in store_writes(cells, repeats))
    print(f"\n{len(cells)} cells of the 20 x 20 friction-curve sweep, ms per cell (CPU, best of {repeats}):")
    print(f"{'cell':>8} {'kernel':>8} {'outside':>8} {'plan':>8} {'rest':>8}   {'designs (once per beta)':>24}"
          f" {'store: per store':>17} {'per cell':>9}")
    print(f"{per['cell']:8.1f} {per['kernel']:8.1f} {per['outside']:8.2f} {per['plan']:8.2f} "
          f"{per['outside'] - per['plan']:8.2f}   {per['designs']:24.0f} {per['store']:17.2f} {per['store per cell']:9.2f}")


def store_writes(cells: list, repeats: int) -> tuple[float, float]:
    """CPU time [s] of storing the figures of ``cells`` in SWEEP's store, (per store, per cell):
    all but the first as one batch, then the first alone, so that t = per store + n per cell
    (the sweep's own writer: store.Writer, or on trees before session 9 store.write on the arrays
    or the group), after a sweep's first batch: a new store per repeat, in which the same
    figures were stored first for other cells (each cell's neighbour along the last axis), so that
    the one-chunk arrays exist and the timed batch's per-cell chunks are new; best of
    ``repeats``. Process time, as Zarr writes its chunks on a thread of its own."""
    import tempfile

    from bowedstring.sweep import store

    results = [(index, run_cell(SWEEP.arguments(index))) for index in cells]
    last = SWEEP.shape[-1]
    earlier = [(index[:-1] + ((index[-1] + 1) % last,), figures) for index, figures in results]
    times = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as folder, \
                store.session(f"{folder}/cost.zarr", SWEEP, SWEEP.validate()) as (group, _):
            if hasattr(store, "Writer"):
                write = store.Writer(group).write
            else:                                                # trees before session 9
                target = store.open_arrays(group) if hasattr(store, "open_arrays") else group
                write = lambda results: store.write(target, results)     # noqa: E731
            write(earlier)
            t0 = time.process_time()
            write(results[1:])
            t1 = time.process_time()
            write(results[:1])
            times.append((t1 - t0, time.process_time() - t1))
    many, one = (min(t[k] for t in times) for k in (0, 1))
    per_cell = (many - one) / (len(cells) - 2)
    return one - per_cell, per_cell


class recorded:
    """Within it, run_cell's engine run (stream.run_in_memory, as cell.py or run.py call it)
    hands back ``outputs`` at once."""

    def __init__(self, outputs: dict):
        self.outputs = outputs
        self.saved = {}

    def __enter__(self):
        for module in (cell, bowedstring.run):
            if hasattr(module, "run_in_memory"):
                self.saved[module] = module.run_in_memory
                module.run_in_memory = lambda plan, *args, **kwargs: self.outputs
        return self

    def __exit__(self, *exc):
        for module, function in self.saved.items():
            module.run_in_memory = function


def main(repeats: int = 7) -> None:
    bs.simulate(**(CASE | {"duration": 0.01}))                    # load the compiled kernel
    print(f"{'start':10} {'simulate (ms)':>14} {'analyze (ms)':>13} {'ratio':>7}")
    for start in ("helmholtz", "rest"):
        t_sim, run = best(bs.simulate, repeats, **CASE, start=start)
        t_ana, _ = best(bs.analyze, repeats, run=run)
        print(f"{start:10} {t_sim * 1e3:14.1f} {t_ana * 1e3:13.2f} {t_sim / t_ana:7.0f}")
    sweep_cells(repeats)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
