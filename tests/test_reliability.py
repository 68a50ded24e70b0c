"""Nothing lost, nothing silent (issue 14; docs/reliability.md): one writer per store, outputs
whole or absent, finishing steps restored, damaged stores found and repaired, inputs outside
their physical range refused by name, full and read-only file systems reported in one line,
workers that cannot outlive their sweep, provenance on every output, and a sweep killed again and
again that loses no cell."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from concurrent.futures import Executor, Future
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr
from typer.testing import CliRunner

import bowedstring
from bowedstring import Bow, ParameterError, simulate
from bowedstring.cli import app
from bowedstring.errors import OutputError, StoreError
from bowedstring.friction import friction_model
from bowedstring.sweep import Sweep, execute, load, parse_range, run_sweep, store
from bowedstring.sweep.cell import RESULTS, WAVE
from bowedstring.sweep.grid import Axis

SRC = str(Path(bowedstring.__file__).resolve().parents[1])
ENV = os.environ | {"PYTHONPATH": SRC}
FIGURES = list(RESULTS) + [WAVE[0], "done"]
# 2 x 2 point-bow cells of 0.1 s (about 15 periods of cello-D): a few ms each
TINY = {"hairs": 1, "duration": 0.1}


def tiny_sweep() -> Sweep:
    return Sweep("sweep", (parse_range("force", "0.1:1:2"), parse_range("beta", "0.05:0.2:2")), TINY)


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def clean_error(result, *words) -> str:
    """The one-line error of a refused command (exit 2, no traceback), checked to name ``words``."""
    assert result.exit_code == 2, (result.exit_code, result.output, result.exception)
    assert "Traceback" not in result.output
    line = result.output.strip().splitlines()[-1]
    assert line.startswith("error: "), result.output
    for word in words:
        assert word in line, line
    return line


def leftovers(folder: Path) -> list[str]:
    """Temporary or partial files left in ``folder``."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".") or "partial" in p.name)


