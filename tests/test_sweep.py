"""Sweeps: the same results serially, on 2 local workers and on a Dask LocalCluster; a killed or
interrupted sweep resumes without recomputing or losing cells; Schelleng's slopes -1 and -2
from point-bow sweeps (the minimum force in steady state, at the force Schelleng's formula
gives); figures and export; bad input ends in exit code 2 with nothing written."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import zarr
from typer.testing import CliRunner

from bowedstring.cli import app
from bowedstring.errors import ParameterError
from bowedstring.plots.guettler import perfect_start_wedge
from bowedstring.strings import preset
from bowedstring.sweep import Sweep, execute, fit_lines, load, parse_axis, parse_range, run_sweep, store
from bowedstring.sweep.cell import RESULTS, WAVE
from bowedstring.sweep.schelleng import LINE_ATTRS, boundaries, schelleng_min_force

# 3 x 3 point-bow cells of 0.3 s: each about 10 ms of simulation and analysis
SMALL = ["sweep", "--axis", "force=0.1:1:3", "--axis", "beta=0.05:0.2:3", "--hairs", "1", "--duration", "0.3",
         "--quiet"]
FIGURES = list(RESULTS) + [WAVE[0], "done"]


def invoke(*args: str):
    return CliRunner().invoke(app, [str(a) for a in args])


def small_sweep(kind="sweep") -> Sweep:
    return Sweep(kind, (parse_range("force", "0.1:1:3"), parse_range("beta", "0.05:0.2:3")),
                 {"hairs": 1, "duration": 0.3})


def same_results(a: xr.Dataset, b: xr.Dataset) -> None:
    for name in FIGURES:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The small sweep run serially through the CLI: (store path, dataset)."""
    path = tmp_path_factory.mktemp("reference") / "small.zarr"
    result = invoke(*SMALL, "--workers", "1", "--out", path)
    assert result.exit_code == 0, result.output
    return path, load(path)


def test_store_holds_every_cell_with_parameters(reference):
    _, ds = reference
    assert ds["done"].all() and ds["regime"].dims == ("force", "beta")
    assert (ds["regime"] >= 0).all() and ds["regime"].attrs["flag_meanings"].split()[0] == "helmholtz"
    assert ds[WAVE[0]].shape == (3, 3, ds.sizes["wave_sample"]) and np.isfinite(ds[WAVE[0]]).all()
    assert np.isnan(ds["transient_periods"]).all()          # Helmholtz start: not applicable
    assert np.isnan(ds["max_temperature_rise_k"]).all()     # friction curve: no temperature
    assert ds.attrs["hairs"] == 1 and ds.attrs["bowedstring_version"] and "beta" not in ds.attrs


def test_store_layout_is_the_documented_one(tmp_path):
    """A thermal sweep over hairs 1 and 6 holds what docs/sweeps.md's table says: each array's
    dims, type and label; the point coordinate 0..5 (the most hairs of the grid) with the missing
    points of the one-hair cell -2; 1024 waveform and 512 map samples over 4 nominal periods;
    the waveform and the maps one chunk per cell (a cell is written whole or not at all)."""
    path = tmp_path / "hairs.zarr"
    run_sweep(Sweep("sweep", (parse_range("hairs", "1,6"),), {"duration": 0.1, "friction": "thermal"}), path, workers=1)
    ds = load(path)
    per_cell = {"regime": "int8", "slips_per_period": "float32", "partial_slips_per_period": "float32",
                "frequency_hz": "float32", "flattening_cents": "float32", "transient_periods": "float32",
                "max_temperature_rise_k": "float32", "done": "bool"}
    maps = {"state_tail": "int8", "temperature_tail": "float16"}
    for name, dtype in per_cell.items():
        assert ds[name].dims == ("hairs",) and ds[name].dtype == dtype, name
    assert ds["bridge_force_tail"].dims == ("hairs", "wave_sample") and ds["bridge_force_tail"].dtype == "float32"
    for name, dtype in maps.items():
        assert ds[name].dims == ("hairs", "map_sample", "point") and ds[name].dtype == dtype, name
    for name, unit in {"frequency_hz": "Hz", "flattening_cents": "cent", "max_temperature_rise_k": "K",
                       "bridge_force_tail": "N", "temperature_tail": "K"}.items():
        assert ds[name].attrs["units"] == unit, name
    unlabelled = [name for name, v in ds.variables.items() if not v.attrs.get("long_name")]
    assert not unlabelled, unlabelled
    assert ds["regime"].attrs["flag_meanings"] == "helmholtz double_slip decaying raucous higher_type"
    np.testing.assert_array_equal(ds["hairs"].values, [1, 6])
    np.testing.assert_array_equal(ds["point"].values, np.arange(6))
    np.testing.assert_allclose(ds["wave_sample"].values, np.arange(1024) / 256)
    np.testing.assert_allclose(ds["map_sample"].values, np.arange(512) / 128)
    one, six = ds["state_tail"].values
    assert (one[:, 1:] == -2).all() and np.isin(one[:, 0], (-1, 0, 1)).all()
    assert np.isin(six, (-1, 0, 1)).all()
    assert np.isfinite(ds["temperature_tail"].values[1]).all() and np.isnan(ds["temperature_tail"].values[0, :, 1:]).all()
    group = zarr.open_group(path, mode="r")
    assert group["bridge_force_tail"].chunks == (1, 1024)
    assert group["state_tail"].chunks == group["temperature_tail"].chunks == (1, 512, 6)


