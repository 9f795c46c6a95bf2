"""The search: differential evolution over mixed variables, the front, a certificate.

Every design is kept; the Pareto front of mass against margin; a certificate on a finer
panel grid.

Differential evolution (``scipy.optimize.differential_evolution`` with ``integrality``)
moves the continuous variables and the whole-numbered ones (a grade is the index of its
choice) together; each generation's designs are evaluated at once on local processes
(fork) or in this process. Every evaluation is appended to a log beside the output as it
is made, so that an interrupted search resumed with the same spec re-proposes the same
designs (the same seed) and reads them from the log instead of evaluating them again.

Infeasible designs are ranked by how far they miss (the objective plus a penalty that
grows with the shortfall), so that a spec nothing meets still ends at its closest design.

The evolution is restarted from ``restarts`` seeds (the gap between their bests is
reported); then the best is *polished*: the faces and corners of the box where the
objective is monotone in a variable (the mass grows with the magnets' diameter, height and
count: the lightest design often sits on the box's lower faces) are evaluated, and a
pattern search moves the continuous variables by shrinking steps while the design stays
feasible and improves. The reported best, and the front, are then *certified*: evaluated
again on a 4x finer grid of panels; a design that fails there is not reported as feasible.
"""

from __future__ import annotations

import hashlib
import json
import sys
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, MagclampError
from ..results import Result
from .evaluate import evaluate
from .spec import PAPER_DESIGN, DesignSpec

__all__ = ["DesignResult", "search"]

#: The certificate's panel grid is this much finer than the search's.
REFINE = 4
#: Front designs certified besides the best.
CERTIFIED_FRONT = 4
#: Variables the objective grows with (so that its best lies toward their low bounds).
MONOTONE = {"mass": ("diameter", "height", "per_set")}
#: The polish's pattern steps, as fractions of each continuous variable's range.
PATTERN_STEPS = (0.1, 0.03, 0.01)