@pytest.fixture(scope="module")
def finished_store(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("finished") / "tiny.zarr"
    run_sweep(tiny_sweep(), path, workers=1)
    return path


def copy_of(path: Path, tmp_path: Path) -> Path:
    target = tmp_path / path.name
    shutil.copytree(path, target)
    return target


# --- 1. one writer per store -------------------------------------------------------------------

LOCK_HOLDER = """
import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_RDONLY)
fcntl.flock(fd, fcntl.LOCK_EX)
print("locked", flush=True)
time.sleep(120)
"""


def test_store_in_use_is_refused_and_a_killed_holder_leaves_no_lock(finished_store, tmp_path):
    """A second writer is refused while a process holds the store; once that process is killed
    (SIGKILL: no clean-up of its own) the store is free again."""
    path = copy_of(finished_store, tmp_path)
    holder = subprocess.Popen([sys.executable, "-c", LOCK_HOLDER, str(path)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(StoreError, match="in use by another sweep"):
            run_sweep(tiny_sweep(), path, workers=1)
        clean_error(invoke("sweep", "--axis", "force=0.1:1:2", "--axis", "beta=0.05:0.2:2", "--hairs", "1",
                           "--duration", "0.1", "--workers", "1", "-q", "-o", path), "in use")
    finally:
        holder.kill()
        holder.wait()
    assert run_sweep(tiny_sweep(), path, workers=1).found_done == 4


def test_two_sweeps_making_one_store_share_it(tmp_path, monkeypatch):
    """Another sweep makes the store while this one builds its own: this one uses the other's
    (no 'Directory not empty', no partial folder left)."""
    path = tmp_path / "race.zarr"
    build = store._build

    def build_and_lose_the_race(building, sweep, metadata):
        build(building, sweep, metadata)
        path.mkdir()
        build(path, sweep, metadata)

    monkeypatch.setattr(store, "_build", build_and_lose_the_race)
    report = run_sweep(tiny_sweep(), path, workers=1)
    assert (report.found_done, report.computed) == (0, 4)
    assert store.verify(path).done.all()
    assert leftovers(tmp_path) == []


# --- 2. outputs whole or absent ------------------------------------------------------------------

def test_failed_overwrite_keeps_the_old_file(tmp_path, monkeypatch):
    """A disk that fills up while the run file is rewritten: the old file is untouched, no partial
    file is left, one line says so and the exit code is 2."""
    out = tmp_path / "run.nc"
    assert invoke("simulate", "--hairs", "1", "--duration", "0.05", "-q", "-o", out).exit_code == 0
    before = out.read_bytes()

    def full_disk(self, path, *args, **kwargs):
        Path(path).write_bytes(b"CDF\x01 truncated")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(xr.Dataset, "to_netcdf", full_disk)
    clean_error(invoke("simulate", "--hairs", "1", "--duration", "0.05", "-q", "-o", out, "--overwrite"),
                "no space left on device", "untouched")
    assert out.read_bytes() == before
    assert leftovers(tmp_path) == []


def test_a_failing_plot_leaves_none_of_the_run(tmp_path, monkeypatch):
    """--plot fails after --out and --wav were written: none of this run's files appear, and the
    earlier files stay as they were (atomic.together)."""
    import matplotlib.figure

    out, wav, plot = tmp_path / "run.nc", tmp_path / "run.wav", tmp_path / "run.png"
    out.write_bytes(b"earlier run")

    def broken(self, *args, **kwargs):
        raise OSError(errno.EIO, os.strerror(errno.EIO))

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken)
    clean_error(invoke("simulate", "--hairs", "1", "--duration", "0.05", "-q", "-o", out, "--wav", wav,
                       "--plot", plot, "--overwrite"), str(plot))
    assert out.read_bytes() == b"earlier run"
    assert not wav.exists() and not plot.exists()
    assert leftovers(tmp_path) == []


# --- 7. output paths checked first; full and read-only file systems -------------------------------

def test_output_paths_are_checked_before_the_run(tmp_path):
    long_store = tmp_path / ("s" * 251 + ".zarr")          # 256 bytes: over NAME_MAX
    cases = [
        (["simulate", "--wav", tmp_path / "run.mp3", "-o", tmp_path / "a.nc"], ("--wav", ".wav")),
        (["simulate", "--wav", tmp_path / "run", "-o", tmp_path / "a.nc"], ("--wav", ".wav")),
        (["simulate", "-o", tmp_path / "run.txt"], ("--out", ".nc")),
        (["simulate", "--json", tmp_path / "sub.json", "-o", tmp_path / "a.nc"], ("--json", "folder")),
        (["simulate", "-o", tmp_path / "missing" / "a.nc"], ("does not exist",)),
        (["sweep", "--axis", "force=0.1:1:2", "-o", long_store, "--workers", "1"], ("store", "256 bytes")),
    ]
    (tmp_path / "sub.json").mkdir()
    for args, words in cases:
        clean_error(invoke(*args, "--hairs", "1", "--duration", "0.1", "-q"), *words)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sub.json"]      # nothing written, no .nc left


def test_a_store_name_near_the_limit_works(tmp_path):
    """250-byte store names: the hidden temporary names are short, so only the final name counts."""
    path = tmp_path / ("s" * 245 + ".zarr")
    assert run_sweep(Sweep("sweep", (parse_range("force", "0.5"),), TINY), path, workers=1).computed == 1


def _mount_tmpfs(folder: Path, options: str) -> bool:
    folder.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    return subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(folder)],
                          capture_output=True).returncode == 0


@pytest.fixture
def small_disk(tmp_path):
    """A 192 KiB tmpfs (root only), or ENOSPC from every write there (monkeypatched) without."""
    folder = tmp_path / "small"
    if not _mount_tmpfs(folder, "size=192k"):
        pytest.skip("needs root to mount a small tmpfs")
    yield folder
    subprocess.run(["umount", "-l", str(folder)], check=False)      # lazy: a library may hold a file there


def test_a_full_disk_is_one_line_for_every_command(small_disk, finished_store, tmp_path):
    """simulate, analyze, sweep and sweep-export on a file system that fills up: exit 2, one line
    naming the file, nothing partial left; a sweep keeps the cells it stored."""
    run = tmp_path / "run.nc"
    assert invoke("simulate", "--hairs", "1", "--duration", "0.3", "-q", "-o", run).exit_code == 0
    ballast = small_disk / "ballast"
    ballast.write_bytes(b"\0" * 150_000)
    clean_error(invoke("simulate", "--duration", "0.2", "-q", "-o", small_disk / "big.nc"), "no space left")
    clean_error(invoke("sweep-export", finished_store, small_disk / "export.nc"), "no space left")
    result = invoke("sweep", "--axis", "force=0.1:1:4", "--hairs", "1", "--duration", "0.1", "--workers", "1", "-q",
                    "-o", small_disk / "s.zarr")
    clean_error(result, "s.zarr", "no space left")
    assert [p.name for p in small_disk.iterdir() if p.name.startswith(".")] == []
    ballast.unlink()
    fd = os.open(small_disk / "filler", os.O_WRONLY | os.O_CREAT)
    try:                            # fill the disk up to the last block: a JSON summary does not fit
        while True:
            os.write(fd, b"\0" * 1024)
    except OSError:
        os.close(fd)
    clean_error(invoke("analyze", run, "--json", small_disk / "a.json"), "a.json")
    assert not (small_disk / "a.json").exists()


