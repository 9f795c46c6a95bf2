"""The import rules of docs/architecture.md: each floor imports only the floors below it.

Every import in every module is read with ``ast`` (those inside functions too) and
resolved to the unit it names; a unit may import its own modules, the ground floor, and
units of lower floors. The rule table is here, and docs/architecture.md shows the same.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "magclamp"

#: Floor of each unit (a subpackage, or a module of the package's top level).
FLOORS: dict[str, int] = {
    **dict.fromkeys(
        [
            "errors",
            "_lazy",
            "units",
            "_validation",
            "_grid_kernels",
            "grid",
            "motions",
            "atomic",
            "sampling",
            "curves",
            "parameters",
            "metrics",
            "paper",
            "parallel",
            "results",
            "paramfile",
        ],
        0,
    ),
    "magnets": 1,
    "recordings": 1,
    "slave": 2,
    "identification": 3,
    "planar": 3,
    "validation": 4,
    "synth": 4,
    "toolpath": 4,
    "clampfile": 4,
    "sweep": 5,
    "design": 5,
    "uncertainty": 5,
    "report": 6,
    "app": 7,
    "cli": 8,
    "__main__": 9,
}


def _unit(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "magclamp" else None


def _imports(
    module: str, source: str, is_package: bool, *, names: bool
) -> list[tuple[ast.stmt, list[str]]]:
    """Each import statement of ``source`` with the absolute names it imports.

    ``from x import a, b`` gives ``x`` (and, with ``names``, ``x.a`` and ``x.b`` too); a
    bare ``from . import a`` gives ``pkg.a``.
    """
    pkg = module.split(".") if is_package else module.split(".")[:-1]
    out: list[tuple[ast.stmt, list[str]]] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.append((node, [a.name for a in node.names]))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[: len(pkg) - node.level + 1]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module or ""
            members = [f"{stem}.{a.name}" for a in node.names]
            if node.module:
                out.append((node, [stem, *members] if names else [stem]))
            else:
                out.append((node, members))
    return out


def imported_units(module: str, source: str, is_package: bool = False) -> list[tuple[int, str]]:
    """(line, unit) for every magclamp unit that ``source`` (module ``module``) imports."""
    out = []
    for node, targets in _imports(module, source, is_package, names=False):
        for t in targets:
            u = _unit(t)
            if u is not None:
                out.append((node.lineno, u))
    return out


def violations(module: str, source: str, is_package: bool = False) -> list[str]:
    """Imports of ``module`` that break the floor rules, as readable lines."""
    own = _unit(module)
    if own is None:  # magclamp/__init__.py: the public face imports any floor
        return []
    mine = FLOORS[own]
    bad = []
    for line, u in imported_units(module, source, is_package):
        if u == own or u == "__version__":
            continue
        theirs = FLOORS.get(u)
        if theirs is None:
            bad.append(f"{module}:{line} imports {u!r}, which has no floor in FLOORS")
        elif theirs > mine or (theirs == mine and mine != 0):
            bad.append(f"{module}:{line} (floor {mine}) imports {u} (floor {theirs})")
    return bad


def _modules() -> list[tuple[str, Path, bool]]:
    out = []
    for f in sorted(SRC.rglob("*.py")):
        rel = f.relative_to(SRC.parent).with_suffix("")
        parts = list(rel.parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out.append((".".join(parts), f, is_pkg))
    return out


def test_every_unit_has_a_floor():
    units = {_unit(m) for m, _, _ in _modules()} - {None}
    assert units <= set(FLOORS), units - set(FLOORS)


@pytest.mark.parametrize("module,path,is_pkg", _modules(), ids=lambda v: str(v))
def test_module_imports_only_lower_floors(module, path, is_pkg):
    assert violations(module, path.read_text(encoding="utf-8"), is_pkg) == []


def test_the_rule_catches_a_lower_floor_importing_a_higher_one():
    # round trip of the checker itself: a kernel reaching up into the report must fail
    src = "from ..report import figures\n\ndef f():\n    from ..cli import main\n"
    bad = violations("magclamp.slave.fake", src)
    assert len(bad) == 2 and "imports report" in bad[0] and "imports cli" in bad[1]
    # and two units of one floor must not lean on each other
    assert violations("magclamp.magnets.fake", "from ..recordings import Recording\n")
    assert violations("magclamp.slave.fake", "from ..errors import InputError\n") == []


def test_architecture_doc_names_every_unit():
    doc = (SRC.parents[1] / "docs" / "architecture.md").read_text(encoding="utf-8")
    missing = [u for u in FLOORS if f"`{u}" not in doc]
    assert missing == []


def test_cli_choices_are_the_library_registries():
    # the CLI keeps its own tuple so that `magclamp --help` does not import scipy.stats;
    # it must name exactly what the library registers
    from magclamp.cli._util import METHOD_CHOICES
    from magclamp.identification.pipeline import METHOD_NAMES

    assert tuple(METHOD_CHOICES) == tuple(METHOD_NAMES)


def test_the_command_lines_name_lists_match_the_library():
    # kept as literals so that `magclamp --help` starts without the simulators
    from magclamp.cli._requests import DIALECT_NAMES
    from magclamp.cli.models import MODEL_NAMES
    from magclamp.slave import MODELS
    from magclamp.toolpath.gcode import DIALECTS

    assert tuple(DIALECTS) == DIALECT_NAMES and tuple(MODELS) == MODEL_NAMES


def test_import_magclamp_reaches_every_subpackage_lazily():
    import subprocess
    import sys

    code = (
        "import sys, magclamp; assert 'magclamp.slave' not in sys.modules; "
        "magclamp.planar.simulate_planar; magclamp.toolpath.follow; magclamp.sweep.run; "
        "magclamp.simulate; from magclamp import ClampParameters"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def _raised_strings(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, text) of the string literals inside ``raise`` statements and warnings."""
    out = []
    for node in ast.walk(tree):
        call = node.exc if isinstance(node, ast.Raise) else node
        if isinstance(node, ast.Raise) or (
            isinstance(node, ast.Call)
            and getattr(node.func, "attr", getattr(node.func, "id", "")) == "warn"
        ):
            for sub in ast.walk(call) if call is not None else []:
                if isinstance(sub, ast.Constant) and isinstance(sub.value, str):
                    out.append((sub.lineno, sub.value))
    return out