def test_two_workers_and_dask_give_the_same_results(reference, tmp_path):
    _, ds = reference
    for option in (["--workers", "2"], ["--scheduler", "local", "--workers", "2"]):
        path = tmp_path / f"{option[1]}.zarr"
        result = invoke(*SMALL, *option, "--out", path)
        assert result.exit_code == 0, result.output
        same_results(load(path), ds)


def test_cells_on_threads_equal_single_runs_bit_for_bit(tmp_path):
    """Local workers run cells at once on threads of one process (the kernel releases the GIL):
    each cell's stored figures equal, bit for bit, those of its own simulate call run alone,
    for 6 hairs and for a thermal law (its own specialised kernel)."""
    from bowedstring import simulate
    from bowedstring.sweep.cell import MAPS, figures

    sweep = Sweep("sweep", (parse_range("force", "0.002:0.5:2"), parse_range("beta", "0.06:0.12:2")),
                  {"friction": "enhanced-thermal", "duration": 0.2})
    run_sweep(sweep, tmp_path / "threads.zarr", workers=2)
    ds = load(tmp_path / "threads.zarr")
    for index in sweep.indices():
        alone = figures(simulate(**sweep.arguments(index)))
        for name in list(RESULTS) + [WAVE[0]] + list(MAPS):
            stored = ds[name].values[index]
            np.testing.assert_array_equal(stored, np.asarray(alone[name], dtype=stored.dtype), err_msg=f"{name} {index}")


def test_cells_on_threads_run_blas_on_one_thread_and_the_designs_are_unchanged():
    """While local workers (threads) run cells, BLAS runs on one thread, in the workers too, and
    afterwards on as many as before (a design's matrix products on BLAS's own threads took a core
    from another cell's kernel). The designs' BLAS product, a reflection kernel's response over
    the design grid, is bit for bit the same on one thread as on all of them."""
    from threadpoolctl import threadpool_info, threadpool_limits

    from bowedstring import reflection
    from bowedstring.run import build_plan

    def blas_threads() -> list[int]:
        return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]

    before = blas_threads()
    assert before, "numpy's BLAS is not seen by threadpoolctl"
    with execute.executor(workers=2) as (pool, slots):
        assert slots == 2
        assert set(blas_threads()) == {1} and set(pool.submit(blas_threads).result()) == {1}
    assert blas_threads() == before
    plan = build_plan(string="cello-D", beta=0.1, hairs=6, duration=0.01)
    omega_dt = 2 * np.pi * np.fft.rfftfreq(reflection.FFT_SIZE)
    for kernel in plan.bridge + plan.finger:
        with threadpool_limits(limits=1, user_api="blas"):
            alone = kernel.response(omega_dt)
        np.testing.assert_array_equal(kernel.response(omega_dt), alone)


def test_a_sweep_over_hairs_stores_each_cells_maps_on_its_own_points(tmp_path):
    """The store's maps have as many points as the most hairs of the grid: a batch written
    together (store.Writer.write) puts each cell's states and temperatures on its own points, the
    others left as NO_POINT and NaN, and its waveform whole, as its own simulate call gives them."""
    from bowedstring import simulate
    from bowedstring.sweep.cell import NO_POINT, figures

    sweep = Sweep("sweep", (parse_axis("hairs=1,3"),), {"duration": 0.1, "friction": "enhanced-thermal"})
    run_sweep(sweep, tmp_path / "hairs.zarr", workers=1)
    ds = load(tmp_path / "hairs.zarr")
    for index in sweep.indices():
        alone = figures(simulate(**sweep.arguments(index)))
        points = alone["state_tail"].shape[1]
        states, temperatures = ds["state_tail"].values[index], ds["temperature_tail"].values[index]
        np.testing.assert_array_equal(states[:, :points], alone["state_tail"])
        np.testing.assert_array_equal(temperatures[:, :points], alone["temperature_tail"])
        assert (states[:, points:] == NO_POINT).all() and np.isnan(temperatures[:, points:]).all()
        np.testing.assert_array_equal(ds[WAVE[0]].values[index], alone[WAVE[0]])


