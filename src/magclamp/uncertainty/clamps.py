"""Clamps of one sample: an identification's estimates replaced by the sample's.

:class:`IdentifiedClamp` is the clamp ``follow --params IDENT.json --panel P`` builds,
for a sample of the identification's stiffness, damping and friction force: the page
uses it for the probability beside its verdict; the command line has its own maker of
every option (``cli._requests.ClampOfArgs``).
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .spec import IDENTIFIED

__all__ = ["IdentifiedClamp", "sampled_file"]


@dataclass(frozen=True)
class IdentifiedClamp:
    """``IdentifiedClamp(identification, panel)(values)``: the planar clamp of a sample.

    Parameters
    ----------
    identification : dict
        The JSON of ``magclamp identify --json``.
    panel : float
        Panel thickness, m (an identification names none).
    options : dict
        Further keywords of :func:`magclamp.planar.build.from_file`.
    """

    identification: dict[str, Any]
    panel: float
    options: dict[str, Any] = field(default_factory=dict)

    def __call__(self, values: dict[str, float]) -> Any:
        """The planar clamp with the sample's stiffness, damping and friction force."""
        from ..planar.build import from_file

        with sampled_file(self.identification, values) as name:
            return from_file(name, panel=self.panel, **self.options)[0]


@contextlib.contextmanager
def sampled_file(identification: dict[str, Any], values: dict[str, float]) -> Iterator[Path]:
    """The identification with a sample's estimates, as a parameter file for the while.

    Parameters
    ----------
    identification : dict
        The JSON of ``magclamp identify --json``.
    values : dict
        The sample: stiffness, damping and friction force, SI (others are ignored).
    """
    d = {k: v for k, v in identification.items()
         if k not in ("covariance", "confidence_intervals")}  # fmt: skip
    d.update({k: float(values[k]) for k in IDENTIFIED if k in values})
    fd, name = tempfile.mkstemp(prefix=f"magclamp-sample-{os.getpid()}-", suffix=".json")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(d, fh, default=str)
        yield Path(name)
    finally:
        Path(name).unlink(missing_ok=True)