@dataclass(frozen=True)
class DesignResult(Result):
    """Every design evaluated, the best one, the front and their certificates. SI.

    Attributes
    ----------
    spec : DesignSpec
    designs : list of dict
        Each evaluation: the variables and :func:`~.evaluate.evaluate`'s answers, and
        ``on_front``.
    best : dict or None
        The certified best feasible design (None when nothing is feasible).
    closest : dict
        The design nearest to feasible (the best one when one is).
    front : list of dict
        Feasible designs no other beats in both mass and margin.
    paper : dict
        The paper's clamp (9 + 9 N42, 12.7 mm) judged the same way.
    converged : bool
        The evolution met scipy's convergence test within its generations (every
        restart), and the polish ended with no step improving.
    converged_reason : str
        Why (scipy's message for each seed, the polish's end).
    seed_gap : float
        The spread of the restarts' best objectives over the best (0: they agree).
    designs_per_generation : int
        Designs each generation evaluated.
    """

    spec: DesignSpec
    designs: list[dict[str, Any]]
    best: dict[str, Any] | None
    closest: dict[str, Any]
    front: list[dict[str, Any]]
    paper: dict[str, Any]
    converged: bool
    notes: tuple[str, ...] = field(default=())
    converged_reason: str = ""
    seed_gap: float = float("nan")
    designs_per_generation: int = 0

    def clamp(self, design: dict[str, Any] | None = None) -> Any:
        """The clamp of ``design`` (default the best) as the file ``--clamp-out`` writes.

        Parameters
        ----------
        design : dict, optional
            One of :attr:`designs`.
        """
        from .evaluate import design_clamp

        d = self.best if design is None else design
        if d is None:
            raise InputError("no design meets every constraint: there is no best to write.")
        return design_clamp({k: d[k] for k in self.spec.variables}, self.spec)

    @property
    def feasible(self) -> int:
        """How many designs evaluated met every constraint on the search's grid."""
        return sum(bool(d["feasible"]) for d in self.designs)

    @property
    def margin(self) -> float | None:
        """The best design's certified margin (tolerance / worst error on the fine grid)."""
        return None if self.best is None else self.best["certified_margin"]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready (the keys of ``magclamp design --json``)."""
        return {
            "best": self.best,
            "closest": self.closest,
            "front": self.front,
            "feasible": self.feasible,
            "margin": self.margin,
            "evaluations": len(self.designs),
            "converged": self.converged,
            "converged_reason": self.converged_reason,
            "seed_gap": self.seed_gap,
            "designs_per_generation": self.designs_per_generation,
            "paper": self.paper,
            "notes": list(self.notes),
        }

    def to_dataframe(self) -> Any:
        """Every design evaluated, a row each: its variables and its verdict, SI."""
        import pandas as pd

        return pd.DataFrame(self.designs)

    def _draw(self, ax: Any) -> None:
        from .plotting import draw_front

        draw_front(self, ax)

    def to_dataset(self) -> Any:
        """Every design as an xarray ``Dataset`` along ``design``."""
        import xarray as xr

        keys = list(dict.fromkeys(k for d in self.designs for k in d))
        data = {}
        for k in keys:
            vals = [d.get(k) for d in self.designs]
            if all(isinstance(v, str) for v in vals):
                data[k] = ("design", np.array(vals, dtype=str))
            elif all(isinstance(v, bool | np.bool_) or v is None for v in vals):
                data[k] = ("design", np.array([bool(v) for v in vals]))
            else:
                data[k] = ("design", np.array([np.nan if v is None else float(v)
                                               for v in vals]))  # fmt: skip
        ds = xr.Dataset(data, coords={"design": np.arange(len(self.designs))})
        ds.attrs["spec"] = self.spec.text
        ds.attrs["result"] = json.dumps(self.as_dict(), default=str)
        return ds


def _objective(d: dict[str, Any], spec: DesignSpec) -> float:
    """Lower is better: the goal, and past the constraints a penalty by the shortfall."""
    if spec.objective == "mass":
        f = d["mass"]
    elif spec.objective == "attraction":
        f = d["attraction"] / 1e3
    else:
        f = -min(d["margin"], 1e3)
    if d["feasible"]:
        return float(f)
    miss = max(0.0, 1.0 - d["margin"]) + (1.0 if d["lost_coupling"] else 0.0)
    if spec.max_attraction is not None:
        miss += max(0.0, d["attraction"] / spec.max_attraction - 1.0)
    miss += max(0.0, d["static_dead_band"] / spec.tolerance - 1.0)
    return float(1e3 + 1e3 * miss + f)


def _decode(v: np.ndarray, spec: DesignSpec) -> dict[str, Any]:
    x = {k: var.value for k, var in spec.variables.items() if var.kind == "fixed"}
    for val, var in zip(v, spec.free, strict=True):
        if var.kind == "choice":
            x[var.name] = var.choices[round(val)]
        elif var.kind == "integer":
            x[var.name] = round(val)
        else:
            x[var.name] = float(val)
    return x


def _key(x: dict[str, Any], panels: list[float]) -> str:
    v = {k: (round(v, 12) if isinstance(v, float) else v) for k, v in sorted(x.items())}
    return json.dumps({**v, "_panels": [round(p, 12) for p in panels]})


_WORK: tuple[DesignSpec, Any] | None = None  # each worker's spec and program


def _init(spec: DesignSpec, program: Any) -> None:
    global _WORK
    _WORK = (spec, program)


def _one(task: tuple[dict[str, Any], list[float]]) -> dict[str, Any]:
    assert _WORK is not None
    x, panels = task
    spec, program = _WORK
    try:
        return {**x, **evaluate(x, spec, panels, program)}
    except MagclampError as exc:  # a geometry the magnet model or the slave refuses
        nan = float("nan")
        return {**x, "mass": nan, "attraction": nan, "worst_error": nan, "worst_panel": nan,
                "margin": 0.0, "lost_coupling": True, "static_dead_band": nan,
                "feasible": False, "limits": f"refused: {str(exc)[:200]}"}  # fmt: skip


def search(
    spec: DesignSpec,
    *,
    engine: str = "processes",
    workers: int = 2,
    scheduler: str | None = None,
    log: Path | str | None = None,
    progress: bool | Callable[[str], None] = False,
) -> DesignResult:
    """Search the spec's design space; polish and certify the best and the front.

    Parameters
    ----------
    spec : DesignSpec
        From :func:`~.spec.read_design_spec`.
    engine : {"processes", "serial", "dask"}
        Where designs are evaluated: local processes (fork where safe), this process, or
        Dask (a local cluster, or ``scheduler``); each generation's designs are
        independent.
    workers : int
        Processes (local ones, or a local Dask cluster's).
    scheduler : str, optional
        A Dask scheduler's address, ``tcp://host:port`` (with ``engine="dask"``).
    log : Path or str, optional
        Evaluations appended here as they are made (JSON lines); those already in it are
        read instead of evaluated again (a resumed search).
    progress : bool or callable
        One line per generation on stderr, or each generation's line handed to it.

    Returns
    -------
    DesignResult
    """
    from scipy.optimize import differential_evolution

    from ..toolpath.sources import read_path

    global _WORK
    if engine not in ("processes", "serial", "dask"):
        raise InputError(f"`engine` must be 'processes', 'serial' or 'dask'; got {engine!r}.")
    if scheduler is not None and engine != "dask":
        raise InputError("a scheduler address goes with engine 'dask'.")
    program = read_path(spec.program, feed=spec.feed, dialect=spec.dialect)
    panels = spec.panel_grid()
    logp = None if log is None else Path(log)
    cache = _read_log(logp, spec)
    designs: list[dict[str, Any]] = []
    _init(spec, program)
    with _engine(engine, workers, scheduler, spec, program) as run_many:

        def evaluate_all(
            xs: list[dict[str, Any]], grid: list[float] = panels, record: bool = True
        ) -> list[dict[str, Any]]:
            todo = [x for x in {_key(x, grid): x for x in xs}.values()
                    if _key(x, grid) not in cache]  # fmt: skip
            fresh = run_many([(x, grid) for x in todo])
            for x, d in zip(todo, fresh, strict=True):
                cache[_key(x, grid)] = d
                if logp is not None:
                    with open(logp, "a", encoding="utf-8") as fh:
                        fh.write(json.dumps({"_key": _key(x, grid), **d}, default=float) + "\n")
            out = [dict(cache[_key(x, grid)]) for x in xs]
            if record:
                designs.extend(out)
            return out

        generation = [0]

        def say(line: str) -> None:
            if callable(progress):
                progress(line)
            elif progress:
                print(f"\r{line}", end="", file=sys.stderr, flush=True)

        def mapper(_f: Any, vectors: Any) -> list[float]:
            xs = [_decode(np.asarray(v), spec) for v in vectors]
            res = evaluate_all(xs)
            n_ok = sum(d["feasible"] for d in designs)
            what = "initial population" if generation[0] == 0 else f"generation {generation[0]}"
            say(f"{what}: {len(designs)} designs, {n_ok} feasible")
            generation[0] += 1
            return [_objective(d, spec) for d in res]

        bounds, integrality = _bounds(spec)
        n_free = len(bounds)
        popsize = max(1, -(-spec.population // n_free))  # designs per generation / variables
        try:
            paper = evaluate_all([dict(PAPER_DESIGN)], record=False)[0]
            reasons, bests, ok = [], [], True
            for r in range(spec.restarts):
                generation[0] = 0
                opt = differential_evolution(
                    lambda v: 0.0, bounds, integrality=integrality, popsize=popsize,
                    maxiter=spec.generations, seed=spec.seed + r, polish=False,
                    updating="deferred", workers=mapper,
                    init="sobol" if n_free > 1 else "latinhypercube", tol=1e-3,
                )  # fmt: skip
                ok &= bool(opt.success)
                reasons.append(f"seed {spec.seed + r}: {opt.message}")
                bests.append(float(opt.fun))
            gap = (max(bests) - min(bests)) / abs(min(bests)) if min(bests) else 0.0
            still, polish_note = _polish(spec, designs, evaluate_all, say)
            if progress is True:
                print(file=sys.stderr)
            best, closest, front, notes = _certify(spec, designs, evaluate_all)
        finally:
            _WORK = None
    notes.append(f"{popsize * n_free} designs a generation (population {spec.population} "
                 f"over {n_free} free variables, rounded up), {spec.restarts} seeds.")  # fmt: skip
    reason = "; ".join([*reasons, polish_note])
    return DesignResult(spec, designs, best, closest, front, paper, ok and not still,
                        tuple(notes), reason, gap, popsize * n_free)  # fmt: skip


class _engine:
    """``run_many(tasks)``: each ``(design, panels)`` evaluated where asked."""

    def __init__(self, engine: str, workers: int, scheduler: str | None, spec: DesignSpec,
                 program: Any) -> None:  # fmt: skip
        self.engine, self.workers, self.scheduler = engine, workers, scheduler
        self.spec, self.program = spec, program
        self._stack: Any = None

    def __enter__(self) -> Callable[[list[Any]], list[dict[str, Any]]]:
        import contextlib

        self._stack = contextlib.ExitStack()
        if self.engine == "serial":
            return lambda tasks: [_one(t) for t in tasks]
        if self.engine == "processes":
            pool = self._stack.enter_context(ProcessPoolExecutor(
                max_workers=self.workers, mp_context=_context(), initializer=_init,
                initargs=(self.spec, self.program)))  # fmt: skip
            return lambda tasks: list(pool.map(_one, tasks))
        from ..parallel import dask_client

        client = self._stack.enter_context(dask_client(self.workers, self.scheduler))
        shared = client.scatter((self.spec, self.program), broadcast=True)

        def run(tasks: list[Any]) -> list[dict[str, Any]]:
            futs = client.map(_one_with, tasks, work=shared, pure=False)
            return client.gather(futs)

        return run

    def __exit__(self, *exc: object) -> None:
        self._stack.close()


def _one_with(task: tuple[dict[str, Any], list[float]], work: tuple[DesignSpec, Any]) -> dict:
    """:func:`_one` on a Dask worker (the spec and program handed with the task)."""
    _init(*work)
    return _one(task)


def _polish(spec: DesignSpec, designs: list[dict[str, Any]], evaluate_all: Any,
            say: Callable[[str], None]) -> tuple[bool, str]:  # fmt: skip
    """Polish the best feasible design; whether it was cut short, and why it ended.

    First the box's faces and corners where the objective is monotone, then a pattern
    search on the continuous variables.
    """
    feasible = [d for d in designs if d["feasible"]]
    if not feasible:
        return False, "polish: no feasible design to polish"
    names = list(spec.variables)
    best = min(feasible, key=lambda d: _objective(d, spec))
    x = {k: best[k] for k in names}
    free = {v.name: v for v in spec.free}
    # the faces and corners toward which the objective falls
    mono = [n for n in MONOTONE.get(spec.objective, ()) if n in free and free[n].kind != "choice"]
    import itertools

    corners = []
    for k in range(1, len(mono) + 1):
        for sub in itertools.combinations(mono, k):
            y = dict(x)
            for n in sub:
                y[n] = int(free[n].low) if free[n].kind == "integer" else free[n].low
            corners.append(y)
    if corners:
        for d in evaluate_all(corners):
            if d["feasible"] and _objective(d, spec) < _objective(best, spec):
                best = d
    x = {k: best[k] for k in names}
    cont = [v for v in spec.free if v.kind == "range"]
    evaluations = 0
    for frac in PATTERN_STEPS:
        improved = True
        while improved and evaluations < 20 * max(1, len(cont)):
            improved = False
            trial = []
            for v in cont:
                for sign in (-1.0, 1.0):
                    y = dict(x)
                    y[v.name] = float(min(v.high, max(v.low, x[v.name] + sign * frac
                                                      * (v.high - v.low))))  # fmt: skip
                    if y[v.name] != x[v.name]:
                        trial.append(y)
            evaluations += len(trial)
            for d in evaluate_all(trial):
                if d["feasible"] and _objective(d, spec) < _objective(best, spec) - 1e-12:
                    best, improved = d, True
            x = {k: best[k] for k in names}
        say(f"polish: step {frac:g} of the ranges, best {_objective(best, spec):.6g}")
    cut = evaluations >= 20 * max(1, len(cont))
    return cut, ("polish: stopped at its budget" if cut
                 else "polish: no pattern step improves the best")  # fmt: skip


def _read_log(logp: Path | None, spec: DesignSpec) -> dict[str, dict[str, Any]]:
    """The evaluations a log holds (a new log is begun with the spec's stamp)."""
    cache: dict[str, dict[str, Any]] = {}
    if logp is None:
        return cache
    # a log answers only the spec and program it was written for
    stamp = hashlib.sha256(spec.text.encode() + spec.program.read_bytes()).hexdigest()[:16]
    if not logp.exists():
        logp.write_text(json.dumps({"_spec": stamp}) + "\n", encoding="utf-8")
        return cache
    return _log_entries(logp, stamp)


def _log_entries(logp: Path, stamp: str) -> dict[str, dict[str, Any]]:
    """A log's evaluations; a torn last line (an interrupted write) is cut off the file."""
    raw = logp.read_bytes()
    foreign = InputError(f"{logp}: not a magclamp design log; remove it or choose another output.")
    lines = raw.split(b"\n")
    try:
        head = json.loads(lines[0])
    except ValueError:
        raise foreign from None
    if not isinstance(head, dict) or "_spec" not in head:
        raise foreign
    if head["_spec"] != stamp:
        raise InputError(
            f"{logp}: written for another spec or program; remove it or choose another output."
        )
    cache: dict[str, dict[str, Any]] = {}
    good = len(lines[0]) + 1
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            good += len(line) + 1
            continue
        try:
            d = json.loads(line)
            key = d.pop("_key")
        except (ValueError, KeyError, TypeError, AttributeError):
            if n == len(lines) or (n == len(lines) - 1 and not lines[-1]):
                break  # the last line, half written when the search was stopped
            msg = f"{logp}: line {n} is not an evaluation; the log is damaged."
            raise InputError(msg) from None
        cache[key] = d
        good += len(line) + 1
    if good < len(raw):  # cut the torn line so that the next evaluation starts a line
        with open(logp, "r+b") as fh:
            fh.truncate(good)
    return cache


def _bounds(spec: DesignSpec) -> tuple[list[tuple[float, float]], list[bool]]:
    """Differential evolution's bounds and integrality: a choice is its index."""
    bounds, integrality = [], []
    for var in spec.free:
        if var.kind == "choice":
            bounds.append((0.0, len(var.choices) - 1.0))
            integrality.append(True)
        else:
            bounds.append((var.low, var.high))
            integrality.append(var.kind == "integer")
    return bounds, integrality


def _front(feasible: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Feasible designs no other is lighter and of a larger margin than."""
    out = []
    for d in feasible:
        if not any(
            o["mass"] <= d["mass"] and o["margin"] >= d["margin"]
            and (o["mass"] < d["mass"] or o["margin"] > d["margin"])
            for o in feasible
        ):  # fmt: skip
            out.append(d)
    return sorted(out, key=lambda d: d["mass"])


def _certify(spec: DesignSpec, designs: list[dict[str, Any]], evaluate_all: Any) -> tuple:
    """The best certified design, the closest, the front, and what was found on the way."""
    names = list(spec.variables)
    coarse = spec.panel_grid()
    unique = {_key({k: d[k] for k in names}, coarse): d for d in designs}
    ranked = sorted(unique.values(), key=lambda d: _objective(d, spec))
    feasible = [d for d in ranked if d["feasible"]]
    fine = spec.panel_grid(REFINE)
    notes = []
    front = _front(feasible)
    best = None
    checks = feasible[: 1 + CERTIFIED_FRONT] + [d for d in front if d not in feasible[:5]]
    agains = evaluate_all([{k: d[k] for k in names} for d in checks], fine, False)
    for d, again in zip(checks, agains, strict=True):
        d["certified"] = bool(again["feasible"])
        d["certified_margin"] = again["margin"]
        d["certified_panels"] = len(fine)
        if not again["feasible"]:
            notes.append(f"a design feasible on the search's panels fails on the {len(fine)}-"
                         f"panel grid ({again['limits']}); not reported as feasible.")  # fmt: skip
            d["feasible"] = False
        elif best is None:
            best = d
    front = [d for d in front if d.get("certified", True) and d["feasible"]]
    on = {id(d) for d in front}
    for d in designs:
        d["on_front"] = id(d) in on
    closest = best if best is not None else (ranked[0] if ranked else {})
    if best is None:
        notes.append(
            "no design meets every constraint; the closest misses by: "
            f"{closest.get('limits', 'nothing evaluated')}."
        )
    return best, closest, front, notes


def _context() -> Any:
    import multiprocessing as mp

    from ..parallel import start_method

    return mp.get_context(start_method())