def _files(root) -> dict:
    """Every file under ``root`` (relative name -> bytes)."""
    return {str(f.relative_to(root)): f.read_bytes() for f in sorted(root.rglob("*")) if f.is_file()}


def test_chunk_files_are_the_bytes_zarr_writes(tmp_path):
    """store.Writer writes its chunks as files (sweep/chunks.py): the same files, byte for byte,
    as Zarr's own writes of the same batches, on a sweep over hairs with a thermal law (maps of
    fewer points than the store's, temperatures in float16); a waveform all NaN (the fill value)
    and a figure all NaN leave no chunk, as in Zarr, and a chunk written before is removed."""
    from bowedstring.sweep.cell import MAP_SAMPLES, MAPS, WAVE_SAMPLES

    sweep = Sweep("sweep", (parse_axis("hairs=1,3"), parse_range("beta", "0.05:0.2:3")),
                  {"duration": 0.05, "friction": "enhanced-thermal"})
    rng = np.random.default_rng(1)

    def figures(index, wave):
        points = sweep.arguments(index)["hairs"]
        return {"regime": index[1], "slips_per_period": rng.random(), "partial_slips_per_period": -0.0,
                "frequency_hz": 146.8 + rng.random(), "flattening_cents": rng.normal(),
                "transient_periods": np.inf, "max_temperature_rise_k": np.nan,
                WAVE[0]: wave.astype(np.float32),
                "state_tail": rng.integers(-1, 2, (MAP_SAMPLES, points)).astype(MAPS["state_tail"][0]),
                "temperature_tail": rng.random((MAP_SAMPLES, points)).astype(MAPS["temperature_tail"][0])}

    cells = list(sweep.indices())
    batches = [[(i, figures(i, rng.normal(size=WAVE_SAMPLES))) for i in cells[:4]],
               [(cells[4], figures(cells[4], np.full(WAVE_SAMPLES, np.nan)))],
               [(cells[0], figures(cells[0], np.full(WAVE_SAMPLES, np.nan)))]]     # rewritten: no chunk
    stores = []
    for through_zarr in (False, True):
        path = tmp_path / f"zarr-{through_zarr}.zarr"
        with store.session(path, sweep, sweep.validate()) as (group, _):
            writer = store.Writer(group)
            assert all(writer.files[name] is not None for name in FIGURES + list(MAPS))
            if through_zarr:
                writer.files = dict.fromkeys(writer.files)
            for batch in batches:
                writer.write(batch)
        stores.append(_files(path))
    ours, zarrs = stores
    assert sorted(ours) == sorted(zarrs)
    assert {k for k in ours if k.startswith(WAVE[0] + "/c/")} == {f"{WAVE[0]}/c/{i}/{j}/0" for i, j in cells[1:4]}
    assert "max_temperature_rise_k/c/0/0" not in ours
    for name in ours:
        if not name.endswith("zarr.json"):          # the metadata holds the provenance's time
            assert ours[name] == zarrs[name], name


def test_chunk_files_only_for_the_layout_they_write(tmp_path):
    """sweep/chunks.py writes the layout of a store's arrays (a local store, default chunk keys,
    bytes then zstd) and nothing else: an uncompressed array, one with other chunk keys and one
    in memory are left to Zarr's own writes."""
    from bowedstring.sweep.chunks import ChunkFiles

    def array(name, store=None, **options):
        return zarr.create_array(store=store or tmp_path / name, shape=(4, 8), chunks=(1, 8), dtype="float32",
                                 **options)

    assert ChunkFiles.of(array("default.zarr")) is not None
    assert ChunkFiles.of(array("raw.zarr", compressors=None)) is None
    assert ChunkFiles.of(array("dotted.zarr", chunk_key_encoding={"name": "default", "separator": "."})) is None
    assert ChunkFiles.of(array("memory", store=zarr.storage.MemoryStore())) is None


CHUNK_KINDS = [("float32", np.nan, False), ("float32", 0.0, True), ("float64", 1.5, False), ("int8", -1, False),
               ("int8", 0, True), ("bool", False, False), ("float16", 0.0, False)]


