"""One input checker with one message pattern.

Messages read like "`stiffness` must be > 0 N/m; got -3.0." so that the command line
can print them verbatim as a one-line error.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError, ParameterError


def _fmt(value: float) -> str:
    return repr(float(value))


def check_scalar(
    name: str,
    value: float,
    unit: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    le: float | None = None,
) -> float:
    """Return ``value`` as a finite float, or raise :class:`ParameterError`.

    Parameters
    ----------
    name : str
        Parameter name used in the message.
    value : float
        The value to check.
    unit : str
        SI unit shown in the message ("" for dimensionless).
    gt, ge, le : float, optional
        Strict lower bound, inclusive lower bound, inclusive upper bound.
    """
    u = f" {unit}" if unit else ""
    if isinstance(value, str | bytes | bool | np.bool_ | complex | np.complexfloating):
        # a text is not a number here (units belong to the CLI), nor is True or 1+0j
        msg = f"`{name}` must be a number in {unit or '1'} (real, not text); got {value!r}."
        raise ParameterError(msg)
    try:
        x = float(value)
    except (TypeError, ValueError):
        msg = f"`{name}` must be a number in {unit or '1'}; got {value!r}."
        raise ParameterError(msg) from None
    if not math.isfinite(x):
        raise ParameterError(f"`{name}` must be finite; got {_fmt(x)}{u}.")
    if gt is not None and not x > gt:
        raise ParameterError(f"`{name}` must be > {gt:g}{u}; got {_fmt(x)}.")
    if ge is not None and not x >= ge:
        raise ParameterError(f"`{name}` must be >= {ge:g}{u}; got {_fmt(x)}.")
    if le is not None and not x <= le:
        raise ParameterError(f"`{name}` must be <= {le:g}{u}; got {_fmt(x)}.")
    return x


def real_samples(name: str, values: ArrayLike) -> NDArray[Any]:
    """``values`` as an array of real numbers, refused if complex or text.

    numpy would drop an imaginary part with only a warning, and read ``["0", "1e-4"]``
    as numbers: both are refused with the array's name.
    """
    raw = np.asarray(values)
    if np.iscomplexobj(raw):
        raise InputError(f"`{name}` must be real; got complex samples.")
    if raw.dtype.kind not in "biuf":
        raise InputError(f"`{name}` must be numbers; got {raw.dtype} samples.")
    return raw


def check_signal(name: str, values: ArrayLike, *, min_length: int = 2) -> NDArray[np.float64]:
    """Return a finite 1-D float64 copy of ``values`` or raise :class:`InputError`."""
    a = np.array(real_samples(name, values), dtype=np.float64)
    if a.ndim != 1:
        raise InputError(f"`{name}` must be one-dimensional; got shape {a.shape}.")
    if a.size < min_length:
        raise InputError(f"`{name}` needs at least {min_length} samples; got {a.size}.")
    bad = ~np.isfinite(a)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"`{name}` must be finite; sample {i} is {a[i]!r}.")
    return a


def check_fit(sol: Any, what: str) -> None:
    """Warn when a scipy optimizer's result did not converge (its values are doubtful)."""
    if not getattr(sol, "success", True):
        import warnings

        msg = getattr(sol, "message", "")
        warnings.warn(
            f"the {what} fit did not converge ({msg}); its values are doubtful.",
            RuntimeWarning,
            stacklevel=3,
        )


def check_clamp(params: Any, name: str = "params") -> None:
    """Refuse what is not a clamp's parameters (None, a dict ...) in one line.

    Anything with ``mass``, ``stiffness``, ``damping`` and ``friction_force`` passes (a
    :class:`~magclamp.ClampParameters`, or a planar slave where the 1-D one is asked).
    """
    need = ("mass", "stiffness", "damping", "friction_force")
    if not all(hasattr(params, k) for k in need):
        raise ParameterError(
            f"`{name}` must be a ClampParameters (mass, stiffness, damping, friction); "
            f"got {type(params).__name__}."
        )


def check_pose(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """A finite planar pose ``(x, y[, theta])`` (m, m, rad) as a 3-vector (theta 0 if absent)."""
    v = np.asarray(value, dtype=float).ravel()
    if v.size == 2:
        v = np.r_[v, 0.0]
    if v.shape != (3,) or not np.isfinite(v).all():
        raise InputError(f"`{name}` must be finite (x, y[, theta]); got {value!r}.")
    return v


def read_text(
    path: Path | str, as_what: str, *, folder: str = "a file", keep_newlines: bool = False
) -> str:
    """A text file's contents (UTF-8), or one InputError line saying why not.

    Parameters
    ----------
    path : Path or str
    as_what : str
        What the text should be, for the message ("G-code text", "TOML").
    folder : str
        What the path should have been when it is a folder ("a program").
    keep_newlines : bool
        Keep the file's line endings (CRLF stays CRLF) and drop a byte-order mark, for a
        text that is written back changed in a few words only.
    """
    p = Path(path)
    try:
        if keep_newlines:
            with open(p, encoding="utf-8-sig", errors="strict", newline="") as fh:
                return fh.read()
        return p.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise InputError(f"{p}: no such file.") from None
    except IsADirectoryError:
        raise InputError(f"{p}: is a folder, not {folder}.") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot read as {as_what} ({exc}).") from None
