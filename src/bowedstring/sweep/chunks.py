"""Whole chunks of a sweep store's arrays written as files, the bytes Zarr itself would write.

A store's writer puts each cell's waveform and maps in a chunk of its own and rewrites the
one-chunk figure arrays whole (store.Writer). Through Zarr each such chunk costs about 0.6-0.8 ms
of CPU, most of it Python in Zarr's codec pipeline and asyncio event loop; the same bytes
written here cost about 0.1 ms (benchmarks/RESULTS.md, "Session 10: start-up and outside the
kernel"). What is written follows the Zarr v3 specification, for the arrays store.py makes in a
local store: the default chunk key encoding (``c/i/j/...`` under the array's folder, separator
``/``), the ``bytes`` codec (C order, little-endian) followed by ``zstd`` (numcodecs.Zstd with the
array's level and checksum flag). A chunk equal to the fill value everywhere is not written and
a file already there is removed, as Zarr does by default (``write_empty_chunks`` false). Each
file is written beside its final name and renamed into place, so a chunk is old or new, never
torn (docs/reliability.md). ``ChunkFiles.of`` returns None for an array in any other layout;
the writer then goes through Zarr. tests/test_sweep.py compares the files with Zarr's, byte
for byte.
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path

import numpy as np
import zarr
from numcodecs import Zstd
from zarr.codecs import BytesCodec, ZstdCodec
from zarr.core.chunk_key_encodings import DefaultChunkKeyEncoding
from zarr.storage import LocalStore


class ChunkFiles:
    """The chunk files of one array (``of``): ``write(chunk, data)`` stores one whole chunk."""

    def __init__(self, folder: Path, dtype: np.dtype, shape: tuple, fill, zstd: Zstd):
        self.folder, self.dtype, self.shape, self.fill, self.zstd = folder, dtype, shape, fill, zstd

    @classmethod
    def of(cls, array: zarr.Array) -> ChunkFiles | None:
        """The chunk files of ``array``, or None if it is not in the layout of the module docstring."""
        meta = array.metadata
        codecs = getattr(meta, "codecs", ())
        if not (isinstance(array.store, LocalStore) and meta.zarr_format == 3
                and meta.chunk_key_encoding == DefaultChunkKeyEncoding(separator="/") and len(codecs) == 2
                and isinstance(codecs[0], BytesCodec) and getattr(codecs[0].endian, "value", None) in (None, "little")
                and isinstance(codecs[1], ZstdCodec)):
            return None
        folder = Path(array.store.root) / array.path
        return cls(folder, array.dtype.newbyteorder("<"), tuple(array.chunks), array.fill_value,
                   Zstd(level=codecs[1].level, checksum=codecs[1].checksum))

    def _empty(self, data: np.ndarray) -> bool:
        """Zarr's test for a chunk it leaves out: equal to the fill value everywhere (NaN equal
        to NaN; a zero fill compared bit for bit, so that -0.0 is kept)."""
        fill = np.broadcast_to(np.asarray(self.fill, data.dtype), data.shape)
        if data.dtype.kind == "f" and self.fill == 0.0:
            return bool(np.array_equal(data.view(f"V{data.itemsize}"), fill.view(f"V{data.itemsize}")))
        return bool(np.array_equal(data, fill, equal_nan=data.dtype.kind in "fc"))

    def write(self, chunk: tuple, data: np.ndarray) -> None:
        """Store ``data`` (the chunk's shape; cast to the array's type) as chunk ``chunk`` (its
        index in the chunk grid)."""
        data = np.ascontiguousarray(data, dtype=self.dtype)
        if data.shape != self.shape:
            raise ValueError(f"chunk {chunk} of {self.folder}: shape {data.shape}, not {self.shape}")
        path = os.path.join(self.folder, "c", *map(str, chunk))
        if self._empty(data):
            try:
                os.unlink(path)
            except FileNotFoundError:
                pass
            return
        encoded = self.zstd.encode(data)
        temp = f"{path}.{uuid.uuid4().hex}.partial"
        try:
            file = open(temp, "wb")
        except FileNotFoundError:               # the chunk's first file in its folder
            os.makedirs(os.path.dirname(path), exist_ok=True)
            file = open(temp, "wb")
        try:
            with file:
                file.write(encoded)
            os.replace(temp, path)
        except BaseException:
            try:
                os.unlink(temp)
            except FileNotFoundError:
                pass
            raise
