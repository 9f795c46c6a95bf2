"""Pure kernels of the cylinder-pair integrals: arrays in, arrays out, no classes.

The Bessel integrals of one axially magnetised pair (see :mod:`magclamp.magnets.forces`)
on one composite Gauss-Legendre grid in ``k``, for many geometries and gaps at once.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from ..errors import InputError

__all__ = ["PAIR_INTEGRALS", "pair_integrals", "pair_profiles"]

#: Most Gauss-Legendre panels of one pair integral (each of 16 nodes): a 12.7 mm magnet at
#: a 1 mm gap needs about 200.
MAX_PANELS = 20_000
#: Distances per block of :func:`pair_profiles` (each block on the grid it needs).
_BLOCK = 128
#: Names of the integrals :func:`pair_integrals` returns, in order.
PAIR_INTEGRALS = ("axial", "lateral", "lateral_over_s", "lateral_slope", "axial_slope")


def _k_grid(kmax: float, width: float, nodes: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on ``[0, kmax]``, panels ``<= width``."""
    n_pan = max(4, math.ceil(kmax / width)) if kmax / width < MAX_PANELS else MAX_PANELS + 1
    if n_pan > MAX_PANELS:
        raise InputError(
            f"the magnets' sizes against the gap need over {MAX_PANELS} quadrature panels "
            "(a magnet far larger than the gap?); check their units."
        )
    x, w = np.polynomial.legendre.leggauss(nodes)
    edges = np.linspace(0.0, kmax, n_pan + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    k = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    wk = (half[:, None] * w[None, :]).ravel()
    return k, wk


def _j1_over_x(j1: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``J1(x) / x`` from ``j1 = J1(x)`` already computed (its limit 1/2 at 0)."""
    out = np.full_like(x, 0.5)
    np.divide(j1, x, out=out, where=x != 0)
    return out


def pair_integrals(
    a: np.ndarray,
    b: np.ndarray,
    h1: np.ndarray,
    h2: np.ndarray,
    s: np.ndarray,
    faces: np.ndarray,
    *,
    refine: float = 1.0,
) -> tuple[np.ndarray, ...]:
    """The pair integrals for ``u`` geometries at ``G`` face gaps, each ``(G, u)``.

    Parameters
    ----------
    a, b, h1, h2, s : ndarray, shape (u,)
        Radii and heights of the master and slave magnets, and their axis distance, m.
    faces : ndarray, shape (G,)
        Face-to-face distances in m, > 0.
    refine : float
        Quadrature panels per shortest oscillation period.

    Returns
    -------
    tuple of ndarray
        Without the factor ``pi J1 J2 a b / mu0``: ``Int J1 J1 J0(ks) E dk/k`` (axial force),
        ``Int J1 J1 J1(ks) E dk/k`` (lateral force ``f``), ``f/s``, ``f'(s)`` and
        ``dF_z/dg``, in the order of :data:`PAIR_INTEGRALS`.
    """
    kmax = 40.0 / float(faces.min())
    width = 2 * math.pi / float(np.max(a + b + s)) / refine
    k, wk = _k_grid(kmax, width)
    ka, kb, ks = k[None, :] * a[:, None], k[None, :] * b[:, None], k[None, :] * s[:, None]
    base = (
        special.j1(ka)
        * special.j1(kb)
        * (1 - np.exp(-k * h1[:, None]))
        * (1 - np.exp(-k * h2[:, None]))
    )  # (u, N)
    j0, j1 = special.j0(ks), special.j1(ks)
    j1x = _j1_over_x(j1, ks)
    eg = np.exp(-np.outer(faces, k)) * wk  # (G, N)
    return (
        eg @ (base * j0 / k).T,
        eg @ (base * j1 / k).T,
        eg @ (base * j1x).T,
        eg @ (base * (j0 - j1x)).T,
        -eg @ (base * j0).T,
    )


def pair_profiles(
    a: float, b: float, h1: float, h2: float, s: np.ndarray, face: float, *, refine: float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One pair's integrals along many axis distances ``s`` at one face gap.

    The same integrals as :func:`pair_integrals` (without its factor), for one geometry:
    the magnets' factor ``J1(ka) J1(kb) (1 - e^-kh1)(1 - e^-kh2) e^-kg`` is computed
    once per block of distances, each block on the grid in ``k`` its farthest distance
    needs, so a table of thousands of distances costs two Bessel functions per node.

    Parameters
    ----------
    a, b : float
        Radii of the two magnets, m.
    h1, h2 : float
        Their heights, m.
    s : ndarray
        Distances between their axes, m.
    face : float
        Gap between their facing faces, m (> 0).
    refine : float
        Refinement of the quadrature grid in k (1: the default spacing).

    Returns
    -------
    axial, axial_slope, lateral, lateral_slope : ndarray, shape like ``s``
        ``F_z(s)``, ``dF_z/ds = -Int J1 J1 J1(ks) E dk``, ``f(s)`` and ``f'(s)``, without
        the factor ``pi J1 J2 a b / mu0``.
    """
    kmax = 40.0 / face
    out = np.empty((4, s.size))
    # blocks of distances, each on the grid its own farthest distance needs (the
    # integrand's period in k is ~2 pi / (a + b + s)): near distances take fewer nodes,
    # and the (s, k) arrays stay small
    for lo in range(0, s.size, _BLOCK):
        sb = s[lo : lo + _BLOCK]
        width = 2 * math.pi / (a + b + float(np.max(np.abs(sb)))) / refine
        k, wk = _k_grid(kmax, width)
        base = (
            special.j1(k * a)
            * special.j1(k * b)
            * (1 - np.exp(-k * h1))
            * (1 - np.exp(-k * h2))
            * np.exp(-k * face)
            * wk
        )
        ks = np.outer(sb, k)
        j0, j1 = special.j0(ks), special.j1(ks)
        out[0, lo : lo + _BLOCK] = (j0 / k) @ base
        out[1, lo : lo + _BLOCK] = -j1 @ base
        out[2, lo : lo + _BLOCK] = (j1 / k) @ base
        out[3, lo : lo + _BLOCK] = (j0 - _j1_over_x(j1, ks)) @ base
    return out[0], out[1], out[2], out[3]