def test_a_disk_filling_up_mid_sweep_keeps_the_cells_stored(tmp_path, monkeypatch):
    """The third store of a sweep that stores every batch (FLUSH_S 0) finds the disk full."""
    path = tmp_path / "full.zarr"
    write, calls = store.Writer.write, []

    def fill_up(writer, results):
        calls.append(len(results))
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        write(writer, results)

    monkeypatch.setattr(execute, "FLUSH_S", 0.0)
    monkeypatch.setattr(store.Writer, "write", fill_up)
    with pytest.raises(OutputError, match="no space left on device.*2 cells stored .* are kept, whole.*resume"):
        run_sweep(Sweep("sweep", (parse_range("force", "0.1:1:4"),), TINY), path, workers=1)
    monkeypatch.undo()
    assert run_sweep(Sweep("sweep", (parse_range("force", "0.1:1:4"),), TINY), path, workers=1).found_done == 2


def test_a_read_only_folder_is_refused_before_the_run(tmp_path, finished_store):
    folder = tmp_path / "ro"
    if not _mount_tmpfs(folder, "ro,size=64k"):
        pytest.skip("needs root to mount a read-only tmpfs")
    try:
        for args in (["simulate", "--duration", "0.1", "-q", "-o", folder / "run.nc"],
                     ["sweep", "--axis", "force=0.1:1:2", "--hairs", "1", "--duration", "0.1", "-q", "-o",
                      folder / "s.zarr"],
                     ["sweep-export", finished_store, folder / "e.nc"],
                     ["plot", "schelleng", finished_store, "-o", folder / "f.png"]):
            clean_error(invoke(*args), "read-only file system")
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=False)      # lazy: a library may hold a file there


# --- 3., 4. finishing steps, verify and repair ----------------------------------------------------

def test_finishing_steps_run_on_a_rerun_that_computes_nothing(tmp_path):
    """Killed after the last cell but before the fit: the rerun computes nothing and fits."""
    path = tmp_path / "point.zarr"
    sweep = Sweep("schelleng", (parse_range("force", "0.01:3:5"), parse_range("beta", "0.05:0.2:2")),
                  {"hairs": 1, "duration": 0.3})
    run_sweep(sweep, path, workers=1)
    fitted = {k: v for k, v in zarr.open_group(path).attrs.items() if k.startswith("schelleng_") or k == "finished"}
    assert any(k.startswith("schelleng_") for k in fitted), fitted
    assert store.verify(path).finished and store.verify(path).summary().endswith("10 of 10 cells done, finished")
    group = zarr.open_group(path, mode="r+")
    for key in fitted:
        del group.attrs[key]
    assert not store.verify(path).finished and store.verify(path).summary().endswith("finishing steps not run yet")
    report = run_sweep(sweep, path, workers=1)
    assert (report.found_done, report.computed) == (10, 0)
    assert {k: zarr.open_group(path).attrs.get(k) for k in fitted if k != "finished"} == \
        {k: v for k, v in fitted.items() if k != "finished"}