def test_library_errors_speak_of_parameters_not_flags():
    # issue 22: a Python user was told to pass --mode, --fs ...; the library names its
    # parameters (in backticks) and the command line maps them to its flags (cli.FLAGS)
    import re

    flag = re.compile(r"(?<![\w-])--[a-z][a-z-]+")
    found = []
    for path in SRC.rglob("*.py"):
        if "cli" in path.relative_to(SRC).parts:
            continue
        for line, text in _raised_strings(ast.parse(path.read_text())):
            if flag.search(text):
                found.append(f"{path.relative_to(SRC)}:{line}: {text!r}")
    assert not found, "\n".join(found)


def test_the_command_line_shows_its_flags_for_library_parameters():
    from magclamp.cli import FLAGS, in_flags

    assert in_flags("give the sample rate (`fs`).") == "give the sample rate (--fs)."
    assert (
        in_flags("`static_friction_force` must be >= 0") == "`static_friction_force` must be >= 0"
    )
    assert all(v == "--" + k.replace("_", "-") for k, v in FLAGS.items())


#: Private modules of the ground floor that every unit may use (its checker, lazy names).
SHARED_PRIVATE = ("_validation", "_lazy")


def private_imports(module: str, source: str, is_package: bool = False) -> list[str]:
    """Imports by ``module`` of another unit's private module or name (``unit._name``)."""
    own = _unit(module)
    bad = []
    for node, names in _imports(module, source, is_package, names=True):
        for name in names:
            parts = name.split(".")
            if len(parts) < 3 or parts[0] != "magclamp" or parts[1] in (own, *SHARED_PRIVATE):
                continue
            if any(p.startswith("_") and not p.startswith("__") for p in parts[2:]):
                bad.append(f"{module}:{node.lineno} imports {name}")
    return sorted(set(bad))


