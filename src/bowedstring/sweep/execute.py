"""Where a sweep runs: one code path through a concurrent.futures Executor.

* ``workers=1``: in this process, one cell after another (``InProcess``);
* ``workers=N`` (default: every core): N threads in this process, each running its batches of
  cells; the compiled kernel releases the GIL (engines/numba/kernel.py: simulate is nogil), so N
  cells' time loops run at once, and the analysis' compiled loops release it too
  (analysis/compiled.py), while the rest of planning, analysis and storage takes turns under it
  (a few milliseconds a cell, the store's writes included: benchmarks/analysis_cost.py). One process: no worker start-up,
  no pickling of plans or results, one Numba cache load and one set of reflection-kernel designs
  (plan.py's caches) shared by every cell; nothing outlives the process that started it. While
  the threads run, BLAS runs on one thread (threadpoolctl): the cores are the cells', and a
  reflection design's matrix products on BLAS's own threads took a core from another cell's
  kernel (OpenBLAS's threads spin between calls: a design took twice its wall time in CPU). The
  designs are bitwise the same either way (tests/test_sweep.py);
* ``scheduler=ADDRESS``: an existing Dask distributed cluster, ``scheduler="local"``: a new
  LocalCluster; both through ``Client.get_executor()``. Dask workers start with
  NUMBA_NUM_THREADS=1 (one process per core, no nested threads; Dask's nannies start them with
  one BLAS and OpenMP thread too) and load the compiled kernel from
  the Numba cache, which this process fills first so that the workers do not all compile it.

Cells go to the workers in batches (BATCHES_PER_WORKER per worker, at most MAX_BATCH cells, and
smaller towards the end, so that the workers finish together) so that the per-task overhead
stays small against the cells' run time; a few batches per worker are kept in flight, and this
process stores the completed batches at most once every FLUSH_S seconds (``_Flushes``: the
first at once; a crash loses at most the cells of the last FLUSH_S).
"""

from __future__ import annotations

import asyncio
import logging
import math
import os
import re
import shutil
import time
from concurrent.futures import (
    FIRST_COMPLETED,
    CancelledError,
    Executor,
    Future,
    ThreadPoolExecutor,
    wait,
)
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path

from ..atomic import describe_os_error
from ..errors import OutputError, ParameterError, StoreError
from . import store
from .cell import run_batch
from .spec import Sweep

SCHEDULER_TIMEOUT = 5.0     # s to reach a Dask scheduler before giving up
ADDRESS = re.compile(r"^((tcp|tls|ws|wss|ucx|inproc)://)?[A-Za-z0-9_.\-\[\]:]*[A-Za-z0-9\]]:\d{1,5}$")
WORKERS_PER_CORE = 8
BATCHES_PER_WORKER = 16
MAX_BATCH = 64
TAIL = 2                    # the last batches: at most 1 / (TAIL workers) of the cells left (batches)
FLUSH_S = 2.0               # s: completed cells are stored at most about this often (_Flushes)
FLUSH_CELLS = 256           # cells held before they are stored, however recent the last store


