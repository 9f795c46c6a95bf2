"""Run a sweep on one engine: serial, local processes, or Dask distributed.

The cases are cut into batches that are blocks of the result grid (one zarr chunk each);
every engine runs the same batches with the same code and the results are written by
index, so the engines give bitwise the same dataset. With a zarr store each finished
batch is written as it arrives, with a ``done`` flag: ``resume=True`` skips what a
crashed or interrupted run already wrote.
"""

from __future__ import annotations

import itertools
import math
import os
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import __version__
from ..errors import InputError
from ..parallel import keep_dynamic_heap, progress_bar, start_method
from ..results import RENAMED_KEYS
from ..units import SI_UNITS
from . import store
from .cases import evaluate
from .result import SweepResult
from .spec import SweepSpec, _kind_of

__all__ = ["ENGINES", "Batch", "batches", "run"]

ENGINES = ("serial", "processes", "dask")
SPAWN_HINT = (
    "a worker process died while starting or running. The workers are spawned, so a "
    "script that calls magclamp.sweep.run with engine 'processes' or 'dask' must guard its "
    "entry point: if __name__ == '__main__': main()"
)
BOOL_METRICS = ("lost_coupling",)


@dataclass(frozen=True)
class Batch:
    """A block of the result grid: its region (dimension -> slice) and flat case indices."""

    number: int
    region: dict[str, slice]
    indices: NDArray[np.int64]


