"""Views of a sweep's metric, drawn on axes they are given (``SweepResult.plot``).

The report's and the command line's sweep figures call the same function.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["draw_sweep"]


def draw_sweep(da: Any, x: str, y: str | None, ax: Any) -> Any:
    """Draw a metric on ``ax``: a map over ``x`` and ``y`` with contours, or curves along ``x``.

    Parameters
    ----------
    da : xarray.DataArray
        The metric, with dimensions ``x`` (and ``y``, or one more that gives the curves).
    x, y : str
        Dimension names (``y`` None: curves along ``x``).
    ax : matplotlib.axes.Axes

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``; axis labels carry the coordinates' units, lengths in mm. A map that holds
        one value says so in words on it instead of a colour scale.
    """

    def shown(obj: Any) -> tuple[float, str]:
        unit = obj.attrs.get("units", "")
        return (1e3, "mm") if unit == "m" else (1.0, unit)

    def label(name: str, obj: Any) -> str:
        _, unit = shown(obj)
        return f"{name} ({unit})" if unit else name

    zs, _ = shown(da)
    z = da.astype(float) * zs
    name = str(da.name).replace("0.0005", "0.5 mm").replace("0.0015", "1.5 mm")
    if y is not None:
        zz = z.transpose(y, x).values
        xs, ys = da[x].values * shown(da[x])[0], da[y].values * shown(da[y])[0]
        finite = zz[np.isfinite(zz)]
        flat = finite.size > 0 and float(np.ptp(finite)) <= 1e-6 * max(abs(finite).max(), 1e-300)
        mesh = ax.pcolormesh(xs, ys, zz, shading="auto", cmap="viridis")
        if flat:
            mesh.set_cmap("Greys")
            mesh.set_clim(finite[0] - 1, finite[0] + 1)
            ax.text(0.5, 0.5, f"{finite[0]:.4g} {shown(da)[1]} over the whole map",
                    transform=ax.transAxes, ha="center", va="center", fontsize=11,
                    bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.6"})  # fmt: skip
        else:
            ax.figure.colorbar(mesh, ax=ax, label=label(name, da))
        if finite.size > 3 and not flat and min(zz.shape) > 1:
            cs = ax.contour(xs, ys, zz, levels=5, colors="w", linewidths=0.7)
            ax.clabel(cs, fontsize=7, fmt="%.3g", inline_spacing=8)
        ax.set_ylabel(label(y, da[y]))
        if da[y].attrs.get("log") or (ys.size > 2 and ys.min() > 0 and ys.max() / ys.min() > 20):
            ax.set_yscale("log")
    else:
        other = [d for d in da.dims if d != x]
        xs = da[x].values * shown(da[x])[0]
        if other:
            os_, ou = shown(da[other[0]])
            for v in da[other[0]].values:
                ax.plot(xs, z.sel({other[0]: v}).values, marker=".",
                        label=f"{other[0]} = {v * os_:.4g} {ou}".rstrip())  # fmt: skip
            ax.legend(fontsize=8, loc="best", framealpha=0.9)
        else:
            ax.plot(xs, z.values, marker=".")
        ax.set_ylabel(label(name, da))
    ax.set_xlabel(label(x, da[x]))
    ax.set_title(f"{name} over the sweep", fontsize=10)
    return ax