@pytest.mark.parametrize("module,path,is_pkg", _modules(), ids=lambda v: str(v))
def test_no_unit_imports_another_units_private_module(module, path, is_pkg):
    # issue 22: planar/wrench.py reached into magnets._pair, synth into slave._reference
    if _unit(module) is None:
        return
    assert private_imports(module, path.read_text(encoding="utf-8"), is_pkg) == []


def test_the_private_rule_catches_a_reach_into_another_unit():
    assert private_imports("magclamp.planar.fake", "from ..magnets._pair import f\n")
    assert private_imports("magclamp.planar.fake", "from ..magnets import forces\n") == []
    assert private_imports("magclamp.planar.fake", "from ._kernels import k\n") == []
    assert private_imports("magclamp.planar.fake", "from .._validation import c\n") == []


#: Functions whose length is data, not logic, and may pass the limit.
LONG_DATA = {"magclamp.paper.errata": "the list of the paper's errata, text by text"}
#: The longest a function's code (its docstring not counted) may be, outside the kernels.
MAX_FUNCTION_LINES = 80


def long_functions(module: str, source: str) -> list[str]:
    """Functions of ``source`` whose code (docstring excluded) passes the limit."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            doc = isinstance(body[0], ast.Expr) and isinstance(
                getattr(body[0], "value", None), ast.Constant
            )
            start = body[1].lineno if doc and len(body) > 1 else body[0].lineno
            lines = (node.end_lineno or start) - start + 1
            name = f"{module}.{node.name}"
            if lines > MAX_FUNCTION_LINES and name not in LONG_DATA:
                out.append(f"{name}: {lines} lines")
    return out


def test_no_function_outside_the_kernels_is_longer_than_80_lines():
    # issue 22: identify() was 165 lines, build_demo 294; the compiled kernels
    # (_kernels.py, _limit.py, _pads.py ...) are exempt: numba calls cost there
    found = []
    for module, path, _ in _modules():
        if path.name.startswith("_") and path.name not in ("__init__.py", "__main__.py"):
            if "kernel" in path.name or path.name in ("_limit.py", "_pads.py", "_pair.py"):
                continue
        found += long_functions(module, path.read_text(encoding="utf-8"))
    assert found == []


def test_the_length_rule_counts_code_not_docstrings():
    body = "\n".join(f"    x{i} = {i}" for i in range(81))
    assert long_functions("m", f'def f():\n    """Doc."""\n{body}\n') == ["m.f: 81 lines"]
    short = "\n".join(f"    x{i} = {i}" for i in range(80))
    assert long_functions("m", f'def f():\n    """Doc\n\n    more.\n    """\n{short}\n') == []


#: The modules of ``cli/`` that are commands; the others (``_util``, ``_requests``) are the
#: shared layer that turns options into the library's requests.
CLI = SRC / "cli"
COMMANDS = sorted(p.stem for p in CLI.glob("*.py") if not p.stem.startswith("_"))


def command_imports(module: str, source: str) -> list[str]:
    """Imports by the command module ``module`` of another command module."""
    bad = []
    for node, names in _imports(module, source, False, names=True):
        for name in names:
            parts = name.split(".")
            if parts[:2] == ["magclamp", "cli"] and len(parts) > 2 and parts[2] in COMMANDS:
                if parts[2] != module.rsplit(".", 1)[-1]:
                    bad.append(f"{module}:{node.lineno} imports {name}")
    return sorted(set(bad))


@pytest.mark.parametrize("name", COMMANDS)
def test_no_command_module_imports_another(name):
    # issue 31: optimize -> follow -> planar -> _util, six floors deep inside cli/
    if name == "__main__":
        return
    src = (CLI / f"{name}.py").read_text(encoding="utf-8")
    assert command_imports(f"magclamp.cli.{name}", src) == []


def test_the_command_rule_catches_a_command_importing_another():
    assert command_imports("magclamp.cli.optimize", "from .follow import program_args\n")
    assert command_imports("magclamp.cli.optimize", "from . import _requests as rq\n") == []
