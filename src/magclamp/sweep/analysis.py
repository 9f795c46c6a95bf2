"""What a sweep's dataset answers: envelopes (the largest value that stays within a limit)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["envelope"]


def envelope(ds: Any, *, over: str, metric: str, limit: float) -> Any:
    """The largest value of dimension ``over`` whose ``metric`` stays within ``limit``.

    Parameters
    ----------
    ds : SweepResult or xarray.Dataset
        A sweep result (:func:`magclamp.sweep.run`) or its dataset.
    over : str
        The swept dimension to maximise (``amplitude``, ``speed``, ``feed`` ...).
    metric : str
        The metric to bound (``max_error``, ``stick_fraction`` ...).
    limit : float
        Its bound, SI.

    Returns
    -------
    xarray.DataArray
        Over the other dimensions: the largest ``over`` value with ``metric <= limit``
        that has every smaller value within the limit too (the envelope from below, so a
        lucky isolated case does not count); NaN where even the smallest exceeds it.
    """
    from .result import SweepResult

    if isinstance(ds, SweepResult):
        ds = ds.dataset
    if over not in ds.dims:
        raise InputError(
            f"`over`: {over!r} is not a dimension of the sweep ({', '.join(ds.dims)})."
        )
    if metric not in ds.data_vars:
        raise InputError(f"`metric`: {metric!r} is not in the sweep.")
    da = ds[metric].sortby(over)
    ok = (da <= limit).cumprod(over).astype(bool)  # within the limit up to here
    vals = da[over].broadcast_like(da).where(ok)
    out = vals.max(over, skipna=True)
    out.name = f"largest {over} with {metric} <= {limit:g}"
    out.attrs["units"] = da[over].attrs.get("units", "")
    return out.where(np.isfinite(out))
