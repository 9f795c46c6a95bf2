"""Every public name is documented; every parameter of a public function is described."""

from __future__ import annotations

import inspect

import pytest

import magclamp


@pytest.mark.parametrize("name", magclamp.__all__)
def test_public_names_have_numpydoc(name):
    obj = getattr(magclamp, name)
    if name == "__version__":
        return
    doc = inspect.getdoc(obj)
    assert doc, f"{name} has no docstring"
    if inspect.isfunction(obj):
        params = [p for p in inspect.signature(obj).parameters if p not in ("self",)]
        if params:
            assert "Parameters\n----------" in doc, f"{name}: no Parameters section"
        for p in params:
            assert p in doc, f"{name}: parameter {p!r} undocumented"
        assert "Returns\n-------" in doc, f"{name}: no Returns section"
