"""The sweep store: a Zarr (v3) group written as cells complete, with a ``done`` mask.

Layout (docs/sweeps.md): one coordinate array per swept axis (units, scale); every figure of
cell.RESULTS as an array over the axes in one chunk; ``bridge_force_tail`` and the per-point
records of cell.MAPS (``state_tail``; ``temperature_tail`` for a thermal law; over ``map_sample``
and ``point``, as many points as the most hairs of the grid) with one chunk per cell; ``done``
(bool) over the axes. Group attributes: ``title`` (STORE_TITLE), the provenance
(provenance.py), the sweep kind, ``parameters`` (JSON of what decides the results, compared on
resume), the run metadata common to all cells and, once every cell is done and the finishing
steps have run, ``finished``.

What a reader may rely on (docs/reliability.md):

* one writer at a time: a sweep holds an exclusive ``flock`` on the store's folder while it
  writes (``session``; no lock file, so the store holds only Zarr objects); the operating system
  drops the lock when the process ends, however it ends, so a killed sweep never leaves the
  store locked;
* a cell marked done has its data: each chunk is written to a temporary file and renamed into
  place (chunks.py; Zarr 3's local store does the same for the metadata), so every chunk is old
  or new, never torn; ``Writer.write`` stores a batch's figures, then its waveforms, then its
  done flags, and the lock rules out a second writer of the same chunks (the writer keeps the
  one-chunk arrays in memory and writes them whole), so ``done`` never runs ahead of the data;
* damage is found, not believed: ``verify`` reads every chunk; a done cell whose figures,
  waveform or maps are missing or unreadable counts as not done; ``session`` repairs before resuming, so
  those cells are recomputed; ``load`` refuses a damaged store with what to run.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import zarr

from ..atomic import TEMP_PREFIX, describe_os_error, replacing
from ..errors import OutputError, ParameterError, StoreError
from ..provenance import provenance
from .cell import MAP_SAMPLES, MAPS, NO_POINT, RESULTS, WAVE, WAVE_PERIODS, WAVE_SAMPLES
from .chunks import ChunkFiles
from .grid import SWEEPABLE
from .spec import Sweep

if TYPE_CHECKING:           # xarray (with pandas) only for load(): a sweep starts without it (docs/sweeps.md)
    import xarray as xr

STORE_TITLE = "bowedstring sweep"
WAVE_DIM = "wave_sample"
MAP_DIMS = ("map_sample", "point")
FINISHED = "finished"          # attribute: UTC date at which every cell was done and the finishing steps ran
FLAGS = "done"
REPAIR_HINT = "run `bowedstring sweep-repair {path}`, then the same sweep command to recompute the lost cells"


def _metadata_error(path: Path, what: str, e: Exception | None = None) -> StoreError:
    why = "" if e is None else f" ({type(e).__name__}: {e})"
    return StoreError(f"store {path}: {what}{why}; it cannot be repaired: remove it (or choose another path) "
                      "and rerun the sweep")


def _open(path: Path, mode: str = "r") -> zarr.Group:
    """The sweep store at ``path``, or a clear error if there is none, it holds anything else or
    its group metadata is unreadable."""
    if not path.exists():
        raise ParameterError("store", str(path), "does not exist")
    if path.is_dir() and (path / "zarr.json").is_file():
        try:
            json.loads((path / "zarr.json").read_text())
        except (OSError, ValueError) as e:
            raise _metadata_error(path, "its metadata (zarr.json) is unreadable", e) from None
    try:
        group = zarr.open_group(path, mode=mode, use_consolidated=False)
    except (OSError, ValueError, zarr.errors.BaseZarrError):     # missing, not Zarr, or an array
        group = None
    if group is None or group.attrs.get("title") != STORE_TITLE:
        raise ParameterError("store", str(path), "holds something that is not a bowedstring sweep store; "
                             "choose another path")
    try:
        json.loads(group.attrs["parameters"])
    except (KeyError, TypeError, ValueError) as e:
        raise _metadata_error(path, "its sweep parameters are missing or unreadable", e) from None
    return group


@contextmanager
def _lock(path: Path):
    """Hold the exclusive lock of the store (folder) at ``path``; StoreError if another process holds it."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as e:
        raise OutputError(path, f"cannot be opened for writing: {describe_os_error(e)}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise StoreError(f"store {path} is in use by another sweep; wait for it to end, or choose another "
                             "path") from None
        yield
    finally:
        os.close(fd)            # releases the lock