def test_deleted_chunks_mean_cells_not_done(finished_store, tmp_path):
    """Deleted regime chunk and one waveform chunk: verify reports the lost cells (exit 1), the
    plot refuses the store by name, the rerun recomputes them and matches the original."""
    path = copy_of(finished_store, tmp_path)
    shutil.rmtree(path / "regime" / "c")
    result = invoke("sweep-verify", path)
    assert result.exit_code == 1 and "4 marked done but their data is lost" in result.output, result.output
    clean_error(invoke("plot", "schelleng", path, "-o", tmp_path / "f.png"), "sweep-repair")
    report = run_sweep(tiny_sweep(), path, workers=1)
    assert (report.found_done, report.computed) == (0, 4)
    (path / WAVE[0] / "c" / "1" / "0" / "0").unlink()
    report = run_sweep(tiny_sweep(), path, workers=1)
    assert (report.found_done, report.computed) == (3, 1)
    a, b = load(path), load(finished_store)
    for name in FIGURES:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_corrupt_chunks_are_repaired(finished_store, tmp_path):
    """Garbage in the frequency chunk and in the done chunk: sweep-repair marks what is lost, the
    rerun recomputes it to the original values."""
    path = copy_of(finished_store, tmp_path)
    (path / "frequency_hz" / "c" / "0" / "0").write_bytes(b"\x28\xb5\x2f\xfd garbage")
    (path / "done" / "c" / "0" / "0").write_bytes(b"not zstd")
    assert invoke("sweep-verify", path).exit_code == 1
    result = invoke("sweep-repair", path)
    assert result.exit_code == 0 and "repaired: " in result.output, result.output
    assert invoke("sweep-verify", path).exit_code == 0
    assert run_sweep(tiny_sweep(), path, workers=1).computed == 4
    np.testing.assert_array_equal(load(path)["frequency_hz"].values, load(finished_store)["frequency_hz"].values)


def test_lost_maps_mean_cells_not_done(tmp_path):
    """A thermal store with one cell's state map deleted and another's temperature map garbled:
    verify finds exactly those two cells lost, repair marks them not done, and the rerun
    recomputes them to the original maps."""
    sweep = Sweep("sweep", (parse_range("force", "0.1:1:2"), parse_range("beta", "0.05:0.2:2")),
                  TINY | {"friction": "thermal"})
    original = tmp_path / "original.zarr"
    run_sweep(sweep, original, workers=1)
    path = copy_of(original, tmp_path / "copy")
    (path / "state_tail" / "c" / "1" / "0" / "0" / "0").unlink()
    (path / "temperature_tail" / "c" / "0" / "1" / "0" / "0").write_bytes(b"\x28\xb5\x2f\xfd garbage")
    found = store.verify(path)
    assert found.lost == 2 and not found.done[1, 0] and not found.done[0, 1], found.summary()
    assert found.damaged == ["temperature_tail[0,1]"], found.damaged
    assert invoke("sweep-repair", path).exit_code == 0
    assert store.verify(path).ok and store.verify(path).done.sum() == 2
    assert run_sweep(sweep, path, workers=1).computed == 2
    a, b = load(path), load(original)
    for name in ("state_tail", "temperature_tail"):
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_an_arrays_damaged_metadata_is_found(finished_store, tmp_path):
    """Garbage in one figure's own zarr.json (the store's consolidated copy still whole): verify
    reads each array's metadata itself, so it finds the array damaged and every cell lost."""
    path = copy_of(finished_store, tmp_path)
    (path / "frequency_hz" / "zarr.json").write_text('{"shape": [2, ')
    found = store.verify(path)
    assert found.damaged == ["frequency_hz"] and found.lost == 4, found.summary()


@pytest.mark.parametrize("damage", ["zarr.json", "parameters"])
def test_corrupt_metadata_is_a_clear_error(finished_store, tmp_path, damage):
    path = copy_of(finished_store, tmp_path)
    if damage == "zarr.json":
        (path / "zarr.json").write_text('{"attributes": {"title": "bowed')
    else:
        del zarr.open_group(path, mode="r+").attrs["parameters"]
    why = ("JSONDecodeError",) if damage == "zarr.json" else ()       # the reader's own error, named
    for args in (["sweep-verify", path], ["plot", "schelleng", path, "-o", tmp_path / "f.png"],
                 ["sweep", "--axis", "force=0.1:1:2", "--axis", "beta=0.05:0.2:2", "--hairs", "1", "--duration",
                  "0.1", "-q", "-o", path]):
        clean_error(invoke(*args), "cannot be repaired", *why)


def test_a_repaired_store_reads_as_not_finished(finished_store, tmp_path):
    """A finished store that lost a cell, repaired: it reads (load, verify) as what it holds now,
    three cells done and not finished. The reader takes the store's own metadata, always current,
    not the consolidated copy (written when the sweep finished; repair drops it)."""
    path = copy_of(finished_store, tmp_path)
    (path / WAVE[0] / "c" / "1" / "1" / "0").unlink()
    assert invoke("sweep-repair", path).exit_code == 0
    ds = load(path)
    assert "finished" not in ds.attrs and int(ds["done"].sum()) == 3 and not bool(ds["done"][1, 1])
    assert not store.verify(path).finished