@pytest.mark.parametrize("dtype, fill, checksum", CHUNK_KINDS)
def test_chunk_files_equal_zarrs_for_every_kind_of_chunk(tmp_path, dtype, fill, checksum):
    """ChunkFiles.write against Zarr's own writes, byte for byte, for each type and fill value the
    store uses (and zstd's checksum on or off): a chunk of random values given in another type
    (cast to the array's, as Zarr casts), a chunk rewritten with other values, a chunk all fill
    (no file, a file there before removed), and for a zero fill a chunk of -0.0 (kept: Zarr
    compares the bits), each in a fresh array whose chunk folders do not exist yet. (Left alone by
    these tests, as equivalent: the first open's and the folder's variants, reached only when the
    folder is missing, and the fill's type, already the array's.)"""
    from zarr.codecs import BytesCodec, ZstdCodec

    from bowedstring.sweep.chunks import ChunkFiles

    rng = np.random.default_rng(3)
    n = 512                                             # a record long enough that zstd's level shows in its bytes
    given = np.round(np.cumsum(rng.normal(size=(3, 1, n)), axis=2) * 4.0) / 4.0     # float64: cast on the way in
    batches = [((0, 0), given[0]), ((1, 0), given[1]), ((0, 0), given[2]),
               ((1, 0), np.full((1, n), fill)), ((2, 0), np.full((1, n), fill))]
    if np.dtype(dtype).kind == "f" and fill == 0.0:
        batches.append(((2, 0), np.full((1, n), -0.0)))
    roots = []
    for ours in (True, False):
        root = tmp_path / f"{dtype}-{ours}.zarr"
        array = zarr.create_array(store=root, shape=(3, n), chunks=(1, n), dtype=dtype, fill_value=fill,
                                  serializer=BytesCodec(), compressors=ZstdCodec(level=9, checksum=checksum))
        files = ChunkFiles.of(array)
        assert files is not None
        for (i, j), data in batches:
            if ours:
                files.write((i, j), data)
            else:
                array[i:i + 1, n * j:n * (j + 1)] = data.astype(dtype)
        roots.append(_files(root))
    assert roots[0] == roots[1]
    assert any(name.endswith("c/2/0") for name in roots[0]) == (np.dtype(dtype).kind == "f" and fill == 0.0)


