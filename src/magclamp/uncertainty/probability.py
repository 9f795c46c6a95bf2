"""The probability that a program is followed, by sampling the uncertain clamp.

Plain Monte Carlo: the max-error-against-parameter map of stick-slip is kinked (a stop
more or less changes it in steps), which polynomial surrogates fit poorly, and each
sample is one whole-program ``follow`` run on the compiled kernel. The samples run on
the engines of :func:`magclamp.parallel.run_tasks` in rounds; the adaptive default stops
when the probability's 95 % interval is narrower than :data:`WIDTH`, or lies wholly on
one side of the requested confidence, or the sample budget is spent.

The probability is the Jeffreys estimate ``(k + 1/2) / (n + 1)`` of ``k`` follows in
``n`` samples, with its equal-tailed 95 % interval (the Beta(k + 1/2, n - k + 1/2)
quantiles): never 0 or 1 from a finite sample, and an interval that holds the truth at
close to its stated rate (Brown, Cai & DasGupta 2001).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ..results import Result, Summary
from .spec import Uncertainty

__all__ = [
    "WIDTH",
    "FollowingProbability",
    "jeffreys",
    "predictive_quantiles",
    "probability_of_following",
]

#: The adaptive default stops once the 95 % interval of the probability is this narrow.
WIDTH = 0.02
#: Samples per round of the adaptive default, and at most in all.
ROUND = 64
MAX_SAMPLES = 2000


def jeffreys(k: int, n: int, level: float = 0.95) -> tuple[float, tuple[float, float]]:
    """The Jeffreys estimate of a probability from ``k`` successes in ``n`` and its interval.

    Parameters
    ----------
    k, n : int
    level : float
        The interval's coverage.

    Examples
    --------
    >>> p, (lo, hi) = jeffreys(0, 200)
    >>> round(p, 5), lo, round(hi, 4)
    (0.00249, 0.0, 0.0125)
    """
    from scipy import stats

    a, b = k + 0.5, n - k + 0.5
    lo = 0.0 if k == 0 else float(stats.beta.ppf((1 - level) / 2, a, b))
    hi = 1.0 if k == n else float(stats.beta.ppf((1 + level) / 2, a, b))
    return a / (n + 1), (lo, hi)


@dataclass(frozen=True)
class FollowingProbability(Result):
    """How likely a program is followed, given what is uncertain about the clamp.

    Attributes
    ----------
    probability : float
        Of following: within the tolerance and never losing the coupling (the point
        verdict's rule, sample by sample); the Jeffreys estimate.
    probability_interval : (float, float)
        Its 95 % interval from the sampling error.
    samples, follows : int
        Samples run, and how many followed.
    max_error_quantiles : dict
        The max error's 5, 50 and 95 % quantiles over the samples, m (keys "5", "50", "95"),
        as :func:`predictive_quantiles`: the next run's max error lies between "5" and
        "95" with probability 0.9.
    influence : list of dict
        Each uncertain input with the Spearman rank correlation of its draws with the max
        error and its share of the squared correlations, largest first.
    tolerance : float
        m.
    confidence : float or None
        The probability asked for, if any; ``meets`` says whether the interval's lower end
        reaches it.
    stopped : str
        Why the sampling stopped.
    max_errors, outcomes : ndarray
        Each sample's max error (m) and whether it followed.
    values : dict
        Each input's draws, SI.
    """

    probability: float
    probability_interval: tuple[float, float]
    samples: int
    follows: int
    max_error_quantiles: dict[str, float]
    influence: list[dict[str, Any]]
    tolerance: float
    confidence: float | None
    stopped: str
    max_errors: NDArray[np.float64] = field(repr=False)
    outcomes: NDArray[np.bool_] = field(repr=False)
    values: dict[str, NDArray[np.float64]] = field(repr=False)
    source: str = ""

    @property
    def meets(self) -> bool | None:
        """Whether the interval's lower end is at least the confidence asked (None: none)."""
        if self.confidence is None:
            return None
        return self.probability_interval[0] >= self.confidence

    def as_dict(self) -> dict[str, Any]:
        """The JSON keys of ``follow --uncertainty`` (SI)."""
        return {
            "probability": self.probability,
            "probability_interval": list(self.probability_interval),
            "samples": self.samples,
            "follows": self.follows,
            "max_error_quantiles": dict(self.max_error_quantiles),
            "influence": [dict(x) for x in self.influence],
            "tolerance": self.tolerance,
            "confidence": self.confidence,
            "meets_confidence": self.meets,
            "stopped": self.stopped,
            "uncertainty": self.source,
        }

    def summary(self) -> Summary:
        """The probability, its interval, the quantiles and the leading input, as text."""
        d = self.as_dict()
        lo, hi = self.probability_interval
        q = self.max_error_quantiles
        lines = [
            f"probability of following: {self.probability:.3f} (95 % interval {lo:.3f} .. "
            f"{hi:.3f}; {self.follows} of {self.samples} samples within "
            f"{self.tolerance * 1e3:.4g} mm)",
            f"max error over the samples: 5 % {q['5'] * 1e3:.4f}, 50 % {q['50'] * 1e3:.4f}, "
            f"95 % {q['95'] * 1e3:.4f} mm",
        ]
        if self.influence:
            top = self.influence[0]
            lines.append(
                f"most influential: {top['input']} (rank correlation "
                f"{top['rank_correlation']:+.2f} with the max error)"
            )
        if self.confidence is not None:
            said = "meets" if self.meets else "does not show"
            lines.append(f"{said} the {self.confidence:.0%} asked for; {self.stopped}")
        else:
            lines.append(self.stopped)
        return Summary(d, title="FollowingProbability", text="\n".join(lines))

    def _columns(self) -> dict[str, Any]:
        return {**self.values, "max_error": self.max_errors, "follows": self.outcomes}

    def _draw(self, ax: Any) -> None:
        ax.hist(self.max_errors * 1e3, bins=30, color="0.6")
        ax.axvline(self.tolerance * 1e3, color="crimson", ls=":", label="tolerance")
        ax.set_xlabel("max error (mm)")
        ax.set_ylabel("samples")
        ax.legend()


def _influence(
    values: dict[str, NDArray[np.float64]], err: NDArray[np.float64]
) -> list[dict[str, Any]]:
    from scipy import stats

    corr: dict[str, float] = {}
    for name, v in values.items():
        r = 0.0 if np.ptp(v) == 0 or np.ptp(err) == 0 else float(stats.spearmanr(v, err).statistic)
        corr[name] = r if math.isfinite(r) else 0.0
    total = sum(r * r for r in corr.values())
    rows = [{"input": k, "rank_correlation": r, "share": r * r / total if total > 0 else 0.0}
            for k, r in corr.items()]  # fmt: skip
    return sorted(rows, key=lambda x: -abs(float(x["rank_correlation"])))


@dataclass(frozen=True)
class _Task:
    """A block of samples for one worker: the clamp maker and the program."""

    make_clamp: Callable[[dict[str, float]], Any]
    path: Any
    law: Any
    feed: float | None
    tolerance: float
    tolerance_on: str
    rows: list[dict[str, float]]


def _run_block(task: _Task) -> list[tuple[float, bool]]:
    """Follow the program once per sample of the block: (max error, followed)."""
    from ..toolpath import follow

    out = []
    for values in task.rows:
        res = follow(task.path, task.make_clamp(values), task.law, feed=task.feed,
                     tolerance_on=task.tolerance_on)  # fmt: skip
        res = replace(res, tolerance=task.tolerance)
        out.append((float(res.max_error), res.verdict == "follows"))
    return out


def predictive_quantiles(values: ArrayLike, levels: tuple[float, ...]) -> NDArray[np.float64]:
    """Quantiles of a sample read as the law of the next draw (Hyndman & Fan's type 6).

    Parameters
    ----------
    values : array_like
        The sample (e.g. the max errors of the sampled clamps).
    levels : tuple of float
        Levels in (0, 1).

    Returns
    -------
    ndarray
        The order statistic at rank ``level * (n + 1)``, interpolated: a new draw of the
        same law falls below it with probability ``level`` whatever ``n`` (the ranks of
        ``n + 1`` exchangeable draws are uniform). numpy's default (rank
        ``level * (n - 1) + 1``) makes a 5-95 % interval of 32 samples hold the next draw
        with probability 0.845, not 0.90.

    Examples
    --------
    >>> from magclamp.uncertainty.probability import predictive_quantiles
    >>> predictive_quantiles(range(1, 20), (0.05, 0.95)).tolist()
    [1.0, 19.0]
    """
    return np.asarray(np.quantile(np.asarray(values, dtype=float), levels, method="weibull"))


def probability_of_following(
    path: Any,
    make_clamp: Callable[[dict[str, float]], Any],
    uncertainty: Uncertainty,
    law: Any,
    tolerance: float,
    *,
    feed: float | None = None,
    tolerance_on: str = "cutting",
    samples: int | None = None,
    confidence: float | None = None,
    engine: str = "serial",
    workers: int = 2,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> FollowingProbability:
    """The probability that ``path`` is followed within ``tolerance``.

    Parameters
    ----------
    path : Toolpath or Trajectory
        The program.
    make_clamp : callable
        ``make_clamp(values)``: the clamp of one sample (a dict of each uncertain input's
        value, SI); module-level (picklable) for the ``processes`` and ``dask`` engines.
    uncertainty : Uncertainty
    law : TimeLaw
    tolerance : float
        m.
    feed : float, optional
        m/s for every cutting move.
    tolerance_on : str
        As :func:`~magclamp.toolpath.follow`.
    samples : int, optional
        Exactly this many; default adaptive (see the module's notes).
    confidence : float, optional
        The probability a decision needs (0-1): the adaptive default stops once the
        interval lies wholly above or below it.
    engine : {"serial", "processes", "dask"}
    workers : int
    seed : int
        The draws' seed: the same seed gives the same samples and answer.
    progress : callable, optional
        ``progress(done, planned)`` after each round.
    """
    from .._validation import check_scalar
    from ..parallel import run_tasks

    tol = check_scalar("tolerance", tolerance, "m", gt=0.0)
    if samples is not None and not (isinstance(samples, int) and 2 <= samples <= 100_000):
        raise InputError(f"`samples` must be a whole number 2-100000; got {samples!r}.")
    if confidence is not None:
        check_scalar("confidence", confidence, "", gt=0.0, le=1.0)
    budget = samples if samples is not None else MAX_SAMPLES
    draws = uncertainty.sample(budget, seed)
    names = list(draws)
    rows = [{k: float(draws[k][i]) for k in names} for i in range(budget)]
    errs: list[float] = []
    oks: list[bool] = []
    stopped = f"{budget} samples, as asked" if samples is not None else ""
    while len(errs) < budget:
        n0 = len(errs)
        step = budget - n0 if samples is not None else min(ROUND * (1 + n0 // 256), budget - n0)
        chunk = rows[n0 : n0 + step]
        per = max(1, math.ceil(len(chunk) / (2 * max(workers, 1))))
        tasks = [_Task(make_clamp, path, law, feed, tol, tolerance_on, chunk[i : i + per])
                 for i in range(0, len(chunk), per)]  # fmt: skip
        for block in run_tasks(_run_block, tasks, engine=engine, workers=workers):
            for e, ok in block:
                errs.append(e)
                oks.append(ok)
        if progress is not None:
            progress(len(errs), budget)
        if samples is None:
            _, (lo, hi) = jeffreys(sum(oks), len(errs))
            if hi - lo < WIDTH:
                stopped = f"stopped at {len(errs)} samples: the interval is narrower than {WIDTH}"
                break
            if confidence is not None and (lo >= confidence or hi < confidence):
                side = "above" if lo >= confidence else "below"
                stopped = (
                    f"stopped at {len(errs)} samples: the interval lies wholly {side} "
                    f"{confidence:.3g}"
                )
                break
    if not stopped:
        stopped = (
            f"stopped at the budget of {budget} samples (the interval is still wider than {WIDTH})"
        )
    n = len(errs)
    err = np.array(errs)
    ok_arr = np.array(oks, dtype=bool)
    values = {k: draws[k][:n] for k in names}
    p, iv = jeffreys(int(ok_arr.sum()), n)
    qs = predictive_quantiles(err, (0.05, 0.5, 0.95))
    return FollowingProbability(
        probability=p,
        probability_interval=iv,
        samples=n,
        follows=int(ok_arr.sum()),
        max_error_quantiles={"5": float(qs[0]), "50": float(qs[1]), "95": float(qs[2])},
        influence=_influence(values, err),
        tolerance=tol,
        confidence=confidence,
        stopped=stopped,
        max_errors=err,
        outcomes=ok_arr,
        values=values,
        source=uncertainty.source,
    )