# --- 5., 8. inputs -------------------------------------------------------------------------------

API_CASES = [
    ("ideal", dict(ideal="no")),
    ("tilt", dict(tilt=[[1, 1, 1], [1, 1, 1]])),
    ("tilt", dict(hairs=1, tilt="correct")),
    ("speed", dict(speed=0.0)),
    ("speed", dict(speed=1e6)),
    ("force", dict(force=1e6)),
    ("acceleration", dict(acceleration=0.0)),
    ("acceleration", dict(acceleration=-1.0)),
    ("width", dict(hairs=2, width=1e-6)),
    ("beta", dict(beta="0.1")),
    ("duration", dict(duration="0.05")),
    ("sample_rate", dict(hairs=1, sample_rate="44100")),
    ("duration", dict(duration=1e-7)),
]


@pytest.mark.parametrize("name, arguments", API_CASES, ids=[f"{n}-{a}" for n, a in API_CASES])
def test_inputs_outside_their_range_are_refused_by_name(name, arguments):
    with pytest.raises(ParameterError) as e:
        simulate(**({"duration": 0.01} | arguments))
    assert e.value.name == name


def test_an_up_bow_and_an_up_bow_start_stay_legal():
    """Negative speed is an up-bow: the bridge force of a Helmholtz up-bow is the down-bow's with
    its sign flipped (the model is odd in the bow speed)."""
    down = simulate(hairs=1, duration=0.05, speed=0.1).bridge_force
    up = simulate(hairs=1, duration=0.05, speed=-0.1).bridge_force
    np.testing.assert_allclose(up, -down, atol=1e-12 * np.abs(down).max())
    ramp = simulate(hairs=1, duration=0.05, acceleration=1.0, speed=-0.5, start="rest")
    assert ramp.dataset["bow_velocity"].values[-1] == pytest.approx(-0.05, rel=1e-3)


def test_hand_built_sweeps_are_checked():
    with pytest.raises(ParameterError, match="increase strictly"):
        Axis("force", (1.0, 0.5), "log")
    with pytest.raises(ParameterError, match="kind"):
        Sweep("bogus", (parse_range("force", "0.1:1:2"),), {})
    with pytest.raises(ParameterError, match="must be text"):
        parse_range("force", None)


def test_dynamic_friction_above_static_is_refused(tmp_path):
    with pytest.raises(ParameterError, match="mu_s"):
        friction_model("hyperbolic", mu_s=0.3, mu_d=0.8)
    from bowedstring.plots.guettler import wedge_from_store
    ds = xr.Dataset(attrs={"beta": 0.18, "f0_hz": 146.8, "impedance_kg_s": 0.5})
    with pytest.raises(ParameterError, match="mu_s"):
        wedge_from_store(ds, mu_s=0.3, mu_d=0.8)


def test_bow_weights_that_are_not_numbers_are_refused():
    with pytest.raises(ParameterError, match="tilt"):
        Bow(beta=0.1, hairs=2, tilt=("a", "b"))


# --- 6. Dask and worker processes ----------------------------------------------------------------

