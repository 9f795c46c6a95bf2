"""Design sweeps and Monte Carlo: a TOML spec, one engine, a :class:`SweepResult`.

:func:`read_spec` checks a specification before any work; :func:`run` evaluates its cases
serially, in local processes or on a Dask cluster, with the same batches and the same
results (an ``xarray.Dataset`` behind the result protocol); the results go to zarr
(resumable) or netCDF, and :func:`load` opens them again. Needs the ``distributed`` extra
(xarray, zarr, dask, distributed, netCDF4).
"""

from __future__ import annotations

from .analysis import envelope
from .result import SweepResult, load
from .run import ENGINES, batches, run
from .spec import KINDS, METRICS, SweepSpec, parse_spec, read_spec

__all__ = [
    "ENGINES",
    "KINDS",
    "METRICS",
    "SweepResult",
    "SweepSpec",
    "batches",
    "envelope",
    "load",
    "parse_spec",
    "read_spec",
    "run",
]