def check_resumable(path: str | Path, sweep: Sweep) -> np.ndarray | None:
    """Before anything runs: None if no store exists at ``path`` and one may be made there; else
    the done mask (verified, see ``verify``) of the sweep store there, which must hold the same
    sweep and not be in use."""
    from ..run import check_folder

    path = Path(path)
    check_folder(path, "store")
    if not path.exists():
        return None
    group = _open(path)
    _same_sweep(path, group, sweep)
    with _lock(path):
        pass
    return verify(path).done


def _same_sweep(path: Path, group: zarr.Group, sweep: Sweep) -> None:
    held = json.loads(group.attrs["parameters"])
    if held != json.loads(sweep.signature()):
        raise ParameterError("store", str(path), "holds a different sweep (" + _differences(held, sweep.parameters())
                             + "); rerun with the same parameters to resume, or choose another path")


def _differences(held: dict, asked: dict) -> str:
    asked = json.loads(json.dumps(asked))
    diffs = []
    held_axes = {a["name"]: a for a in held["axes"]}
    asked_axes = {a["name"]: a for a in asked["axes"]}
    if list(held_axes) != list(asked_axes):
        diffs.append(f"axes {list(held_axes)} there, {list(asked_axes)} asked")
    else:
        diffs += [f"{name} axis" for name in held_axes if held_axes[name] != asked_axes[name]]
    for part in ("fixed", "friction_options"):
        keys = sorted(set(held[part]) | set(asked[part]))
        diffs += [f"{k} {held[part].get(k)!r} there, {asked[part].get(k)!r} asked" for k in keys
                  if held[part].get(k) != asked[part].get(k)]
    others = sorted((set(held) | set(asked)) - {"axes", "fixed", "friction_options"})   # e.g. string_sha256
    diffs += [f"{k} {held.get(k)!r} there, {asked.get(k)!r} asked" for k in others if held.get(k) != asked.get(k)]
    return "; ".join(diffs)


def _arrays(dims: list, shape: tuple) -> dict:
    """name -> create_array keywords of every data array of a store over ``dims`` x ``shape``
    (chunks compressed by Zarr's default, zstd: a store 1.8 times smaller for 0.1-0.3 ms of CPU
    per cell; benchmarks/RESULTS.md, "Session 9: outside the kernel")."""
    from ..analysis import REGIMES

    specs = {}
    for name, (dtype, fill, attrs) in RESULTS.items():
        if name == "regime":
            attrs = attrs | {"flag_values": list(range(len(REGIMES))), "flag_meanings": " ".join(REGIMES),
                             "comment": "-1: not computed yet"}
        specs[name] = dict(shape=shape, chunks=shape, dtype=dtype, fill_value=fill, dimension_names=dims,
                           attributes=attrs)
    name, dtype, attrs = WAVE
    specs[name] = dict(shape=shape + (WAVE_SAMPLES,), chunks=(1,) * len(shape) + (WAVE_SAMPLES,), dtype=dtype,
                       fill_value=np.nan, dimension_names=dims + [WAVE_DIM], attributes=attrs)
    specs[FLAGS] = dict(shape=shape, chunks=shape, dtype="bool", fill_value=False, dimension_names=dims,
                        attributes={"long_name": "cell computed and stored"})
    return specs


