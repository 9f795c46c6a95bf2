"""Pocket toolpaths from an outline: contour-parallel rings or zig-zag, with shapely.

The outline is a rectangle, a circle, a polygon or the largest closed shape of a DXF file
(ezdxf). The tool's centre stays ``tool_diameter / 2`` inside it; rings are inward offsets
(``shapely`` ``buffer``) ``stepover`` apart, cut from the centre outwards and joined by
straight feed moves; zig-zag passes are ``stepover`` apart along x.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .._validation import check_scalar
from ..errors import InputError
from .geometry import Line, Move, Toolpath

__all__ = [
    "STRATEGIES",
    "circle_outline",
    "pocket",
    "polygon_outline",
    "read_dxf_outline",
    "rectangle",
]

STRATEGIES = ("contour", "zigzag")
#: Most rings or passes a pocket may have.
MAX_PASSES = 10_000


def rectangle(width: float, height: float, center: tuple[float, float] = (0.0, 0.0)) -> Any:
    """A rectangular outline, m.

    Parameters
    ----------
    width, height : float
        m.
    center : (float, float)
        m.
    """
    from shapely.geometry import box

    w = check_scalar("width", width, "m", gt=0.0)
    h = check_scalar("height", height, "m", gt=0.0)
    return box(center[0] - w / 2, center[1] - h / 2, center[0] + w / 2, center[1] + h / 2)


def circle_outline(radius: float, center: tuple[float, float] = (0.0, 0.0)) -> Any:
    """A circular outline (a 256-gon), m.

    Parameters
    ----------
    radius : float
        m.
    center : (float, float)
        m.
    """
    from shapely.geometry import Point

    r = check_scalar("radius", radius, "m", gt=0.0)
    return Point(center).buffer(r, quad_segs=64)


def polygon_outline(points: Sequence[Sequence[float]]) -> Any:
    """A polygonal outline through ``points`` (m); refused if it crosses itself.

    Parameters
    ----------
    points : array_like, shape (k, 2)
        Corners in order, m.
    """
    from shapely.geometry import Polygon

    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 3 or not np.isfinite(p).all():
        raise InputError("a polygon outline needs three or more finite (x, y) points.")
    poly = Polygon(p)
    if not poly.is_valid or poly.area <= 0:
        raise InputError("the polygon outline crosses itself or has no area.")
    return poly


#: DXF entities read as outline geometry (through ezdxf's paths: bulges, arcs, ellipses
#: and splines flattened), and annotations passed over.
DXF_GEOMETRY = ("LINE", "LWPOLYLINE", "POLYLINE", "CIRCLE", "ARC", "ELLIPSE", "SPLINE")
DXF_ANNOTATIONS = ("TEXT", "MTEXT", "DIMENSION", "POINT", "LEADER", "MLEADER", "HATCH")
#: Largest distance of the flattened outline from the true curve, m.
DXF_FLATNESS = 1e-6


def read_dxf_outline(path: Path | str, *, unit: float = 1e-3) -> Any:
    """The largest closed shape of a DXF drawing.

    Parameters
    ----------
    path : Path or str
    unit : float
        Metres per drawing unit (default mm; the header's ``$INSUNITS`` wins when set).

    Notes
    -----
    Every entity of :data:`DXF_GEOMETRY` is read through ezdxf's path of it
    (``ezdxf.path.make_path``: a polyline's bulges are arcs, splines and ellipses are
    curves), flattened to within :data:`DXF_FLATNESS`; open pieces (an outline drawn as
    LINE and ARC entities) are joined into closed shapes (``shapely.ops.polygonize``).
    Annotations (:data:`DXF_ANNOTATIONS`) are passed over; any other entity (a block
    INSERT, a 3-D face ...) is refused by name rather than silently left out.
    """
    import ezdxf
    import shapely
    from ezdxf import path as dxfpath
    from shapely.geometry import LineString, Polygon
    from shapely.ops import polygonize

    p = Path(path)
    try:
        doc = ezdxf.readfile(str(p))
    except OSError:
        raise InputError(f"{p}: no such file, or not readable.") from None
    except ezdxf.DXFStructureError as exc:
        raise InputError(f"{p}: not a DXF drawing ({exc}).") from None
    units = {1: 25.4e-3, 2: 0.3048, 4: 1e-3, 5: 1e-2, 6: 1.0}
    unit = units.get(int(doc.header.get("$INSUNITS", 0)), unit)
    shapes: list[Any] = []
    pieces: list[Any] = []
    refused: list[str] = []
    entity: Any
    for entity in doc.modelspace():
        kind = entity.dxftype()
        if kind in DXF_ANNOTATIONS:
            continue
        if kind not in DXF_GEOMETRY:
            refused.append(kind)
            continue
        try:
            pts = [(v.x * unit, v.y * unit) for v in dxfpath.make_path(entity).flattening(
                DXF_FLATNESS / unit)]  # fmt: skip
        except Exception as exc:  # ezdxf could not make a path of it
            raise InputError(f"{p}: cannot read its {kind} ({exc}).") from None
        if len(pts) < 2:
            continue
        closed = math.dist(pts[0], pts[-1]) <= 10 * DXF_FLATNESS
        if closed and len(pts) >= 4:
            poly = Polygon(pts)
            if poly.is_valid and poly.area > 0:
                shapes.append(poly)
                continue
        pieces.append(LineString(pts))
    if refused:
        kinds = ", ".join(sorted(set(refused)))
        raise InputError(
            f"{p}: {kinds} entities are not read (outlines: {', '.join(DXF_GEOMETRY)}); "
            "explode blocks and convert the outline before pocketing it."
        )
    if pieces:  # ends that meet to the drawing's rounding: snapped, noded, joined
        grid = [shapely.set_precision(g, 10 * DXF_FLATNESS) for g in pieces]
        shapes += [g for g in polygonize(shapely.unary_union(grid)) if g.area > 0]
    if not shapes:
        raise InputError(f"{p}: no closed outline in the drawing ({', '.join(DXF_GEOMETRY)}).")
    return max(shapes, key=lambda s: s.area)


def _rings(region: Any) -> list[np.ndarray]:
    geoms = getattr(region, "geoms", [region])
    return [np.asarray(g.exterior.coords) for g in geoms if not g.is_empty]


def pocket(
    outline: Any,
    tool_diameter: float,
    stepover: float,
    *,
    feed: float,
    strategy: Literal["contour", "zigzag"] = "contour",
    source: str = "<pocket>",
) -> Toolpath:
    """The toolpath that clears ``outline`` with a tool of ``tool_diameter`` (m).

    Parameters
    ----------
    outline : shapely Polygon
        From :func:`rectangle`, :func:`circle_outline`, :func:`polygon_outline` or
        :func:`read_dxf_outline`.
    tool_diameter, stepover : float
        m; ``0 < stepover <= tool_diameter``.
    feed : float
        m/s for every move.
    strategy : {"contour", "zigzag"}
        Rings from the centre outwards, or passes along x.
    source : str
        Name for messages.

    Returns
    -------
    Toolpath
        Straight feed moves (rings are polygons), the source line of each move its pass
        number (1 = the first ring or pass).
    """
    d = check_scalar("tool_diameter", tool_diameter, "m", gt=0.0)
    so = check_scalar("stepover", stepover, "m", gt=0.0)
    f = check_scalar("feed", feed, "m/s", gt=0.0)
    if so > d:
        raise InputError(f"`stepover` ({so:g} m) must not exceed the tool diameter ({d:g} m).")
    if strategy not in STRATEGIES:
        raise InputError(f"`strategy` must be one of {', '.join(STRATEGIES)}; got {strategy!r}.")
    inner = outline.buffer(-d / 2)
    if inner.is_empty:
        raise InputError(f"the tool ({d * 1e3:g} mm) does not fit in the outline.")
    size = math.hypot(*np.ptp(np.asarray(inner.envelope.exterior.coords), axis=0))
    if size / so > MAX_PASSES:
        raise InputError(f"{size / so:.3g} passes exceed {MAX_PASSES}; use a larger stepover.")
    paths = _contour(inner, so) if strategy == "contour" else _zigzag(inner, so)
    moves: list[Move] = []
    cur: tuple[float, float] | None = None
    for k, pts in enumerate(paths, start=1):
        for p in pts:
            q = (float(p[0]), float(p[1]))
            if cur is not None and q != cur:
                moves.append(Line(cur, q, f, k))
            cur = q
    return Toolpath(tuple(moves), source)


def _contour(inner: Any, stepover: float) -> list[np.ndarray]:
    rings = []
    region = inner
    while not region.is_empty:
        rings.extend(_rings(region))
        region = region.buffer(-stepover)
    return rings[::-1]  # from the centre outwards


def _zigzag(inner: Any, stepover: float) -> list[np.ndarray]:
    from shapely.geometry import LineString

    x0, y0, x1, y1 = inner.bounds
    passes = []
    ys = np.arange(y0, y1 + 1e-12, stepover)
    if y1 - ys[-1] > 1e-9:
        ys = np.r_[ys, y1]
    for k, y in enumerate(ys):
        cut = inner.intersection(LineString([(x0 - 1.0, y), (x1 + 1.0, y)]))
        segs = [np.asarray(g.coords) for g in getattr(cut, "geoms", [cut]) if g.length > 0]
        for s in sorted(segs, key=lambda a: a[:, 0].min(), reverse=bool(k % 2)):
            s = s[np.argsort(s[:, 0])]
            passes.append(s[::-1] if k % 2 else s)
    return passes
