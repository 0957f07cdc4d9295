"""The Zarr store of a sweep: layout, creation, the resume check, and chunk-wise writes.

Layout (Zarr format 3, consolidated metadata, opens with ``xarray.open_zarr(path)``):

* one dimension per grid axis, in the order given, named after the key with ``.`` replaced by
  ``_`` (``operation_speed``), with a coordinate of the SI values (``units`` attribute);
* one float64 data variable per field of the sweep's analysis (the
  :data:`~ballbalancer.analysis.MAP_FIELDS` of the equilibria, or the basins'
  :data:`~ballbalancer.transient.BASIN_FIELDS`), of the grid's shape, NaN until computed,
  with ``units`` and ``description`` attributes;
* ``done`` (uint8, same dims): 1 where the point's values are written, 0 where not yet;
* ``checksum`` (uint64, dim ``chunk``): for each chunk, the BLAKE2b-64 digest of its
  values as written, 0 until then;
* attributes: the base case flattened as ``"section.key" -> SI value`` (the base values of the
  swept keys are not used), ``grid`` (the specs), ``grid_keys``, ``torsional_damping_frame``,
  ``ballbalancer_version``, ``chunk_shape``, ``analysis`` (its name), ``fields`` and
  ``analysis_settings`` (e.g. the basins' sample count and seed, which a resume must match).

Chunks. A *chunk* is the unit of work and of storage at once: a block of the grid made of
whole trailing axes and a run of the next one, at most ``chunk_points`` points (see
:func:`chunk_shape`), so it is a contiguous run of the grid in C (row-major) order. Every
grid variable, ``done`` included, uses that chunk shape, so writing a chunk touches only
that chunk's own files and never rewrites a neighbour's (``checksum``, one entry per chunk,
is rewritten whole with each, atomically).

Crash safety. A chunk is written only once all its points are computed: first the data
variables, then its checksum, then its ``done`` block. Zarr's local store writes each file
to a temporary name and renames it into place, so each file is either old or complete; a
process killed at any moment therefore leaves every chunk either marked done with all its
data, or not marked done (at worst with some data of an unfinished write, which a resume
overwrites). No fsync is done: a power loss, unlike a killed process, may lose recently
written chunks.

Damage. A resume reads every chunk marked done and compares its digest with the stored
checksum; a chunk that cannot be read (a garbled file), reads as the fill value (a deleted
file) or differs is marked not done and computed again.

One writer. A writer holds an exclusive lock on ``writer.lock`` in the store (``filelock``:
an OS lock, released when the process ends, even when killed); a second writer is refused
with a message instead of doing the same work or tripping over the first.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from os import PathLike
from pathlib import Path
from typing import Any

import dask.array
import numpy as np
import xarray as xr
import zarr
import zarr.errors
from filelock import FileLock, Timeout

from .. import __version__
from ..analysis import MAP_FIELDS, MapField
from ..case import Case, flatten
from ._grid import GridAxis

__all__ = [
    "DEFAULT_CHUNK_POINTS",
    "SweepStore",
    "chunk_shape",
    "sweep_dataset",
]

#: Default number of grid points per chunk (~0.3–1 s of work at 1–5 ms a point: large enough
#: that scheduling and the 13 small writes per chunk are negligible, small enough that a kill
#: loses little and the progress bar moves).
DEFAULT_CHUNK_POINTS = 256
#: Version of this layout, stored as the ``ballbalancer_sweep`` attribute.
FORMAT_VERSION = 2
#: The chunk length of the ``checksum`` variable.
_CHECKSUM_CHUNK = 4096


def chunk_shape(shape: Sequence[int], chunk_points: int) -> tuple[int, ...]:
    """The chunk shape: whole trailing axes, then a run of the next, at most ``chunk_points``.

    Examples
    --------
    >>> chunk_shape((100, 100), 256), chunk_shape((6, 4), 5), chunk_shape((10000,), 256)
    ((2, 100), (1, 4), (256,))
    """
    check_chunk_points(chunk_points)
    chunks = [1] * len(shape)
    room = chunk_points
    for axis in reversed(range(len(shape))):
        if room >= shape[axis]:
            chunks[axis] = shape[axis]
            room //= shape[axis]
        else:
            chunks[axis] = max(1, room)
            break
    return tuple(chunks)


def check_chunk_points(chunk_points: object) -> None:
    """Raise ValueError unless ``chunk_points`` is a whole number >= 1."""
    if isinstance(chunk_points, bool) or not isinstance(chunk_points, int) or chunk_points < 1:
        raise ValueError(f"chunk_points = {chunk_points!r}: must be a whole number >= 1")


def chunk_blocks(shape: Sequence[int], chunks: Sequence[int]) -> list[tuple[slice, ...]]:
    """The index block of every chunk, in C order of the chunk grid."""
    ranges = [
        [slice(start, min(start + size, n)) for start in range(0, n, size)]
        for n, size in zip(shape, chunks, strict=True)
    ]
    return list(itertools.product(*ranges))


def block_points(block: tuple[slice, ...]) -> int:
    """Number of grid points in a block."""
    return math.prod(s.stop - s.start for s in block)


def sweep_dataset(path: str | PathLike[str]) -> xr.Dataset:
    """Open a sweep store as an :class:`xarray.Dataset` (lazily, with dask).

    Same as ``xarray.open_zarr(path)``. Points not yet computed have ``done == 0`` and NaN
    in every data variable.
    """
    return xr.open_zarr(path)


class SweepStore:
    """An open sweep store: its chunks, which are done, and chunk-wise writes.

    Use :meth:`create` for a new store and :meth:`open` for an existing one.
    """

    def __init__(self, path: Path, group: zarr.Group) -> None:
        self.path = path
        self._group = group
        attrs = group.attrs
        stored = attrs.get("ballbalancer_sweep")
        if stored != FORMAT_VERSION:
            what = (
                f"was written in sweep format {stored} by an older ballbalancer (this one "
                f"writes format {FORMAT_VERSION}, with chunk checksums)"
                if isinstance(stored, int)
                else f"is not a ballbalancer sweep store (format {FORMAT_VERSION})"
            )
            raise ValueError(f"{path} {what}; give another --out")
        self.keys: tuple[str, ...] = tuple(attrs["grid_keys"])  # type: ignore[arg-type]
        self.fields: tuple[str, ...] = tuple(attrs.get("fields", []))  # type: ignore[arg-type]
        done = self._array("done")
        self.shape: tuple[int, ...] = tuple(done.shape)
        self.chunks: tuple[int, ...] = tuple(done.chunks)
        self.blocks = chunk_blocks(self.shape, self.chunks)

    @classmethod
    def create(
        cls,
        path: Path,
        case: Case,
        axes: Sequence[GridAxis],
        chunk_points: int,
        fields: Sequence[MapField] = MAP_FIELDS,
        analysis: str = "equilibria",
        settings: dict[str, Any] | None = None,
    ) -> SweepStore:
        """Write the metadata, coordinates and empty variables of a new store for the
        ``fields`` of ``analysis`` run with ``settings``."""
        shape = tuple(len(axis) for axis in axes)
        chunks = chunk_shape(shape, chunk_points)
        dims = [axis.dim for axis in axes]
        coords = {
            axis.dim: xr.Variable(
                axis.dim, np.asarray(axis.values), {"units": axis.units, "long_name": axis.key}
            )
            for axis in axes
        }
        # Lazy (dask) arrays with compute=False: xarray writes the metadata and coordinates
        # only, no data chunk; unwritten chunks read as the fill value (NaN, or 0 for done).
        data = {
            f.name: xr.Variable(
                dims,
                dask.array.full(shape, np.nan, dtype=np.float64, chunks=chunks),
                {"units": f.units, "description": f.description, "long_name": f.name},
            )
            for f in fields
        }
        n_blocks = len(chunk_blocks(shape, chunks))
        data["checksum"] = xr.Variable(
            ("chunk",),
            dask.array.zeros(n_blocks, dtype=np.uint64, chunks=min(n_blocks, _CHECKSUM_CHUNK)),
            {"description": "BLAKE2b-64 digest of each chunk's values as written (0: none)"},
        )
        data["done"] = xr.Variable(
            dims,
            dask.array.zeros(shape, dtype=np.uint8, chunks=chunks),
            {
                "description": "1 where the point is computed and written, 0 where not yet",
                "flag_values": [0, 1],
                "flag_meanings": "pending done",
            },
        )
        attrs: dict[str, Any] = {
            "title": "ballbalancer parameter sweep",
            "ballbalancer_sweep": FORMAT_VERSION,
            "ballbalancer_version": __version__,
            "grid": [axis.description for axis in axes],
            "grid_keys": [axis.key for axis in axes],
            "analysis": analysis,
            "analysis_settings": dict(settings or {}),
            "fields": [f.name for f in fields],
            "chunk_points": chunk_points,
            "chunk_shape": list(chunks),
            "torsional_damping_frame": case.layout.torsional_damping_frame,
            "note": "the base values of the grid_keys below are replaced by the coordinates",
            **flatten(case),
        }
        dataset = xr.Dataset(data, coords=coords, attrs=attrs)
        with warnings.catch_warnings():
            # Zarr 3 warns that consolidated metadata is not yet in the v3 spec; xarray reads
            # it, and without it xarray.open_zarr(path) warns on every open instead.
            warnings.simplefilter("ignore", zarr.errors.ZarrUserWarning)
            try:
                dataset.to_zarr(path, mode="w-", compute=False, zarr_format=3, consolidated=True)
            except (
                FileExistsError,
                zarr.errors.ContainsGroupError,
                zarr.errors.ContainsArrayError,
            ):
                raise FileExistsError(
                    f"{path} was created meanwhile (by another process?); give another --out"
                ) from None
        return cls.open(path)

    @classmethod
    def open(cls, path: Path) -> SweepStore:
        """Open an existing store for reading done flags and writing chunks."""
        try:
            group = zarr.open_group(path, mode="r+", zarr_format=3)
        except (FileNotFoundError, zarr.errors.GroupNotFoundError, ValueError) as exc:
            raise ValueError(
                f"{path} exists but is not a readable sweep store ({exc}); give another --out"
            ) from None
        return cls(path, group)

    # --- resume ---------------------------------------------------------------------

    def check_matches(
        self,
        case: Case,
        axes: Sequence[GridAxis],
        chunk_points: int | None,
        fields: Sequence[MapField] = MAP_FIELDS,
        analysis: str = "equilibria",
        settings: dict[str, Any] | None = None,
    ) -> None:
        """Raise ValueError unless the store was made for this case, grid, chunking and
        analysis (with the same settings)."""
        attrs = self._group.attrs
        hint = "use the same case, --set and --grid options as before, or a new --out"
        stored_version = attrs.get("ballbalancer_version")
        if stored_version != __version__:
            raise ValueError(
                f"{self.path} was written by ballbalancer {stored_version}, this is "
                f"{__version__}; results could differ, so start a new --out"
            )
        stored_analysis = attrs.get("analysis", "equilibria")
        if stored_analysis != analysis:
            raise ValueError(
                f"{self.path} holds a {stored_analysis} sweep, not {analysis}; give another --out"
            )
        names = [f.name for f in fields]
        if list(self.fields) != names or any(name not in self._group for name in names):
            raise ValueError(f"{self.path} lacks some result fields; start a new --out")
        stored_settings = dict(attrs.get("analysis_settings", {}))  # type: ignore[arg-type]
        if stored_settings != dict(settings or {}):
            raise ValueError(
                f"{self.path} was made with other {analysis} settings: {stored_settings} in "
                f"the store, {dict(settings or {})} now; {hint}"
            )
        keys = tuple(axis.key for axis in axes)
        if keys != self.keys:
            raise ValueError(
                f"{self.path} sweeps {', '.join(self.keys)}, the command sweeps "
                f"{', '.join(keys)}; {hint}"
            )
        for axis in axes:
            grid = np.asarray(self._array(axis.dim)[:])
            if grid.shape != axis.values.shape or not np.array_equal(grid, axis.values):
                raise ValueError(
                    f"{self.path} was made for another grid of {axis.key}: "
                    f"{_describe_values(grid, axis.units)} in the store, "
                    f"{_describe_values(axis.values, axis.units)} now ({axis.description!r}); "
                    f"{hint}"
                )
        current = flatten(case)
        for key, value in current.items():
            if key in keys:
                continue  # swept: the base value is not used
            stored = attrs.get(key)
            if stored != value:
                raise ValueError(
                    f"{self.path} was made for another case: {key} = {stored!r} in the store, "
                    f"{value!r} now (SI); {hint}"
                )
        if chunk_points is not None:
            wanted = chunk_shape(self.shape, chunk_points)
            if wanted != self.chunks:
                raise ValueError(
                    f"{self.path} has chunks of {math.prod(self.chunks)} points "
                    f"(shape {self.chunks}); --chunk-points {chunk_points} would give "
                    f"{wanted}; leave out --chunk-points when resuming"
                )

    def _array(self, name: str) -> zarr.Array:
        array = self._group[name]
        if not isinstance(array, zarr.Array):
            raise ValueError(f"{self.path}: {name} is not an array; give another --out")
        return array

    def done_blocks(self) -> list[bool]:
        """For each block of :attr:`blocks`, whether it is completely done."""
        done = np.asarray(self._array("done")[:])
        return [bool(np.all(done[block] == 1)) for block in self.blocks]

    def remove_partial_files(self) -> int:
        """Delete temporary files of writes cut off by a crash; return how many.

        Only safe while no other process writes the store (one writer per store).
        """
        removed = 0
        for partial in self.path.rglob("*.partial"):
            partial.unlink(missing_ok=True)
            removed += 1
        return removed

    # --- writing --------------------------------------------------------------------

    @contextmanager
    def writer_lock(self) -> Iterator[None]:
        """Hold the store's writer lock; ValueError if another process holds it."""
        lock = FileLock(self.path / "writer.lock", timeout=0)
        try:
            lock.acquire()
        except Timeout:
            raise ValueError(
                f"{self.path} is being written by another process (it holds "
                f"{self.path / 'writer.lock'}); wait for it to finish, or give another --out"
            ) from None
        try:
            yield
        finally:
            lock.release()

    def verify_done(self) -> int:
        """Mark not done every done chunk that cannot be read or whose values differ from
        their checksum; return how many."""
        done = self.done_blocks()
        stored = np.asarray(self._array("checksum")[:])
        damaged = 0
        for index, block in enumerate(self.blocks):
            if not done[index]:
                continue
            try:
                values = np.stack([np.asarray(self._array(n)[block]) for n in self.fields], -1)
                intact = _digest(values) == int(stored[index])
            except Exception:  # noqa: BLE001 - any failure to read or decode a chunk
                intact = False
            if not intact:
                shape = tuple(s.stop - s.start for s in block)
                self._array("done")[block] = np.zeros(shape, dtype=np.uint8)
                damaged += 1
        return damaged

    def write_block(self, index: int, values: np.ndarray) -> None:
        """Write the results of chunk ``index``, then mark it done (in this order).

        Parameters
        ----------
        index : int
            Index into :attr:`blocks`.
        values : ndarray
            ``(points of the block, len(fields))`` float64, the points in C order.
        """
        block = self.blocks[index]
        block_shape = tuple(s.stop - s.start for s in block)
        values = np.asarray(values, dtype=np.float64).reshape(*block_shape, len(self.fields))
        for k, name in enumerate(self.fields):
            self._array(name)[block] = values[..., k]
        self._array("checksum")[index] = np.uint64(_digest(values))
        # Only now, with every data file of the block in place, the block counts as done.
        self._array("done")[block] = np.ones(block_shape, dtype=np.uint8)

    def block_values(self, index: int, axes: Sequence[GridAxis]) -> tuple[np.ndarray, ...]:
        """The coordinate values of chunk ``index`` along each axis."""
        return tuple(axis.values[s] for axis, s in zip(axes, self.blocks[index], strict=True))

    def iter_pending(self) -> Iterator[int]:
        """Indices of the chunks not done yet, in C order."""
        for index, done in enumerate(self.done_blocks()):
            if not done:
                yield index


def _digest(values: np.ndarray) -> int:
    """The BLAKE2b-64 digest of a chunk's values, (block shape…, fields) float64 in C order;
    never 0 (the checksum's fill value)."""
    data = np.ascontiguousarray(values, dtype=np.float64).tobytes()
    return int.from_bytes(hashlib.blake2b(data, digest_size=8).digest(), "little") or 1


def _describe_values(values: np.ndarray, units: str) -> str:
    values = np.asarray(values).tolist()
    if len(values) == 1:
        return f"1 value {values[0]!r} {units}"
    return f"{len(values)} values {values[0]!r}..{values[-1]!r} {units}"