def _build(building: Path, sweep: Sweep, metadata: dict) -> None:
    """A new, empty store for ``sweep`` in the (empty) folder ``building``, its metadata also
    consolidated (so that ``xr.open_zarr`` opens it without a warning; this module reads the
    metadata itself, not the consolidated copy, which ``finish`` refreshes)."""
    group = zarr.open_group(building, mode="w")
    dims = list(sweep.dims)
    for axis in sweep.axes:
        unit, _, long_name = SWEEPABLE[axis.name]
        coord = group.create_array(axis.name, shape=(len(axis.values),), dtype="int64" if axis.name == "hairs" else "float64",
                                   dimension_names=[axis.name],
                                   attributes={"units": unit, "long_name": long_name, "scale": axis.scale})
        coord[...] = np.asarray(axis.values)
    wave = group.create_array(WAVE_DIM, shape=(WAVE_SAMPLES,), dtype="float64", dimension_names=[WAVE_DIM],
                              attributes={"units": "1", "long_name": "time in nominal periods 1/f0 from the extract's start"})
    wave[...] = WAVE_PERIODS * np.arange(WAVE_SAMPLES) / WAVE_SAMPLES
    for name, spec in _arrays(dims, sweep.shape).items():
        group.create_array(name, **spec)
    _create_maps(group, sweep, dims, sweep.shape)
    attrs = {k: (json.dumps(v) if isinstance(v, (list, dict)) else v) for k, v in metadata.items()}
    group.attrs.update(attrs | provenance() | {"title": STORE_TITLE, "sweep_kind": sweep.kind,
                                               "dims": " ".join(dims), "parameters": sweep.signature()})
    _consolidate(building)


def _create_maps(group: zarr.Group, sweep: Sweep, dims: list, shape: tuple) -> None:
    """The MAPS arrays (temperature only for a thermal law) and their coordinates."""
    from ..friction import friction_model

    points = max(int(args["hairs"]) for args in sweep.corners())
    thermal = friction_model(sweep.fixed["friction"], **sweep.friction_options).thermal
    times = group.create_array(MAP_DIMS[0], shape=(MAP_SAMPLES,), dtype="float64", dimension_names=[MAP_DIMS[0]],
                               attributes={"units": "1", "long_name": "time in nominal periods 1/f0 from the extract's start"})
    times[...] = WAVE_PERIODS * np.arange(MAP_SAMPLES) / MAP_SAMPLES
    group.create_array(MAP_DIMS[1], shape=(points,), dtype="int64", dimension_names=[MAP_DIMS[1]],
                       attributes={"long_name": "contact point, 0 = bridge-side edge"})[...] = np.arange(points)
    for name, (dtype, fill, attrs) in MAPS.items():
        if name != "temperature_tail" or thermal:
            group.create_array(name, shape=shape + (MAP_SAMPLES, points), chunks=(1,) * len(shape) + (MAP_SAMPLES, points),
                               dtype=dtype, fill_value=fill, dimension_names=dims + list(MAP_DIMS), attributes=attrs)


@contextmanager
def session(path: str | Path, sweep: Sweep, metadata: dict):
    """Yield (group open for writing, done mask) of the store of ``sweep`` at ``path``, holding its
    lock throughout. An absent store is built in a short-named folder beside ``path`` (locked
    already) and renamed into place, so that a store is never half made; if another sweep made it
    first, that store is used (and found in use). An existing store is repaired first (``repair``)."""
    path = Path(path)
    if not path.exists():
        try:
            building = Path(tempfile.mkdtemp(dir=path.parent, prefix=TEMP_PREFIX, suffix=".partial"))
        except OSError as e:
            raise OutputError(path, f"cannot be made: {describe_os_error(e)}") from None
        try:
            with _lock(building):
                _build(building, sweep, metadata)
                os.rename(building, path)
                yield zarr.open_group(path, mode="r+", use_consolidated=False), np.zeros(sweep.shape, dtype=bool)
                return
        except OSError as e:
            if e.errno not in (errno.ENOTEMPTY, errno.EEXIST) or not path.exists():
                raise OutputError(path, f"could not be made: {describe_os_error(e)}") from None
        finally:
            if building.exists():
                shutil.rmtree(building)
    group = _open(path, mode="r+")
    _same_sweep(path, group, sweep)
    with _lock(path):
        yield group, repair(path).done


