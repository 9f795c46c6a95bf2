"""Lazy public names: a package's attributes imported from their modules on first use.

PEP 562 (module ``__getattr__``): ``import magclamp`` stays cheap (the command line's
one-line commands start in well under a second) while ``magclamp.simulate`` or
``magclamp.planar`` work as attributes.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def attach(
    package: str, names: dict[str, str], submodules: tuple[str, ...] = ()
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    names : dict
        Public name -> the module (relative to the package) that defines it.
    submodules : tuple of str
        Subpackages reachable as attributes (``magclamp.planar``).
    """

    def __getattr__(name: str) -> Any:
        if name in names:
            value = getattr(importlib.import_module(names[name], package), name)
        elif name in submodules:
            value = importlib.import_module(f".{name}", package)
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        globals_ = importlib.import_module(package).__dict__
        globals_[name] = value  # the next look-up is a plain attribute
        return value

    def __dir__() -> list[str]:
        return sorted({*names, *submodules, *importlib.import_module(package).__dict__})

    return __getattr__, __dir__