class Lost(Executor):
    """An executor whose scheduler is gone: every future ends cancelled."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future = Future()
        future.cancel()
        future.set_running_or_notify_cancel()
        return future


def test_a_lost_scheduler_says_the_store_is_intact(tmp_path):
    path = tmp_path / "lost.zarr"
    sweep = Sweep("sweep", (parse_range("force", "0.1:1:4"),), TINY)
    run_sweep(sweep, path, workers=1)
    group = zarr.open_group(path, mode="r+")
    group["done"][2:] = False
    with pytest.raises(StoreError, match="kept, whole.*run the same command to resume"):
        run_sweep(sweep, path, opened=(Lost(), 1))
    assert store.verify(path).done.sum() == 2


def test_a_malformed_scheduler_address_fails_at_once():
    line = clean_error(invoke("sweep", "--axis", "force=0.1:1:2", "--scheduler", "notanaddress", "-q"), "scheduler")
    assert "tcp://" in line


def test_local_workers_are_threads_of_the_sweep():
    """Local workers are threads of the sweep's own process (sweep/execute.py): each runs there,
    and opening them starts no child process, so a sweep that is killed leaves no worker running
    (before they were spawned processes, which had to watch their parent to end with it). The
    children are compared with those this process had before (none may be new): an earlier test's Dask
    LocalCluster leaves multiprocessing's resource tracker, a child of the interpreter that ends
    with it (it failed the test when the Dask test ran first in the same session)."""
    import psutil

    from bowedstring.sweep.execute import executor

    me = psutil.Process()
    before = {p.pid for p in me.children(recursive=True)}
    with executor(workers=2) as (pool, slots):
        seen = [f.result() for f in [pool.submit(lambda: (os.getpid(), {p.pid for p in me.children(recursive=True)}))
                                     for _ in range(2 * slots)]]
    assert slots == 2 and [pid for pid, _ in seen] == [os.getpid()] * 4
    assert all(children <= before for _, children in seen)           # no process started (some may have ended)


# --- 10. provenance ------------------------------------------------------------------------------

def test_every_output_records_where_it_came_from(tmp_path, finished_store, monkeypatch):
    from PIL import Image

    from bowedstring import cli, provenance

    out, plot, summary = tmp_path / "run.nc", tmp_path / "run.png", tmp_path / "run.json"
    monkeypatch.setattr(provenance, "_command", None)        # restored afterwards: later runs are library calls
    monkeypatch.setattr(sys, "argv", ["/usr/bin/bowedstring", "simulate", "--hairs", "1", "--duration", "0.05", "-q",
                                      "-o", str(out), "--plot", str(plot), "--json", str(summary)])
    with pytest.raises(SystemExit) as e:
        cli.main()
    assert e.value.code == 0
    attrs = xr.open_dataset(out).attrs
    assert attrs["bowedstring_version"] == bowedstring.__version__
    assert attrs["created"].startswith(time.strftime("%Y-", time.gmtime()))
    assert "simulate --hairs 1" in attrs["command"]
    if (Path(SRC).parent / ".git").exists():
        assert len(attrs["git_commit"].split("+")[0]) == 40
    assert "simulate" in Image.open(plot).text["Description"]
    assert json.loads(summary.read_text())["provenance"]["bowedstring_version"] == bowedstring.__version__
    monkeypatch.setattr(provenance, "_command", None)
    run = simulate(hairs=1, duration=0.02)
    assert run.dataset.attrs["command"].startswith("bowedstring.simulate(string='cello-D'")
    assert "command" in zarr.open_group(finished_store).attrs
    result = invoke("--version")
    assert result.exit_code == 0 and result.output.startswith(f"bowedstring {bowedstring.__version__}")


# --- the kill test -------------------------------------------------------------------------------

KILLS = 3


def test_a_sweep_killed_again_and_again_loses_no_cell(tmp_path):
    """SIGKILL a sweep KILLS times, each time once it stored a cell more; every restart resumes,
    the end result equals an uninterrupted run cell for cell, and no cell marked done is lost."""
    path = tmp_path / "killed.zarr"
    axes = ["--axis", "force=0.1:1:4", "--axis", "beta=0.05:0.2:3"]
    command = [sys.executable, "-c", "from bowedstring.cli import main; main()", "sweep", *axes, "--hairs", "1", "--duration", "1",
               "--workers", "1", "-q", "-o", str(path)]
    survived, seen = 0, 0
    for _ in range(KILLS):
        process = subprocess.Popen(command, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 60
        while process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
            try:
                done = int(zarr.open_group(path, mode="r")["done"][...].sum())
            except Exception:       # noqa: BLE001 (not made yet, or being written)
                continue
            if done > seen:
                break
        if process.poll() is not None:
            break
        process.send_signal(signal.SIGKILL)
        process.wait()
        found = store.verify(path)
        assert found.ok and found.lost == 0
        assert int(found.done.sum()) >= seen
        seen = int(found.done.sum())
        survived += 1
    assert survived >= 2
    result = subprocess.run(command, env=ENV, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    reference = tmp_path / "reference.zarr"
    run_sweep(Sweep("sweep", (parse_range("force", "0.1:1:4"), parse_range("beta", "0.05:0.2:3")),
                    {"hairs": 1, "duration": 1.0}), reference, workers=1)
    a, b = load(path), load(reference)
    for name in FIGURES:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