def remove(path: str | Path) -> None:
    """Delete the store at ``path`` (only a sweep store)."""
    _open(Path(path))
    shutil.rmtree(path)


class Writer:
    """Stores completed cells in a store that ``session`` holds (so no other writer changes it):
    each cell's figures, then their waveforms and maps, then their done flags, the order a reader
    relies on (module docstring). The arrays are opened once (a metadata read each, 1-3 ms), and
    the one-chunk arrays (the figures of cell.RESULTS and ``done``) are read once, when the
    writer is made, kept here and written whole at each ``write``: none is read back, changed and
    rewritten per batch. Chunks are written as files (chunks.ChunkFiles: Zarr's bytes, without
    its per-chunk Python), through Zarr for an array in another layout."""

    def __init__(self, group: zarr.Group):
        self.arrays = dict(group.arrays())
        self.files = {name: ChunkFiles.of(array) for name, array in self.arrays.items()}
        self.grids = {name: self.arrays[name][...] for name in (*RESULTS, FLAGS)}

    def _whole(self, name: str) -> None:
        """Write the one-chunk array ``name`` from its grid."""
        files = self.files[name]
        if files is None:
            self.arrays[name][...] = self.grids[name]
        else:
            files.write((0,) * self.grids[name].ndim, self.grids[name])

    def write(self, results: list[tuple[tuple, dict]]) -> None:
        """Store the figures of ``results``, (cell index, cell.figures) pairs, and mark them done."""
        where = tuple(np.array(i) for i in zip(*(index for index, _ in results)))
        for name, (dtype, _, _) in RESULTS.items():
            self.grids[name][where] = np.array([r[name] for _, r in results], dtype=dtype)
            self._whole(name)
        for name in (WAVE[0], *MAPS):
            records = [(index, r[name]) for index, r in results if name in r]
            if records and name in self.arrays:          # stores made before the maps have none
                self._records(name, records)
        self.grids[FLAGS][where] = True                  # only now: the data of these cells is stored
        self._whole(FLAGS)

    def _records(self, name: str, records: list[tuple[tuple, np.ndarray]]) -> None:
        """Write each (cell index, record) of a batch into the per-cell array ``name``, a chunk per
        cell (cells first, then the record's axes; a record may be shorter than the chunk along
        them, a bow with fewer points: the rest is the fill value)."""
        files = self.files[name]
        if files is None:
            _write_records(self.arrays[name], records)
            return
        inner = files.shape[len(records[0][0]):]
        for index, record in records:
            if record.shape != inner:
                whole = np.full(inner, files.fill, dtype=files.dtype)
                whole[tuple(slice(n) for n in record.shape)] = record
                record = whole
            files.write(index + (0,) * len(inner), record.reshape(files.shape))


def _write_records(array: zarr.Array, records: list[tuple[tuple, np.ndarray]]) -> None:
    """Write each (cell index, record) of a batch into ``array`` (cells first, then the record's
    axes; a record may be shorter than the array along them: a bow with fewer points) in one
    coordinate selection, so that Zarr writes the batch's chunks together rather than one call
    per cell (about 1-3 ms each)."""
    coordinates, values = [], []
    for index, record in records:
        inner = np.indices(record.shape).reshape(record.ndim, -1)       # the record's own axes
        cell = np.repeat(np.array(index, dtype=np.int64)[:, None], inner.shape[1], axis=1)
        coordinates.append(np.vstack([cell, inner]))
        values.append(record.reshape(-1))
    array.vindex[tuple(np.hstack(coordinates))] = np.concatenate(values)