def batches(spec: SweepSpec) -> list[Batch]:
    """Cut the grid into blocks of about ``spec.batch`` cases, each one zarr chunk.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    """
    shape, dims = spec.shape, spec.dims
    if not shape:
        return [Batch(0, {}, np.array([0], dtype=np.int64))]
    k = 0
    while k < len(shape) - 1 and math.prod(shape[k + 1 :]) > spec.batch:
        k += 1
    rows = max(1, spec.batch // max(1, math.prod(shape[k + 1 :])))
    out: list[Batch] = []
    for lead in itertools.product(*(range(n) for n in shape[:k])):
        for a in range(0, shape[k], rows):
            b = min(a + rows, shape[k])
            region = {dims[i]: slice(j, j + 1) for i, j in enumerate(lead)}
            region[dims[k]] = slice(a, b)
            for d in dims[k + 1 :]:
                region[d] = slice(None)
            grids = np.meshgrid(
                *[np.arange(n)[region[d]] for d, n in zip(dims, shape, strict=True)],
                indexing="ij",
            )
            flat = np.ravel_multi_index([g.ravel() for g in grids], shape)
            out.append(Batch(len(out), region, flat.astype(np.int64)))
    return out


def _chunks(spec: SweepSpec) -> dict[str, int]:
    b = batches(spec)[0]
    return {
        d: (s.stop - s.start if s.stop is not None else n)
        for (d, s), n in zip(b.region.items(), spec.shape, strict=True)
    }


def _unit(key: str) -> str:
    return SI_UNITS[_kind_of(key)]


def empty_dataset(spec: SweepSpec) -> Any:
    """The result grid, every metric NaN (False for flags), ``done`` all False."""
    import xarray as xr

    coords: dict[str, Any] = {}
    for k, axis in spec.axes.items():
        coords[k] = xr.Variable((k,), axis, {"units": _unit(k)})
    if spec.samples:
        n = spec.shape[-1]
        coords["sample"] = np.arange(n)
        for k, vals in spec.samples.items():
            coords[k] = xr.Variable(("sample",), vals, {"units": _unit(k)})
    shape = spec.shape
    data = {}
    for m in spec.metrics:
        if m in BOOL_METRICS:
            data[m] = (spec.dims, np.zeros(shape, dtype=bool))
        else:
            data[m] = (spec.dims, np.full(shape, np.nan))
    data["done"] = (spec.dims, np.zeros(shape, dtype=bool))
    ds = xr.Dataset(data, coords=coords)
    for m in spec.metrics:
        if RENAMED_KEYS.get(m, m) in ("max_error", "rms_error", "final_error", "residual_offset"):
            ds[m].attrs["units"] = "m"
        elif m == "max_rotation":
            ds[m].attrs["units"] = "rad"
        elif m == "max_feed":
            ds[m].attrs["units"] = "m/s"
    ds.attrs.update(
        {
            "spec": spec.text,
            "spec_values": spec.as_json(),
            "magclamp_version": __version__,
            "kind": spec.kind,
        }
    )
    return ds


def _evaluate_task(spec: SweepSpec, indices: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
    """A worker's task: one numba thread, glibc's heap reused, the batch evaluated."""
    import numba

    keep_dynamic_heap()
    numba.set_num_threads(1)
    return evaluate(spec, indices)


#: A Dask task carries at most this many batches (the unit of output and of --resume).
MAX_GROUP = 16


def _groups(todo: list[Batch], workers: int) -> list[list[Batch]]:
    """Batches in Dask tasks: about four a worker, a task at most :data:`MAX_GROUP`.

    Each task costs the scheduler and the client CPU time on the cores the cases need
    (on two cores 2 000 cases ran 31 % over the ideal in 40 tasks, 16 % in 8); four a
    worker keep the last ones short enough to balance.
    """
    size = min(max(len(todo) // (4 * max(workers, 1)), 1), MAX_GROUP)
    return [todo[i : i + size] for i in range(0, len(todo), size)]


def _evaluate_group(
    spec: SweepSpec, groups: list[NDArray[np.int64]]
) -> list[dict[str, NDArray[Any]]]:
    """A worker's task: several batches, each evaluated as :func:`_evaluate_task` does."""
    return [_evaluate_task(spec, indices) for indices in groups]


def _init_worker() -> None:
    import numba

    numba.set_num_threads(1)


def _serial(spec: SweepSpec, todo: list[Batch], workers: int) -> Iterator[tuple[Batch, dict]]:
    # the cases' kernels are not parallel: no numba threads are started here (which keeps
    # a later fork of this process safe)
    for b in todo:
        yield b, evaluate(spec, b.indices)


def _processes(spec: SweepSpec, todo: list[Batch], workers: int) -> Iterator[tuple[Batch, dict]]:
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = mp.get_context(start_method())
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_init_worker
    ) as pool:
        futs = {pool.submit(evaluate, spec, b.indices): b for b in todo}
        try:
            for f in as_completed(futs):
                yield futs[f], f.result()
        except BaseException:
            for f in futs:
                f.cancel()
            raise


def _dask(
    spec: SweepSpec, todo: list[Batch], workers: int, scheduler: str | None
) -> Iterator[tuple[Batch, dict]]:
    from distributed import as_completed

    from ..parallel import dask_client

    with dask_client(workers, scheduler) as client:
        shared = client.scatter(spec, broadcast=True)
        groups = _groups(todo, workers)
        futs = {
            client.submit(_evaluate_group, shared, [b.indices for b in g], pure=False): g
            for g in groups
        }
        for f, res in as_completed(list(futs), with_results=True):
            yield from zip(futs[f], res, strict=True)


def run(
    spec: SweepSpec,
    *,
    engine: str = "processes",
    workers: int | None = None,
    scheduler: str | None = None,
    out: Path | str | None = None,
    resume: bool = False,
    progress: bool | None = None,
    on_batch: Callable[[int], None] | None = None,
) -> SweepResult:
    """Run a sweep: its metrics over the grid (one dimension per swept key).

    Parameters
    ----------
    spec : SweepSpec
        From :func:`magclamp.sweep.read_spec`.
    engine : {"serial", "processes", "dask"}
        One process; local processes (one numba thread each); Dask distributed, on a
        LocalCluster started here or on ``scheduler``.
    workers : int, optional
        Processes or Dask workers (default: the machine's cores).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:port``).
    out : Path, optional
        ``.zarr`` (written batch by batch, resumable) or ``.nc`` (netCDF, written at the
        end, atomically).
    resume : bool
        Continue a zarr store of the same spec, skipping the batches it holds.
    progress : bool, optional
        A progress bar on stderr; default when stderr is a terminal.
    on_batch : callable, optional
        Called with the count of finished batches after each (an interruption raised
        from it stops the run as Ctrl-C would).

    Returns
    -------
    SweepResult
        Its ``dataset`` holds the metrics over the grid, coordinates in SI, ``attrs``
        with the spec and the version (item and attribute look-ups reach it).

    Notes
    -----
    Local worker processes are forked while numba's threading layer has not started in
    this process (:func:`magclamp.parallel.start_method`), else spawned, as Dask's
    always are: a script running the ``processes`` or ``dask`` engine should guard its
    entry point with
    ``if __name__ == "__main__":``.
    """
    if engine not in ENGINES:
        raise InputError(f"`engine` must be one of {', '.join(ENGINES)}; got {engine!r}.")
    if scheduler is not None and engine != "dask":
        raise InputError("a scheduler address goes with engine 'dask'.")
    nw = (os.cpu_count() or 1) if workers is None else int(workers)
    if nw < 1:
        raise InputError(f"`workers` must be >= 1; got {workers!r}.")
    path = _checked_output(out, resume)
    zarr_out = path is not None and path.suffix == ".zarr"
    all_batches = batches(spec)
    ds = empty_dataset(spec)
    if zarr_out:
        assert path is not None
        ds = _open_store(spec, path, resume, ds)
    done = ds["done"].values
    todo = [b for b in all_batches if not done.ravel()[b.indices].all()]
    if todo:
        evaluate(spec, todo[0].indices[:1])  # compile (and cache) before workers start
    show = sys.stderr.isatty() if progress is None else progress
    bar = progress_bar(
        total=len(all_batches),
        initial=len(all_batches) - len(todo),
        disable=not show,
        file=sys.stderr,
        unit="batch",
        desc="sweep",
    )
    if engine == "serial":
        stream = _serial(spec, todo, nw)
    elif engine == "processes":
        stream = _processes(spec, todo, nw)
    else:
        stream = _dask(spec, todo, nw, scheduler)
    count = 0
    try:
        for b, res in stream:
            sel = {d: s for d, s in b.region.items()}
            block = tuple(sel[d] for d in spec.dims)
            for m, vals in res.items():
                ds[m].values[block] = vals.reshape(ds[m].values[block].shape)
            ds["done"].values[block] = True
            if zarr_out:
                assert path is not None
                store.write_region(path, ds, sel, spec.metrics)
            count += 1
            bar.update(1)
            if on_batch is not None:
                on_batch(count)
    finally:
        bar.close()
        if hasattr(stream, "close"):
            stream.close()
    if path is not None and path.suffix == ".nc":
        _write_netcdf(ds, path)
    return SweepResult(ds)


def _checked_output(out: Path | str | None, resume: bool) -> Path | None:
    """The result's path, refused up front where it cannot be written."""
    path = Path(out) if out is not None else None
    if path is not None and path.suffix not in (".zarr", ".nc"):
        raise InputError(f"{path}: the result must be .zarr or .nc.")
    if resume and (path is None or path.suffix != ".zarr"):
        raise InputError("resuming needs a .zarr result.")
    if path is not None:
        folder = path.parent if str(path.parent) else Path(".")
        if not folder.is_dir():
            raise InputError(f"{path}: folder {folder} does not exist.")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise InputError(f"{path}: folder {folder} is not writable.")
        if path.suffix == ".nc" and path.is_dir():
            raise InputError(f"{path}: is a folder; name a .nc file.")
        if path.suffix == ".nc" and path.exists() and not os.access(path, os.W_OK):
            raise InputError(f"{path}: is read-only.")
    return path


def _open_store(spec: SweepSpec, path: Path, resume: bool, ds: Any) -> Any:
    """A new zarr store of ``ds``'s layout, or the one to resume (its cases to redo unset)."""
    if not path.exists():
        store.create(path, ds, _chunks(spec), spec.metrics)
        return ds
    if not resume:
        raise InputError(f"{path}: exists; resume it (`resume`) or choose another name.")
    # a case is done only where its flag is set and its metrics read back as written: a
    # chunk cut short, lost or damaged reads as not done, and that case is run again
    back = store.read(path)
    if back.dataset.attrs.get("spec_values") != spec.as_json():
        raise InputError(f"{path}: holds the results of another spec; cannot resume.")
    if not back.checked:
        raise InputError(
            f"{path}: written before sweeps kept checksums; it cannot be resumed, only "
            "loaded; run the sweep to a new store."
        )
    return back.dataset


def _write_netcdf(ds: Any, path: Path) -> None:
    import tempfile

    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".nc", dir=path.parent or ".")
    os.close(fd)
    try:
        ds.to_netcdf(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
