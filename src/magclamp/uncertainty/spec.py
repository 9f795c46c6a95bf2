"""What is uncertain: distributions read from an identification or a TOML file.

Two sources, one object (:class:`Uncertainty`):

- the JSON ``magclamp identify --json`` writes: its stiffness, damping and friction force
  with their joint ``covariance`` (a multivariate normal; the clamp is then built from the
  identification as ``follow --params`` builds it);
- a TOML file whose tables are named by ``follow``'s options, one distribution each::

      [friction_coefficient]
      normal = {mean = 0.17, sd = 0.01}
      [panel]
      uniform = ["2.4mm", "2.7mm"]
      [mass]
      triangular = ["0.65kg", "0.67kg", "0.70kg"]
      [pad]
      lognormal = {median = "2.5mm", sd_log = 0.05}

Values are bare SI numbers or quantities with units, as on the command line.

Several files make one uncertainty (``follow --uncertainty A --uncertainty B``): an
identification, then the JSON of ``validate --fit`` (a hand test's fit replaces the
identification's rows of what it fitted, with its own covariance: the paper's procedure,
stiffness and damping from an impact, friction from a hand test), and TOML tables.
"""

from __future__ import annotations

import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validation import read_text
from ..errors import InputError
from ..units import parse_quantity

__all__ = ["IDENTIFIED", "OPTIONS", "Distribution", "Uncertainty", "read_uncertainty"]

#: The options of ``follow`` a TOML file may make uncertain, and the kind of each.
OPTIONS = {
    "friction_coefficient": "ratio",
    "panel": "length",
    "pad": "length",
    "mass": "mass",
    "contact_radius": "length",
    "inertia": "inertia",
    "rotational_stiffness": "rotational_stiffness",
    "rotational_damping": "rotational_damping",
}
#: The quantities an identification's covariance describes, in its rows' order.
IDENTIFIED = ("stiffness", "damping", "friction_force")
KINDS = ("normal", "uniform", "triangular", "lognormal")