@dataclass
class Verification:
    """What ``verify`` found: ``done``, the cells done with their data whole; ``marked``, the
    cells the store marked done; ``damaged``, arrays (or 'NAME[cell]') unreadable or missing;
    ``finished``: the finishing steps ran."""

    path: str
    done: np.ndarray
    marked: int
    damaged: list = field(default_factory=list)
    finished: bool = False

    @property
    def lost(self) -> int:
        """Cells marked done whose data is missing or unreadable."""
        return self.marked - int(self.done.sum())

    @property
    def ok(self) -> bool:
        return not self.damaged and self.lost == 0

    def summary(self) -> str:
        cells = self.done.size
        text = f"{self.path}: {int(self.done.sum())} of {cells} cells done"
        if not self.ok:
            text += (f"; {self.lost} marked done but their data is lost"
                     + (f"; unreadable or missing: {', '.join(self.damaged)}" if self.damaged else ""))
        elif self.done.all():
            text += ", finished" if self.finished else ", finishing steps not run yet"
        return text


def _read(group: zarr.Group, name: str):
    """The whole array ``name``, or None if it cannot be read (missing metadata or chunk bytes)."""
    try:
        return group[name][...]
    except Exception:       # noqa: BLE001 (any codec, metadata or I/O error: the array is damaged)
        return None


def _cells_written(name: str, data) -> np.ndarray:
    """Per cell of a per-cell record ``data`` (WAVE or a MAPS array, cells first): written whole.
    A missing chunk reads as the fill value: NaN in the waveform and the temperatures, NO_POINT
    in the states of point 0, which every bow has."""
    if name == "state_tail":
        return (data[..., 0] != NO_POINT).all(axis=-1)
    if name == "temperature_tail":
        return np.isfinite(data[..., 0]).all(axis=-1)
    return np.isfinite(data).all(axis=-1)


def verify(path: str | Path) -> Verification:
    """Read every chunk of the store at ``path``: the cells done with their data whole (a done
    flag counts only with a regime (a missing regime chunk reads as -1, not computed), every
    figure's chunk readable, and a whole waveform and maps, ``_cells_written``). Zarr
    leaves out chunks that hold only the fill value, so a missing figure chunk is no damage by
    itself. A missing or unreadable ``done`` chunk is rebuilt from the data."""
    path = Path(path)
    group = _open(path)
    try:
        shape = tuple(group[d].shape[0] for d in group.attrs["dims"].split())
    except Exception as e:          # noqa: BLE001 (any metadata error of the coordinates)
        raise _metadata_error(path, "its coordinates are unreadable", e) from None
    flags = _read(group, FLAGS)
    valid, damaged = np.ones(shape, dtype=bool), []
    for name in RESULTS:
        data = _read(group, name)
        if data is None:
            damaged.append(name)
            valid[...] = False
        elif name == "regime":
            valid &= data >= 0
    for name in (WAVE[0], *(m for m in MAPS if m in group)):      # stores made before the maps have none
        data = _read(group, name)
        if data is not None:
            valid &= _cells_written(name, data)
            continue
        for index in zip(*np.nonzero(valid)):
            try:
                valid[index] = bool(_cells_written(name, group[name][index]))
            except Exception:       # noqa: BLE001 (as in _read)
                damaged.append(f"{name}[{','.join(map(str, index))}]")
                valid[index] = False
    if flags is None or group[FLAGS].nchunks_initialized == 0 and valid.any():
        damaged.append(FLAGS)
        flags = valid
    done = flags & valid
    return Verification(str(path), done, int(flags.sum()), damaged, bool(group.attrs.get(FINISHED)) and bool(done.all()))


def repair(path: str | Path) -> Verification:
    """Make the store at ``path`` say what it holds: damaged arrays rewritten empty, lost cells
    marked not done (the next run of the sweep recomputes them), ``finished`` cleared if a cell was
    lost. Call with the store's lock held (``session``) or on a store no sweep is writing."""
    path = Path(path)
    found = verify(path)
    if found.ok:
        return found
    group = _open(path, mode="r+")
    specs = _arrays(list(group.attrs["dims"].split()), found.done.shape)
    for name in found.damaged:
        base = name.split("[")[0]
        if "[" in name:             # one cell's waveform or map: rewritten as its fill value
            index = tuple(int(i) for i in name[len(base) + 1:-1].split(","))
            group[base][index] = group[base].fill_value
        elif _read(group, base) is None:
            group.create_array(base, overwrite=True, **specs[base])
            if base != FLAGS:       # no cell has all its figures now: none may count as computed
                group["regime"][...] = RESULTS["regime"][1]
    if FINISHED in group.attrs and not found.done.all():
        del group.attrs[FINISHED]
    group[FLAGS][...] = found.done
    return verify(path)