class InProcess(Executor):
    """An Executor that runs each call at submission, in this process."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as e:      # noqa: BLE001 (handed to the caller through the future, as any Executor does)
            future.set_exception(e)
        return future


@contextmanager
def _single_threaded_children():
    """NUMBA_NUM_THREADS=1 in the environment that worker processes inherit, while they start."""
    old = os.environ.get("NUMBA_NUM_THREADS")
    os.environ["NUMBA_NUM_THREADS"] = "1"
    try:
        yield
    finally:
        if old is None:
            del os.environ["NUMBA_NUM_THREADS"]
        else:
            os.environ["NUMBA_NUM_THREADS"] = old


def check_scheduler(scheduler: str) -> str:
    """``scheduler`` if it is 'local' or looks like a Dask address ([tcp://]host:port)."""
    if scheduler != "local" and not ADDRESS.match(scheduler):
        raise ParameterError("scheduler", scheduler, "must be 'local' or a Dask scheduler address such as "
                             "tcp://host:8786")
    return scheduler


def check_workers(workers: int | None) -> int:
    """The number of local workers: ``workers``, or every core when None."""
    if workers is None:
        return os.cpu_count() or 1
    most = WORKERS_PER_CORE * (os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= most:
        raise ParameterError("workers", workers, f"must be a whole number in [1, {most}] ({WORKERS_PER_CORE} per core; "
                             "more only wait for a core)")
    return workers


@contextmanager
def executor(workers: int | None = None, scheduler: str | None = None):
    """(Executor, slots): where the cells run and how many workers it has."""
    if scheduler is None:
        n = check_workers(workers)
        if n == 1:
            yield InProcess(), 1
            return
        from threadpoolctl import threadpool_limits

        pool = ThreadPoolExecutor(max_workers=n, thread_name_prefix="bowedstring-cell")
        try:
            with threadpool_limits(limits=1, user_api="blas"):
                yield pool, n
        finally:
            pool.shutdown(wait=True, cancel_futures=True)       # the batches running finish (a few cells)
        return
    check_scheduler(scheduler)
    from distributed import Client, LocalCluster

    cluster = None
    with _single_threaded_children():
        if scheduler == "local":
            cluster = LocalCluster(n_workers=check_workers(workers), threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            address = cluster.scheduler_address
        else:
            address = scheduler
        try:
            client = Client(address, timeout=SCHEDULER_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as e:
            if cluster is not None:
                cluster.close()
            raise ParameterError("scheduler", scheduler, f"could not be reached within {SCHEDULER_TIMEOUT:g} s "
                                 f"({type(e).__name__}: {e})") from None
    try:
        slots = max(1, sum(client.nthreads().values()))
        pool = client.get_executor(pure=False)
        try:
            yield pool, slots
        finally:
            pool.shutdown(wait=False)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def batches(todo: list, slots: int) -> list[list]:
    """``todo`` cut into consecutive batches: about BATCHES_PER_WORKER per worker, at most
    MAX_BATCH, and towards the end none more than 1 / (TAIL ``slots``) of the cells left after the
    batches before it, down to one cell, so that the workers finish together: with batches of
    equal size, one worker could still be running a whole batch when the others had no more
    (a second of a 20 x 20 sweep's 16 on 2 threads)."""
    size = min(MAX_BATCH, max(1, math.ceil(len(todo) / (BATCHES_PER_WORKER * slots))))
    out, first = [], 0
    while first < len(todo):
        n = min(size, max(1, (len(todo) - first) // (TAIL * slots)))
        out.append(todo[first:first + n])
        first += n
    return out


@dataclass(frozen=True)
class Report:
    """What one call of run_sweep did: cells in the grid, found done, computed now; wall time [s]."""

    store: str
    cells: int
    found_done: int
    computed: int
    wall_s: float


def run_sweep(sweep: Sweep, path: str | Path, workers: int | None = None, scheduler: str | None = None,
              started=None, advance=None, opened: tuple | None = None) -> Report:
    """Compute every cell of ``sweep`` not yet done in the store at ``path`` (made if absent).

    Everything is checked before anything is written: the parameters (plans of the corner
    cells), the store path (absent and writable, or a store of the same sweep that no other sweep
    is writing; its chunks verified) and the executor (workers, scheduler reachable). The store
    is locked while cells are written (store.session); its finishing steps (store.finish) run
    whenever every cell is done and they have not, also on a rerun that computes nothing.
    ``started(total, done)`` and ``advance(cells)`` report progress. ``opened``: an (Executor,
    slots) pair yielded by ``executor()`` to run on instead of opening one (``workers`` and
    ``scheduler`` then unused), so that several sweeps share its workers. A lost scheduler or a
    store that cannot be written ends in StoreError / OutputError saying what is kept.

    Parameters
    ----------
    sweep : Sweep
        The grid and the fixed simulate arguments.
    path : str or Path
        The Zarr store (a folder, e.g. schelleng.zarr).
    workers : int, optional
        Local workers, threads of this process (1: one cell after another; default every core).
    scheduler : str, optional
        A Dask scheduler address (tcp://host:8786) or 'local'.

    Returns
    -------
    Report
        Cells in all, done before, computed now, and the time taken [s].

    Raises
    ------
    ParameterError, StoreError, OutputError
        Bad parameters, a store of another sweep, in use or damaged, an unwritable path.

    Examples
    --------
    >>> from bowedstring.sweep import Sweep, parse_range, load
    >>> sweep = Sweep("schelleng", (parse_range("force", "0.1:1:3"), parse_range("beta", "0.05:0.2:3")),
    ...               {"hairs": 1, "duration": 0.1})
    >>> report = run_sweep(sweep, "small.zarr", workers=1)
    >>> load("small.zarr")["regime"].shape
    (3, 3)
    """
    t0 = time.perf_counter()
    metadata = sweep.validate()
    done = store.check_resumable(path, sweep)
    if scheduler is not None and opened is None:
        check_scheduler(scheduler)
    total = math.prod(sweep.shape)
    todo = [i for i in sweep.indices() if done is None or not done[i]]
    if not todo:
        with store.session(path, sweep, metadata) as (group, done):
            todo = [i for i in sweep.indices() if not done[i]]
            if not todo:
                if started:
                    started(total, total)
                store.finish(group, path, sweep)
                return Report(str(path), total, total, 0, time.perf_counter() - t0)
    with nullcontext(opened) if opened is not None else executor(workers, scheduler) as (pool, slots):
        in_process = isinstance(pool, InProcess)
        if not in_process and scheduler in (None, "local"):
            from ..run import simulate
            simulate(**(sweep.arguments(todo[0]) | {"duration": 1e-2}))     # compile or load the kernel once, here
        with store.session(path, sweep, metadata) as (group, verified):
            todo = [i for i in sweep.indices() if not verified[i]]
            found = total - len(todo)
            if started:
                started(total, found)
            written = _compute(sweep, todo, pool, slots, group, path, advance, found, new=done is None)
            if written == len(todo):
                store.finish(group, path, sweep)
    return Report(str(path), total, found, len(todo), time.perf_counter() - t0)


def _compute(sweep: Sweep, todo: list, pool: Executor, slots: int, group, path, advance, found: int,
             new: bool) -> int:
    """Run the cells ``todo`` on ``pool`` and store the completed batches (``_Flushes``); the
    cells written. A ``new`` store is removed again if it stops before its first cell is stored."""
    window = 1 if isinstance(pool, InProcess) else 2 * slots          # batches in flight
    pending = set()
    flushes = _Flushes(store.Writer(group), advance)

    def collect(limit: int) -> None:
        """Take in completed batches until at most ``limit`` are pending, storing them when due."""
        while len(pending) > limit:
            finished, _ = wait(pending, timeout=flushes.due_in(), return_when=FIRST_COMPLETED)
            for future in finished:
                pending.discard(future)
                flushes.add(future.result())
            flushes.store_if_due()

    def kept() -> str:
        return f"the {found + flushes.written} cells stored in {path} are kept, whole"

    try:
        for batch in batches([(i, sweep.arguments(i)) for i in todo], slots):
            pending.add(pool.submit(run_batch, batch))
            collect(window - 1)
        collect(0)
        flushes.store()
    except BaseException as e:
        for future in pending:
            future.cancel()
        if not isinstance(e, OSError):
            flushes.store_quietly()                 # the cells finished before the error are kept too
        if new and flushes.written == 0:
            shutil.rmtree(path, ignore_errors=True)
        if isinstance(e, OSError):
            raise OutputError(path, f"could not be written ({describe_os_error(e)}); {kept()}; "
                              "free space or fix the folder and run the same command to resume") from None
        if isinstance(e, (CancelledError, asyncio.CancelledError)) or type(e).__module__.startswith("distributed"):
            raise StoreError(f"the sweep stopped: its workers or Dask scheduler were lost ({type(e).__name__}: "
                             f"{e or 'cancelled'}); {kept()}; run the same command to resume") from None
        raise
    return flushes.written


class _Flushes:
    """Completed cells on their way to the store: a batch is stored at once when nothing was
    stored in the last FLUSH_S seconds (the sweep's first batch, too), else held until
    FLUSH_S seconds have passed since the last store or FLUSH_CELLS cells are held. So the store
    is written at most about once per FLUSH_S (each write rewrites its one-chunk figure arrays
    whole: store.Writer), and a crash loses at most the cells finished in the
    last FLUSH_S seconds; an error other than the store's own stores what is held first."""

    def __init__(self, writer, advance):
        self.writer, self.advance = writer, advance
        self.held: list = []
        self.written = 0
        self.last = -math.inf                       # time.monotonic() of the last store

    def add(self, results: list) -> None:
        self.held += results

    def due_in(self) -> float | None:
        """Seconds until the cells held are due (None: none held; wait for a batch)."""
        return max(0.0, self.last + FLUSH_S - time.monotonic()) if self.held else None

    def store_if_due(self) -> None:
        if self.held and (len(self.held) >= FLUSH_CELLS or self.due_in() == 0.0):
            self.store()

    def store(self) -> None:
        """Store the cells held (if any), then report them (``advance``)."""
        if not self.held:
            return
        results, self.held = self.held, []
        self.writer.write(results)
        self.last = time.monotonic()
        self.written += len(results)
        if self.advance:
            self.advance(len(results))

    def store_quietly(self) -> None:
        """``store`` while the sweep stops for another error, which is the one to report."""
        try:
            self.store()
        except Exception:       # noqa: BLE001 (the store's own error: the cells stored before are kept)
            pass