@dataclass(frozen=True)
class Distribution:
    """One uncertain input: its name (a ``follow`` option) and its law, SI."""

    name: str
    law: str
    values: tuple[float, ...]

    def draw(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """The input at uniform variates ``u`` in (0, 1) (the inverse of its CDF)."""
        from scipy import stats

        a = self.values
        if self.law == "normal":
            return np.asarray(stats.norm.ppf(u, a[0], a[1]))
        if self.law == "uniform":
            return a[0] + u * (a[1] - a[0])
        if self.law == "triangular":
            c = (a[1] - a[0]) / (a[2] - a[0]) if a[2] > a[0] else 0.5
            return np.asarray(stats.triang.ppf(u, c, loc=a[0], scale=a[2] - a[0]))
        return np.asarray(a[0] * np.exp(a[1] * stats.norm.ppf(u)))  # lognormal

    @property
    def centre(self) -> float:
        """The median, where the influence check starts."""
        return float(self.draw(np.array([0.5]))[0])

    @property
    def spread(self) -> float:
        """A typical distance from the centre (one sd, or a sixth of the range)."""
        a = self.values
        if self.law == "normal":
            return a[1]
        if self.law == "lognormal":
            return a[0] * a[1]
        return (a[-1] - a[0]) / 6.0


@dataclass(frozen=True)
class Uncertainty:
    """The uncertain inputs of a verdict.

    Attributes
    ----------
    inputs : tuple of Distribution
        Independent inputs, each a ``follow`` option.
    identification : dict or None
        The identify JSON the clamp is built from, with ``mean`` and ``covariance`` of
        :data:`IDENTIFIED` sampled jointly.
    mean, covariance : ndarray or None
        The identification's estimates and their joint covariance, SI.
    source : str
        The file it came from.
    """

    inputs: tuple[Distribution, ...] = ()
    identification: dict[str, Any] | None = field(default=None, repr=False)
    mean: NDArray[np.float64] | None = field(default=None, repr=False)
    covariance: NDArray[np.float64] | None = field(default=None, repr=False)
    source: str = ""

    @classmethod
    def of_identification(cls, d: Any, source: str = "the identification") -> Uncertainty:
        """The joint normal of an identification's estimates (identify's JSON as a dict).

        Parameters
        ----------
        d : dict
            The JSON of ``magclamp identify --json``, with its ``covariance``.
        source : str
            Its name in messages.
        """
        cov = d.get("covariance") if isinstance(d, dict) else None
        if not isinstance(cov, dict):
            raise InputError(
                f"{source}: no `covariance`; give an identification's JSON (magclamp "
                "identify writes it) or a TOML of distributions."
            )
        try:
            mean = np.array([float(d[k]) for k in IDENTIFIED])
            c = np.array([[float(cov[a][b]) for b in IDENTIFIED] for a in IDENTIFIED])
        except (KeyError, TypeError, ValueError):
            raise InputError(
                f"{source}: `covariance` must give {', '.join(IDENTIFIED)} by name."
            ) from None
        if not (np.isfinite(mean).all() and np.isfinite(c).all()) or not np.allclose(c, c.T):
            raise InputError(f"{source}: the covariance must be finite and symmetric.")
        if np.linalg.eigvalsh(c).min() < -1e-9 * max(np.abs(c).max(), 1e-300):
            raise InputError(f"{source}: the covariance is not positive semi-definite.")
        return cls((), identification=d, mean=mean, covariance=c, source=source)

    def with_fit(self, d: Any, source: str = "the fit") -> Uncertainty:
        """The identification with a fit's estimates and covariance in place of its own.

        Parameters
        ----------
        d : dict
            The JSON of ``magclamp validate --fit ... --json``: its ``fit`` gives the
            fitted parameters and their ``covariance`` by name.
        source : str
            Its name in messages.

        Returns
        -------
        Uncertainty
            The fitted quantities' rows and columns replaced (no correlation with the
            identification's others: two recordings, two noises).
        """
        fit = d.get("fit") if isinstance(d, dict) else None
        cov = fit.get("covariance") if isinstance(fit, dict) else None
        if not isinstance(fit, dict) or not isinstance(cov, dict) or not cov:
            raise InputError(
                f"{source}: no fit with a `covariance`; give the JSON magclamp validate "
                "writes when it fits the friction."
            )
        if self.identification is None or self.mean is None or self.covariance is None:
            raise InputError(
                f"{source}: a fit replaces an identification's estimates; give identify's "
                "JSON first (the clamp is built from it)."
            )
        names = [k for k in IDENTIFIED if k in cov]
        params = fit.get("parameters")
        try:
            if not names or set(cov) != set(names) or not isinstance(params, dict):
                raise KeyError
            block = np.array([[float(cov[a][b]) for b in names] for a in names])
            value = np.array([float(params[k]) for k in names])
        except (KeyError, TypeError, ValueError):
            raise InputError(
                f"{source}: the fit's `covariance` must give some of {', '.join(IDENTIFIED)} "
                "by name, and its `parameters` their values."
            ) from None
        if not (np.isfinite(block).all() and np.isfinite(value).all()) or not np.allclose(
            block, block.T
        ):
            raise InputError(f"{source}: the fit's covariance must be finite and symmetric.")
        idx = [IDENTIFIED.index(k) for k in names]
        mean, c = self.mean.copy(), self.covariance.copy()
        mean[idx] = value
        c[idx, :] = 0.0
        c[:, idx] = 0.0
        c[np.ix_(idx, idx)] = block
        return replace(self, mean=mean, covariance=c, source=f"{self.source} + {source}")

    @property
    def names(self) -> tuple[str, ...]:
        """Every uncertain input's name, joint ones first."""
        joint = IDENTIFIED if self.identification is not None else ()
        return (*joint, *(d.name for d in self.inputs))

    def sample(self, n: int, seed: int = 0) -> dict[str, NDArray[np.float64]]:
        """``n`` joint draws of every input (a seeded, reproducible stream).

        An identification's normal is drawn as it is (its damping and friction clipped at
        zero: a negative one has no meaning), its stiffness refused where a draw is not
        positive (the interval then reaches zero: identify again).
        """
        rng = np.random.default_rng(seed)
        out: dict[str, NDArray[np.float64]] = {}
        if self.identification is not None:
            assert self.mean is not None and self.covariance is not None
            draws = rng.multivariate_normal(self.mean, self.covariance, size=n, method="eigh")
            for i, name in enumerate(IDENTIFIED):
                out[name] = draws[:, i] if name == "stiffness" else np.maximum(draws[:, i], 0.0)
            if (out["stiffness"] <= 0).any():
                raise InputError(
                    f"{self.source}: the stiffness's uncertainty reaches zero; identify it "
                    "again from a cleaner or longer record."
                )
        for d in self.inputs:
            out[d.name] = d.draw(rng.uniform(1e-12, 1 - 1e-12, size=n))
        return out


def read_uncertainty(path: Path | str, *more: Path | str) -> Uncertainty:
    """Read uncertainty files: identify's JSON, validate's fit, TOML of distributions.

    Parameters
    ----------
    path, *more : path-like
        ``.json`` (``magclamp identify --json``, or ``magclamp validate --fit ... --json``
        after an identification) or ``.toml``; several make one uncertainty.
    """
    out: Uncertainty | None = None
    for p in (Path(path), *map(Path, more)):
        one = _read_one(p)
        if isinstance(one, dict):  # a fit: onto the identification read before it
            out = (out or Uncertainty(source=str(p))).with_fit(one, str(p))
        elif out is None:
            out = one
        else:
            out = _merged(out, one, p)
    assert out is not None
    return out


def _merged(a: Uncertainty, b: Uncertainty, p: Path) -> Uncertainty:
    """Two uncertainties as one: at most one identification, each input named once."""
    if a.identification is not None and b.identification is not None:
        raise InputError(f"{p}: a second identification; give one (then a fit or TOML).")
    twice = {d.name for d in a.inputs} & {d.name for d in b.inputs}
    if twice:
        raise InputError(f"{p}: [{sorted(twice)[0]}] is given twice; give each input once.")
    ident = a if a.identification is not None else b
    return Uncertainty(
        (*a.inputs, *b.inputs),
        identification=ident.identification,
        mean=ident.mean,
        covariance=ident.covariance,
        source=f"{a.source} + {b.source}",
    )


def _read_one(p: Path) -> Uncertainty | dict[str, Any]:
    """One file: an uncertainty, or a fit's JSON (a dict) to lay onto one."""
    text = read_text(p, "an uncertainty file")
    if p.suffix.lower() == ".json":
        try:
            d = json.loads(text)
        except ValueError as exc:
            raise InputError(f"{p}: not JSON ({exc}).") from None
        if isinstance(d, dict) and "fit" in d and "covariance" not in d:
            return d
        return Uncertainty.of_identification(d, str(p))
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not TOML ({exc}).") from None
    if not doc:
        raise InputError(f"{p}: names no uncertain input; give a table such as "
                         "[friction_coefficient] normal = {mean = 0.17, sd = 0.01}.")  # fmt: skip
    return Uncertainty(tuple(_distribution(p, k, v) for k, v in doc.items()), source=str(p))


def _distribution(p: Path, name: str, table: Any) -> Distribution:
    where = f"{p}: [{name}]"
    if name not in OPTIONS:
        raise InputError(
            f"{where}: not an option an uncertainty may take; one of {', '.join(OPTIONS)}."
        )
    if not isinstance(table, dict) or len(table) != 1 or next(iter(table)) not in KINDS:
        raise InputError(f"{where}: give one distribution: {', '.join(KINDS)}.")
    law, spec = next(iter(table.items()))
    kind = OPTIONS[name]

    def q(v: Any, what: str) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float | str):
            raise InputError(f"{where} {law}: {what} must be a number or a quantity.")
        return parse_quantity(str(v), kind, f"{where} {law} {what}")

    if law in ("normal", "lognormal"):
        keys = ("mean", "sd") if law == "normal" else ("median", "sd_log")
        if not isinstance(spec, dict) or set(spec) != set(keys):
            raise InputError(f"{where}: {law} = {{{keys[0]} = ..., {keys[1]} = ...}}.")
        centre = q(spec[keys[0]], keys[0])
        width = q(spec[keys[1]], keys[1]) if law == "normal" else float(spec[keys[1]])
        if not (math.isfinite(width) and width > 0):
            raise InputError(f"{where}: {keys[1]} must be > 0.")
        if law == "lognormal" and not centre > 0:
            raise InputError(f"{where}: the median must be > 0.")
        return Distribution(name, law, (centre, width))
    n = 2 if law == "uniform" else 3
    if not isinstance(spec, list) or len(spec) != n:
        shape = "[low, high]" if n == 2 else "[low, mode, high]"
        raise InputError(f"{where}: {law} = {shape}.")
    vals = tuple(q(v, f"value {i + 1}") for i, v in enumerate(spec))
    if not all(a <= b for a, b in itertools.pairwise(vals)) or vals[0] == vals[-1]:
        raise InputError(f"{where}: {law} needs rising values (low < high).")
    return Distribution(name, law, vals)
