"""A sweep's zarr store that proves what it holds.

Each metric has a checksum variable beside it (``crc32_<metric>``, the CRC-32 of each
case's stored bytes), written with the data and before the ``done`` flag. Reading back,
a case counts as done only where its flag is set, every metric's chunk decodes, and
every value matches its checksum: a chunk cut short by a full disk or a killed copy,
or one that decodes to other numbers, is found and named, never read as data.
"""

from __future__ import annotations

import itertools
import json
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError

__all__ = ["StoreRead", "checksums", "create", "read", "write_region"]

PREFIX = "crc32_"


def checksums(values: NDArray[Any]) -> NDArray[np.uint32]:
    """The CRC-32 of each element's bytes, in the array's shape.

    Parameters
    ----------
    values : numpy.ndarray
        A metric's values (any fixed-size dtype).
    """
    flat = np.ascontiguousarray(values).reshape(-1)
    raw = flat.view(np.uint8).reshape(flat.size, flat.dtype.itemsize)
    out = np.fromiter((zlib.crc32(row.tobytes()) for row in raw), np.uint32, flat.size)
    return out.reshape(np.shape(values))


def _with_checksums(ds: Any, metrics: tuple[str, ...]) -> Any:
    out = ds[list(metrics)].copy()
    for m in metrics:
        out[PREFIX + m] = (ds[m].dims, checksums(ds[m].values), {"checks": m})
    return out


def create(path: Path, ds: Any, chunks: dict[str, int], metrics: tuple[str, ...]) -> None:
    """Begin the store of ``ds``'s layout: every case not done, checksums of the fill."""
    full = _with_checksums(ds, metrics)
    full["done"] = ds["done"]
    full.attrs.update(ds.attrs)
    enc = {v: {"chunks": tuple(chunks[d] for d in full[v].dims)} for v in full.data_vars}
    full.to_zarr(path, mode="w", encoding=enc, compute=True, zarr_format=2)


def write_region(path: Path, ds: Any, sel: dict[str, slice], metrics: tuple[str, ...]) -> None:
    """Write one finished block: the data and their checksums first, then its flags."""
    part = _with_checksums(ds.isel(sel), metrics).drop_vars(list(ds.coords))
    part.to_zarr(path, region=sel, zarr_format=2)
    flag = ds[["done"]].isel(sel).drop_vars(list(ds.coords))
    flag.to_zarr(path, region=sel, zarr_format=2)


@dataclass
class StoreRead:
    """A store as read back: the dataset (checksums dropped) and what did not read back.

    Attributes
    ----------
    dataset : xarray.Dataset
        Metrics and ``done``; a case that did not read back is NaN (False for a flag)
        and not done.
    damaged : dict
        Variable name -> number of cases marked done whose values did not read back
        (an unreadable chunk or a checksum that does not match).
    checked : bool
        Whether the store holds checksums (one written before them is checked for
        decoding only).
    """

    dataset: Any
    damaged: dict[str, int] = field(default_factory=dict)
    checked: bool = True

    def refuse_if_damaged(self, path: Path) -> None:
        """Raise :class:`InputError` naming the first damaged variable, if any."""
        if not self.damaged:
            return
        name, n = next(iter(self.damaged.items()))
        also = [k for k in self.damaged if k != name]
        more = f" (and {', '.join(also)})" if also else ""
        raise InputError(
            f"{path}: {name}{more} does not read back in {n} case(s) marked done (a chunk is "
            "cut short or damaged); resume the sweep (`resume`) to compute them."
        )


def _read_chunks(path: Path, name: str) -> tuple[NDArray[Any], NDArray[np.bool_]]:
    """One variable's values chunk by chunk, and where a chunk would not decode."""
    import zarr

    arr = zarr.open_array(str(path / name), mode="r", zarr_format=2)
    fill = np.nan if arr.dtype.kind == "f" else 0
    values = np.full(arr.shape, fill, dtype=arr.dtype)
    bad = np.zeros(arr.shape, dtype=bool)
    grid = [range(-(-n // c)) for n, c in zip(arr.shape, arr.chunks, strict=True)]
    for idx in itertools.product(*grid):
        block = tuple(
            slice(i * c, min((i + 1) * c, n))
            for i, c, n in zip(idx, arr.chunks, arr.shape, strict=True)
        )
        try:
            values[block] = arr[block]
        except Exception:  # any decoding failure is a damaged chunk
            bad[block] = True
    return values, bad


def _in_spec_order(metrics: list[str], attrs: dict[str, Any]) -> list[str]:
    """The metrics in the order the spec named them (zarr lists its arrays sorted)."""
    try:
        named = list(json.loads(attrs["spec_values"])["metrics"])
    except (KeyError, TypeError, ValueError):
        named = []
    rank = {m: i for i, m in enumerate(named)}
    return sorted(metrics, key=lambda m: (rank.get(m, len(rank)), m))


def read(path: Path) -> StoreRead:
    """Read a sweep's zarr store, checking every chunk and checksum.

    Parameters
    ----------
    path : pathlib.Path
        The ``.zarr`` folder.

    Raises
    ------
    InputError
        Where it is not a sweep's store (a file, unreadable metadata, no ``done`` flag).
    """
    import xarray as xr

    if not path.is_dir():
        raise InputError(f"{path}: not a sweep store (a .zarr store is a folder).")
    try:
        lazy = xr.open_zarr(path)
        coords = {k: v.load() for k, v in lazy.coords.items()}
    except Exception as exc:  # metadata or coordinates that do not read
        raise InputError(f"{path}: not a sweep store ({type(exc).__name__}: {exc}).") from None
    if "done" not in lazy.data_vars:
        raise InputError(f"{path}: not a sweep result (no `done` flag).")
    names = [str(v) for v in lazy.data_vars]
    sums = {str(lazy[v].attrs.get("checks")): v for v in names if v.startswith(PREFIX)}
    metrics = _in_spec_order(
        [v for v in names if v != "done" and not v.startswith(PREFIX)], lazy.attrs
    )
    data: dict[str, Any] = {}  # the metrics in the spec's order, as the run returned them
    raw: dict[str, NDArray[Any]] = {}
    bad: dict[str, NDArray[np.bool_]] = {}
    for v in ["done", *metrics, *sums.values()]:
        raw[v], bad[v] = _read_chunks(path, v)
    for v in [*metrics, "done"]:
        data[v] = xr.Variable(lazy[v].dims, raw[v], dict(lazy[v].attrs))
    done = raw["done"]
    damaged: dict[str, int] = {}
    if bad["done"].any():
        damaged["done"] = int(bad["done"].sum())
    lost = bad["done"].copy()
    for m in metrics:
        wrong = bad[m].copy()
        if m in sums:  # a store from before the checksums is checked for decoding only
            wrong |= bad[sums[m]] | (checksums(raw[m]) != raw[sums[m]])
        if (wrong & done).any():
            damaged[m] = int((wrong & done).sum())
        lost |= wrong
    for m in metrics:
        v = data[m].values
        v[lost] = np.nan if v.dtype.kind == "f" else 0
    done[lost] = False
    ds = xr.Dataset(data, coords=coords, attrs=dict(lazy.attrs))
    lazy.close()
    return StoreRead(ds, damaged, checked=set(sums) >= set(metrics))