@contextmanager
def repairing(path: str | Path):
    """Hold the lock of the store at ``path`` (refused while a sweep writes it) for ``repair``."""
    path = Path(path)
    _open(path)
    with _lock(path):
        yield


def load(path: str | Path) -> xr.Dataset:
    """The sweep store at ``path`` as an in-memory xarray Dataset.

    Parameters
    ----------
    path : str or Path
        A store written by run_sweep.

    Returns
    -------
    xarray.Dataset
        Per cell: regime (flag_meanings name the codes), frequency_hz [Hz], flattening_cents,
        slips per period, transient_periods, the waveform extract and ``done``; the fitted
        Schelleng lines in attrs.

    Raises
    ------
    StoreError
        A damaged store (``verify``), saying how to repair it.

    Examples
    --------
    >>> ds = load("small.zarr")
    >>> bool(ds["done"].all())
    True
    """
    found = verify(path)
    if not found.ok:
        raise StoreError(found.summary() + "; " + REPAIR_HINT.format(path=path))
    import xarray as xr

    return xr.open_dataset(path, engine="zarr", consolidated=False, chunks=None).load()


def finish(group: zarr.Group, path: str | Path, sweep: Sweep) -> None:
    """The finishing steps of a store whose every cell is done, unless they ran already: the
    fitted Schelleng lines of a force x beta sweep (schelleng.fit_lines) and ``finished``."""
    from datetime import datetime, timezone

    from .schelleng import fit_lines

    if group.attrs.get(FINISHED):
        return
    if set(sweep.dims) == {"force", "beta"}:
        group.attrs.update(fit_lines(_diagram(group)))
    group.attrs[FINISHED] = datetime.now(timezone.utc).isoformat(timespec="seconds")
    _consolidate(path)


def _diagram(group: zarr.Group):
    """The force x beta diagram (schelleng.Diagram) of a store whose every cell is done, read
    from the Zarr arrays: the values ``load`` would give, without importing xarray and pandas
    (about 0.6 s of a sweep's start-up)."""
    from .schelleng import Diagram

    order = [group.attrs["dims"].split().index(d) for d in ("force", "beta")]

    def grid(name):
        return np.transpose(group[name][...], order)

    return Diagram(grid("regime"), grid(FLAGS), grid("slips_per_period"), group["force"][...], group["beta"][...],
                   group["regime"].attrs["flag_meanings"].split())


def _consolidate(path: str | Path) -> None:
    """Consolidate the store's metadata (zarr's warning that Zarr 3 leaves consolidation out of
    its specification silenced: xarray reads it, and this module never relies on it)."""
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Consolidated metadata", category=UserWarning)
        zarr.consolidate_metadata(path)


def export_netcdf(path: str | Path, out: Path) -> Path:
    """Write the sweep store at ``path`` as one NetCDF-4 file ``out``, whole or not at all."""
    ds = load(path)
    for name in ds.variables:
        ds[name].encoding = {}
    with replacing(out) as temp:
        ds.to_netcdf(temp)
    return out


def export_csv(path: str | Path, out: Path) -> Path:
    """Write the per-cell figures of the sweep store at ``path`` as a CSV table ``out``, one row
    per cell: the axes' values, then every per-cell variable (the stored waveforms and maps, rows
    of samples per cell, are left to the NetCDF export) with the regime's name beside its code,
    whole or not at all."""
    from ..atomic import write_text

    ds = load(path)
    per_cell = [name for name, var in ds.data_vars.items() if set(var.dims) <= set(ds["done"].dims)]
    table = ds[per_cell].to_dataframe()
    names = ds["regime"].attrs["flag_meanings"].split()
    table.insert(0, "regime_name", [names[g] if 0 <= g < len(names) else "not done" for g in table["regime"]])
    write_text(out, table.to_csv())
    return out
