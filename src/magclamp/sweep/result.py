"""A sweep's result: its ``xarray.Dataset`` behind the toolkit's result protocol."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..results import Result, Summary

__all__ = ["SweepResult", "load"]

#: How the summary's text shows a metric of these SI units.
_SHOWN = {"m": (1e3, "mm"), "m/s": (60e3, "mm/min"), "rad": (57.29577951308232, "deg")}


class SweepResult(Result):
    """The metrics of a sweep over its grid, with ``summary``, ``as_dict``, ``plot``.

    Parameters
    ----------
    dataset : xarray.Dataset
        One variable per metric over the swept dimensions, a ``done`` flag per case,
        coordinates in SI with their ``units``, the spec in ``attrs``.

    Notes
    -----
    Item and attribute look-ups that are not the result's own reach the dataset
    (``res["max_error"]``, ``res.sel(frequency=5.0)``, ``res.attrs``), as they did when
    :func:`magclamp.sweep.run` returned the dataset itself; ``res.dataset`` is the
    dataset for xarray's own functions.
    """

    def __init__(self, dataset: Any) -> None:
        self.dataset = dataset

    def __getitem__(self, key: Any) -> Any:
        return self.dataset[key]

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name == "dataset":  # copy and pickle ask before init
            raise AttributeError(name)
        return getattr(self.dataset, name)

    def __contains__(self, key: Any) -> bool:
        return key in self.dataset

    def __repr__(self) -> str:
        return f"<SweepResult: {self.cases} cases>\n{self.dataset!r}"

    @property
    def metrics(self) -> tuple[str, ...]:
        """The metrics it holds (the ``done`` flag is not one)."""
        return tuple(str(v) for v in self.dataset.data_vars if v != "done")

    @property
    def sizes(self) -> dict[str, int]:
        """Cases along each swept dimension, in the spec's order."""
        done = self.dataset["done"]
        return {str(d): int(n) for d, n in zip(done.dims, done.shape, strict=True)}

    @property
    def cases(self) -> int:
        """Number of cases."""
        return int(self.dataset["done"].size)

    def as_dict(self) -> dict[str, Any]:
        """Cases, dimensions and each numeric metric's range (SI), as ``sweep --json``."""
        ds = self.dataset
        return {
            "cases": self.cases,
            "done": int(ds["done"].sum()),
            "dims": self.sizes,
            "metrics": {
                m: {
                    "min": float(ds[m].min()),
                    "max": float(ds[m].max()),
                    "units": ds[m].attrs.get("units", ""),
                }
                for m in self.metrics
                if ds[m].dtype.kind == "f"
            },
        }

    def summary(self) -> Summary:
        """:meth:`as_dict`, printed as the cases and each metric's range in readable units."""
        d = self.as_dict()
        dims = ", ".join(f"{k} {n}" for k, n in d["dims"].items()) or "one case"
        pending = d["cases"] - d["done"]
        lines = [f"{d['cases']} cases ({dims})" + (f", {pending} not run" if pending else "")]
        for m, r in d["metrics"].items():
            scale, unit = _SHOWN.get(r["units"], (1.0, r["units"]))
            lo, hi = r["min"] * scale, r["max"] * scale
            lines.append(f"  {m}: {lo:.6g} .. {hi:.6g}{' ' + unit if unit else ''}")
        return Summary(d, title="SweepResult", text="\n".join(lines))

    def to_dataframe(self) -> Any:
        """One row per case: the swept values and every metric, SI columns."""
        return self.dataset.to_dataframe().reset_index()

    def select(
        self,
        metric: str | None = None,
        x: str | None = None,
        y: str | None = None,
        at: dict[str, float] | None = None,
    ) -> tuple[Any, str, str | None]:
        """The metric as a map over ``x`` and ``y``, or as curves along ``x``.

        Parameters
        ----------
        metric : str, optional
            Default: the first numeric metric.
        x, y : str, optional
            Dimensions; default ``x`` the first and, on a grid of two or more, ``y`` the
            second. Without ``y`` one more dimension may remain (one curve per value).
        at : dict, optional
            Values (SI) of the other dimensions; the nearest case is taken.

        Returns
        -------
        data : xarray.DataArray
        x, y : str and str or None
        """
        ds = self.dataset
        numeric = [m for m in self.metrics if ds[m].dtype.kind in "fb"]
        name = metric if metric is not None else (numeric[0] if numeric else "")
        if name not in self.metrics:
            raise InputError(
                f"`metric`: {name!r} is not in the sweep; it holds {', '.join(self.metrics)}."
            )
        da = ds[name]
        dims = [str(d) for d in da.dims]
        if x is None:
            x = dims[0]
            if y is None and len(dims) >= 2 and not at:
                y = dims[1]
        there = ", ".join(dims)
        for label, key in (("x", x), ("y", y)):
            if key is not None and key not in dims:
                raise InputError(f"`{label}`: {key!r} is not a dimension; there are {there}.")
        if y is not None and y == x:
            raise InputError("`x` and `y` must be two different dimensions.")
        for key, val in (at or {}).items():
            if key not in dims:
                raise InputError(f"`at`: {key!r} is not a dimension; there are {there}.")
            da = da.sel({key: float(val)}, method="nearest")
        left = [d for d in da.dims if d not in (x, y) and da.sizes[d] > 1]
        if len(left) > (0 if y is not None else 1):  # curves: one dimension may remain
            raise InputError(f"fix the other dimensions with `at`: {', '.join(map(str, left))}.")
        return da.squeeze(drop=True), x, y

    def plot(
        self,
        ax: Any = None,
        *,
        metric: str | None = None,
        x: str | None = None,
        y: str | None = None,
        at: dict[str, float] | None = None,
    ) -> Any:
        """Draw a metric (:meth:`select`'s arguments) on ``ax``; the axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            A new figure's when None.
        metric, x, y, at
            As :meth:`select`.
        """
        from .plotting import draw_sweep

        da, xd, yd = self.select(metric, x, y, at)
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(7, 5), layout="constrained")
        return draw_sweep(da, xd, yd, ax)

    def _draw(self, ax: Any) -> None:
        self.plot(ax)


def load(path: Path | str, *, metrics: Sequence[str] = ()) -> SweepResult:
    """Open a stored sweep (``.zarr`` or ``.nc``) into memory.

    Parameters
    ----------
    path : path-like
    metrics : sequence of str
        Metrics that must be there (refused with what it holds otherwise).
    """
    import xarray as xr

    p = Path(path)
    if not p.exists():
        raise InputError(f"{p}: no such result.")
    if p.suffix == ".zarr":
        from .store import read

        back = read(p)
        back.refuse_if_damaged(p)
        ds = back.dataset
    else:
        try:
            ds = xr.open_dataset(p).load()
        except (OSError, ValueError, KeyError, RuntimeError) as exc:
            raise InputError(f"{p}: not a sweep result ({exc}).") from None
        if "done" not in ds.data_vars:
            raise InputError(f"{p}: not a sweep result (no `done` flag).")
    res = SweepResult(ds)
    missing = [m for m in metrics if m not in res.metrics]
    if missing:
        raise InputError(f"{p}: holds no {missing[0]!r}; it holds {', '.join(res.metrics)}.")
    return res