def test_chunk_files_refuse_a_wrong_shape_and_leave_the_last_chunk_when_a_write_fails(tmp_path, monkeypatch):
    """A chunk of the wrong shape is refused with the chunk, the array and both shapes named; a write
    that fails (the rename into place refused) leaves the chunk written before and no temporary file."""
    from bowedstring.sweep import chunks

    root = tmp_path / "a.zarr"
    files = chunks.ChunkFiles.of(zarr.create_array(store=root, shape=(2, 4), chunks=(1, 4), dtype="float64"))
    with pytest.raises(ValueError, match=r"chunk \(1, 0\) of .*a\.zarr: shape \(1, 3\), not \(1, 4\)"):
        files.write((1, 0), np.zeros((1, 3)))
    files.write((1, 0), np.arange(4.0).reshape(1, 4))
    before = _files(root)

    def refused(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(chunks.os, "replace", refused)
    with pytest.raises(OSError, match="No space"):
        files.write((1, 0), np.ones((1, 4)))
    assert _files(root) == before
    np.testing.assert_array_equal(zarr.open_array(root, mode="r")[1], np.arange(4.0))


def test_chunk_files_not_for_a_big_endian_array(tmp_path):
    """The files are written little-endian: an array whose bytes codec is big-endian goes through Zarr."""
    from zarr.codecs import BytesCodec

    from bowedstring.sweep.chunks import ChunkFiles

    array = zarr.create_array(store=tmp_path / "big.zarr", shape=(2, 4), chunks=(1, 4), dtype="float64",
                              serializer=BytesCodec(endian="big"))
    assert ChunkFiles.of(array) is None


def test_rerun_of_a_finished_sweep_computes_nothing(reference, tmp_path):
    path, ds = reference
    report = run_sweep(small_sweep(), path, workers=1)
    assert (report.found_done, report.computed) == (9, 0)
    same_results(load(path), ds)


@pytest.mark.parametrize("workers", [1, 2])
def test_interrupted_sweep_resumes_without_recomputing(reference, tmp_path, workers):
    """Stopped (Ctrl-C) once its first cells are stored (the first store is at once: one batch
    of one cell, or on two threads the batches completed by then): in this process, and on two
    threads, whose batches in flight are then dropped unstored."""
    _, ds = reference
    path = tmp_path / "interrupted.zarr"
    stored = []

    def stop(cells):
        stored.append(cells)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(small_sweep(), path, workers=workers, advance=stop)
    done = int(zarr.open_group(path, mode="r")["done"][...].sum())
    assert done == stored[0] and 1 <= done <= (1 if workers == 1 else 2 * workers)     # the batches in flight
    report = run_sweep(small_sweep(), path, workers=1)
    assert (report.found_done, report.computed) == (done, 9 - done)
    same_results(load(path), ds)


@pytest.mark.parametrize("flush_cells, stores", [(256, [1, 8]), (3, [1, 3, 3, 2])])
def test_cells_are_stored_at_most_once_per_flush_time(reference, tmp_path, monkeypatch, flush_cells, stores):
    """One cell per batch in this process: the first batch is stored at once, the others held
    while the last store is under FLUSH_S old (here never: 1000 s) until FLUSH_CELLS are held or
    the sweep ends; the store holds the same figures as one written batch by batch."""
    _, ds = reference
    calls, write = [], store.Writer.write

    def counted(writer, results):
        calls.append(len(results))
        write(writer, results)

    monkeypatch.setattr(execute, "FLUSH_S", 1000.0)
    monkeypatch.setattr(execute, "FLUSH_CELLS", flush_cells)
    monkeypatch.setattr(store.Writer, "write", counted)
    path = tmp_path / "held.zarr"
    run_sweep(small_sweep(), path, workers=1)
    assert calls == stores
    same_results(load(path), ds)


def test_killed_sweep_resumes_and_matches(tmp_path):
    """A sweep process killed (SIGKILL) after its first cells, restarted with the same command,
    completes with the results of an uninterrupted run and computes only the missing cells."""
    path = tmp_path / "killed.zarr"
    axes = (parse_range("force", "0.1:1:3"), parse_range("beta", "0.05:0.2:3"))
    command = [sys.executable, "-c", "from bowedstring.cli import main; main()", "sweep", "--axis", "force=0.1:1:3",
               "--axis", "beta=0.05:0.2:3", "--duration", "3", "--workers", "1", "--out", str(path)]
    process = subprocess.Popen(command + ["--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    done, deadline = 0, time.monotonic() + 60
    while done == 0 and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
        if (path / "done" / "zarr.json").exists():
            done = int(zarr.open_group(path, mode="r")["done"][...].sum())
    process.send_signal(signal.SIGKILL)
    process.wait()
    done = int(zarr.open_group(path, mode="r")["done"][...].sum())
    assert 0 < done < 9, process.stderr.read().decode()
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert f"{done} found done, {9 - done} computed" in result.stdout
    uninterrupted = tmp_path / "uninterrupted.zarr"
    run_sweep(Sweep("sweep", axes, {"duration": 3.0}), uninterrupted, workers=1)
    same_results(load(path), load(uninterrupted))


@pytest.fixture(scope="module")
def point_bow_lines(tmp_path_factory) -> dict:
    """Schelleng lines fitted to a 6 x 12 point-bow friction-curve diagram, beta 0.03-0.3,
    force 0.03-5 N (the maximum-force boundary inside the grid), 0.5 s per cell."""
    path = tmp_path_factory.mktemp("schelleng") / "point.zarr"
    result = invoke("schelleng", "--betas", "0.03:0.3:6", "--forces", "0.03:5:12", "--hairs", "1",
                    "--duration", "0.5", "--workers", "2", "--out", path, "--quiet")
    assert result.exit_code == 0, result.output
    return load(path).attrs


@pytest.fixture(scope="module")
def steady_minimum(tmp_path_factory):
    """(store attributes, lower boundaries) of a 5 x 25 point-bow friction-curve diagram, beta
    0.03-0.2, force 0.2-50 mN around the minimum force, 10 s per cell: the minimum force is a
    steady-state limit, and a Helmholtz start on the cello D (fundamental decay time
    Q1 / (pi f0) = 3.2 s) takes seconds to leave Helmholtz motion just below it (docs/sweeps.md)."""
    path = tmp_path_factory.mktemp("schelleng") / "minimum.zarr"
    result = invoke("schelleng", "--betas", "0.03:0.2:5", "--forces", "0.0002:0.05:25", "--hairs", "1",
                    "--duration", "10", "--workers", "2", "--out", path, "--quiet")
    assert result.exit_code == 0, result.output
    ds = load(path)
    return ds.attrs, boundaries(ds)["min"]


def test_schelleng_maximum_force_has_slope_minus_1(point_bow_lines):
    assert point_bow_lines["schelleng_max_columns"] >= 3
    assert point_bow_lines["schelleng_max_fitted_slope"] == pytest.approx(-1.0, abs=0.25)


def test_schelleng_minimum_force_has_slope_minus_2(steady_minimum):
    """In steady state the Helmholtz -> double-slip (or multi-slip) boundary follows Schelleng's
    beta^-2 (measured -1.84), at the force Schelleng's formula gives for the termination
    resistance that loses what the string's fundamental loses, R = 2 Z0 Q1 / pi = 513 kg/s
    (measured 0.92-1.0 of it for beta 0.03-0.12, 1.3 at beta 0.2)."""
    attrs, rows = steady_minimum
    assert attrs["schelleng_min_columns"] >= 4
    assert attrs["schelleng_min_fitted_slope"] == pytest.approx(-2.0, abs=0.3)
    ratio = rows[:, 1] / schelleng_min_force(preset("cello-D"), rows[:, 0])
    assert np.all((ratio > 0.7) & (ratio < 1.5)), ratio
    predicted = schelleng_min_force(preset("cello-D"), 1.0)      # the coefficient C of C / beta^2
    assert 0.75 < attrs["schelleng_min_coefficient_n"] / predicted < 1.35


def test_fit_recovers_lines_of_a_synthetic_diagram():
    beta = np.geomspace(0.02, 0.3, 12)
    force = np.geomspace(0.005, 5, 40)
    f, b = np.meshgrid(force, beta, indexing="ij")
    regime = np.where(f > 0.06 / b, 3, np.where(f < 2e-4 / b**2, 1, 0)).astype(np.int8)
    ds = xr.Dataset({"regime": (("force", "beta"), regime,
                                {"flag_meanings": "helmholtz double_slip decaying raucous higher_type"}),
                     "done": (("force", "beta"), np.ones_like(regime, bool))},
                    coords={"force": force, "beta": beta})
    lines = fit_lines(ds)
    assert lines["schelleng_max_fitted_slope"] == pytest.approx(-1.0, abs=0.05)
    assert lines["schelleng_min_fitted_slope"] == pytest.approx(-2.0, abs=0.05)
    step = force[1] / force[0]
    assert 1 / step < lines["schelleng_max_coefficient_n"] / 0.06 < step
    assert 1 / step < lines["schelleng_min_coefficient_n"] / 2e-4 < step


def test_fit_bridges_isolated_cells_and_counts_multi_slip_motions_below():
    """An isolated double-slip cell inside the Helmholtz band (a start that settled into a
    coexisting motion) does not end the band; a triple-slip higher type below it marks the
    minimum force like double slipping; a one-slip higher type below it (S-motion) does not."""
    beta = np.geomspace(0.03, 0.2, 4)
    force = np.geomspace(1e-4, 1.0, 30)
    f, b = np.meshgrid(force, beta, indexing="ij")
    regime = np.where(f > 0.06 / b, 3, np.where(f < 2e-5 / b**2, 4, 0)).astype(np.int8)
    slips = np.where(regime == 4, 3.0, 1.0)
    slips[:, -1] = 1.0                                           # last column: S-motion below
    lowest = [int(np.argmax(regime[:, j] == 0)) for j in range(beta.size)]
    for j, i in enumerate(lowest[:3]):
        regime[i + 2, j] = 1                                     # isolated cell two above the band's foot
    ds = xr.Dataset({"regime": (("force", "beta"), regime,
                                {"flag_meanings": "helmholtz double_slip decaying raucous higher_type"}),
                     "slips_per_period": (("force", "beta"), slips),
                     "done": (("force", "beta"), np.ones_like(regime, bool))},
                    coords={"force": force, "beta": beta})
    rows = boundaries(ds)["min"]
    np.testing.assert_allclose(rows[:, 0], beta[:3])
    np.testing.assert_allclose(rows[:, 1], [np.sqrt(force[i - 1] * force[i]) for i in lowest[:3]])
    np.testing.assert_allclose(boundaries(ds)["max"][:, 0], beta[0.06 / beta < force[-1]])


def test_stored_lines_are_the_fit_of_the_loaded_store(tmp_path):
    """The lines a finished store holds (fitted from its Zarr arrays, without xarray) are those
    fitted to the store loaded as a Dataset, also with beta as the first axis."""
    sweep = Sweep("sweep", (parse_range("beta", "0.1:0.3:3"), parse_range("force", "0.05:5:5")),
                  {"hairs": 1, "duration": 0.3})
    run_sweep(sweep, tmp_path / "lines.zarr", workers=1)
    ds = load(tmp_path / "lines.zarr")
    lines = fit_lines(ds)
    assert lines["schelleng_max_columns"] >= 2
    assert {k: ds.attrs[k] for k in LINE_ATTRS if k in ds.attrs} == lines


def test_guettler_wedge_at_beta_018():
    """Guettler 2002 eqs. 8a-b for cello-D (Z0 0.55 kg/s, f0 146.83 Hz), mu_s 1.2, mu_d 0.35."""
    lo, hi = perfect_start_wedge(0.18, 1.2, 0.35, 1 / 146.83, 0.55)
    assert lo == pytest.approx(4.45, rel=0.01) and hi == pytest.approx(9.66, rel=0.01)


@pytest.mark.parametrize("kind", ["schelleng", "flattening", "stack"])
def test_figures_from_a_store(reference, tmp_path, kind):
    path, _ = reference
    for suffix in (".png", ".svg"):
        out = tmp_path / f"{kind}{suffix}"
        result = invoke("plot", kind, path, path, "--column", "0.1", "--mark", "0.1", "--out", out)
        assert result.exit_code == 0, result.output
        assert out.stat().st_size > 1000


def test_guettler_figure_and_netcdf_export(tmp_path):
    path = tmp_path / "guettler.zarr"
    result = invoke("guettler", "--forces", "0.1:1:2", "--accelerations", "1:2:2", "--hairs", "1", "--workers", "1",
                    "--out", path, "--quiet")
    assert result.exit_code == 0, result.output
    ds = load(path)
    assert ds["transient_periods"].dims == ("force", "acceleration") and ds.attrs["start"] == "rest"
    assert not np.isnan(ds["transient_periods"]).any()
    assert invoke("plot", "guettler", path, "--out", tmp_path / "g.png").exit_code == 0
    assert invoke("sweep-export", path, tmp_path / "g.nc").exit_code == 0
    exported = xr.load_dataset(tmp_path / "g.nc")
    np.testing.assert_array_equal(exported["transient_periods"].values, ds["transient_periods"].values)
    assert exported.attrs["parameters"] == ds.attrs["parameters"]


@pytest.mark.parametrize("text", ["0.3:0.02:5", "0.02:0.3:0", "a:0.3:5", "0.02:0.3:2.5", "0:0.3:5", "-1:0.3:5",
                                  "0.02:0.3", "0.02:0.3:5:7", "0.1:0.1:3", "nan:0.3:4"])
def test_bad_ranges_are_refused(tmp_path, text):
    out = tmp_path / "bad.zarr"
    result = invoke("schelleng", "--betas", text, "--out", out)
    assert result.exit_code == 2 and "error: --betas" in result.output and "Traceback" not in result.output
    assert not out.exists()


@pytest.mark.parametrize("text", ["beta", "tension=1:2:3", "beta=0.1:0.2:3:cubic", "force=1,0.5", "hairs=1:6:4"])
def test_bad_axes_are_refused(text):
    with pytest.raises(ParameterError, match="--axis"):
        parse_axis(text)


def test_out_of_range_parameters_are_refused_before_writing(tmp_path):
    out = tmp_path / "bad.zarr"
    result = invoke("schelleng", "--betas", "0.1:0.6:3", "--out", out)
    assert result.exit_code == 2 and "error: beta" in result.output and not out.exists()


def test_path_holding_something_else_is_refused(tmp_path):
    other = tmp_path / "notes.zarr"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    for path in (other, other / "keep.txt"):
        result = invoke(*SMALL, "--out", path)
        assert result.exit_code == 2 and "not a bowedstring sweep" in result.output
    assert sorted(p.name for p in other.iterdir()) == ["keep.txt"] and (other / "keep.txt").read_text() == "mine"


def test_changed_parameters_are_refused(reference):
    path, _ = reference
    before = sorted((p.relative_to(path), p.stat().st_mtime_ns) for p in path.rglob("*"))
    result = invoke(*SMALL, "--speed", "0.1", "--out", path)
    assert result.exit_code == 2 and "holds a different sweep" in result.output and "speed" in result.output
    assert f"store = '{path}'" in result.output.replace("\n", ""), result.output      # the store refused is named
    assert sorted((p.relative_to(path), p.stat().st_mtime_ns) for p in path.rglob("*")) == before


def test_a_changed_axis_or_grid_is_named_when_refused(reference):
    """A resume over other axes names both lists; over the same axes with another grid, the axis."""
    path, _ = reference
    other_axes = ["sweep", "--axis", "force=0.1:1:3", "--axis", "speed=0.05:0.2:3", *SMALL[5:]]
    result = invoke(*other_axes, "--out", path)
    assert result.exit_code == 2 and "axes ['force', 'beta'] there, ['force', 'speed'] asked" in result.output, result.output
    result = invoke(*[a.replace("beta=0.05:0.2:3", "beta=0.05:0.2:4") for a in SMALL], "--out", path)
    assert result.exit_code == 2 and "(beta axis)" in result.output, result.output


def test_unreachable_scheduler_fails_fast(tmp_path):
    out = tmp_path / "s.zarr"
    t0 = time.monotonic()
    result = invoke(*SMALL, "--scheduler", "tcp://127.0.0.1:9", "--out", out)
    assert time.monotonic() - t0 < 15
    assert result.exit_code == 2 and "error: scheduler" in result.output and not out.exists()


def test_bad_plot_requests_are_refused(reference, tmp_path):
    path, _ = reference
    for args in (["stack", path], ["contour", path], ["schelleng", tmp_path], ["schelleng", path, "--out", "x.gif"]):
        result = invoke("plot", *args)
        assert result.exit_code == 2 and "error:" in result.output, args
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("cells, slots", [(400, 2), (400, 8), (7, 2), (1, 4), (5000, 2)])
def test_batches_cover_every_cell_in_order_and_shrink_towards_the_end(cells, slots):
    """Every cell once, in order; no batch over MAX_BATCH or over about 1/16 of a worker's share;
    sizes never grow, and once fewer cells are left than TAIL workers' worth of a batch, each batch
    is at most 1 / (TAIL slots) of what is left after the batches before it (at least one cell),
    so that the last batches are single cells and the workers finish together."""
    todo = list(range(cells))
    cut = execute.batches(todo, slots)
    assert [c for batch in cut for c in batch] == todo
    sizes = [len(batch) for batch in cut]
    assert max(sizes) <= min(execute.MAX_BATCH, max(1, -(-cells // (execute.BATCHES_PER_WORKER * slots))))
    assert sizes == sorted(sizes, reverse=True) and sizes[-1] == 1
    left = cells
    for size in sizes:
        assert size <= max(1, left // (execute.TAIL * slots))
        left -= size
    if cells >= 400:
        assert sizes[0] == max(sizes) and len(cut) <= cells // sizes[0] + 4 * execute.TAIL * slots * sizes[0].bit_length()


def test_workers_must_be_positive(tmp_path):
    result = invoke(*SMALL, "--workers", "0", "--out", tmp_path / "w.zarr")
    assert result.exit_code == 2 and "error: workers" in result.output and not (tmp_path / "w.zarr").exists()


def test_nothing_left_when_the_first_cells_fail(tmp_path):
    """A run the analysis refuses (too short) leaves no store behind."""
    out = tmp_path / "short.zarr"
    result = invoke(*SMALL, "--duration", "0.001", "--out", out)
    assert result.exit_code == 2 and "error:" in result.output and not out.exists()


def test_cells_below_the_minimum_force_run_until_their_decay_is_resolved():
    """resolve_below: a cell below that many times Schelleng's minimum force (1.73 mN at beta 0.1
    on the cello D) runs the fundamental's decay time tau1 = Q1 / (pi f0) = 1465.6 / (pi 146.83)
    = 3.177 s plus 2 periods (13.6 ms), rounded up to 3.2 s (x 1.25: 3.99 -> 4.0 s); the others
    the fixed duration. Without it the sweep's parameters, and so its stores, are as before."""
    axes = (parse_range("force", "0.001,0.1"), parse_range("beta", "0.1"))
    plain = Sweep("schelleng", axes, {"duration": 0.5, "hairs": 1})
    assert plain.durations().tolist() == [[0.5], [0.5]] and "resolve_below" not in plain.parameters()
    resolved = Sweep("schelleng", axes, {"duration": 0.5, "hairs": 1}, resolve_below=2.0)
    assert resolved.durations().tolist() == [[3.2], [0.5]]
    assert resolved.arguments((0, 0))["duration"] == 3.2 and resolved.signature() != plain.signature()
    longer = Sweep("schelleng", axes, {"duration": 0.5, "hairs": 1}, resolve_below=2.0, resolve_decay_times=1.25)
    assert longer.durations().tolist() == [[4.0], [0.5]]
    for options in ({"resolve_below": 0.0}, {"resolve_below": 2.0, "resolve_decay_times": 0.5}):
        with pytest.raises(ParameterError):
            Sweep("schelleng", axes, {"duration": 0.5}, **options)
