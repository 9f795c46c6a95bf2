"""What the page computes, without the page: a program, a clamp, the verdict, the feeds.

Kept apart from the widgets (:mod:`magclamp.app.page`) so that every answer the page shows
is a library call a test can make directly. Uploaded files are written into a private
temporary folder and read from there: no other file is ever opened.
"""

from __future__ import annotations

import io
import re
import tempfile
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import Cancelled, InputError
from ..toolpath.law import TimeLaw

__all__ = ["MAX_UPLOAD", "Inputs", "Session", "as_download", "error_line", "remove_folders"]

#: Every visitor's upload folder still open, for :func:`remove_folders`.
_FOLDERS: list[tempfile.TemporaryDirectory[str]] = []


def _folder() -> tempfile.TemporaryDirectory[str]:
    d = tempfile.TemporaryDirectory(prefix="magclamp-app-")
    _FOLDERS.append(d)
    return d


def remove_folders() -> None:
    """Remove every visitor's upload folder (the server's last act, whatever stops it).

    A folder is otherwise removed when its session closes or at the interpreter's exit,
    which a command that leaves with ``os._exit`` (after SIGTERM) never reaches.
    """
    while _FOLDERS:
        _FOLDERS.pop().cleanup()


#: Largest upload accepted, bytes (a 5 MB G-code program is ~150 000 lines).
MAX_UPLOAD = 5 * 2**20
EXAMPLE = "pocket.nc"


def error_line(exc: BaseException) -> str:
    """The one line the command line prints for ``exc``."""
    return "error: " + str(exc).replace("\n", " ")


@dataclass
class Inputs:
    """The page's inputs, SI.

    Attributes
    ----------
    panel : float
        Panel thickness, m.
    source : {"measured", "magnets"}
    orientation : {"above", "below", "vertical"}
        The slave on top of a horizontal panel (the default), underneath it, or on a
        vertical one.
    feed : float or None
        m/s for every cutting move; None: the program's own F words.
    time_law : TimeLaw
        The machine's limits, corners, rapid rate and sample rate.
    tolerance : float
        m.
    dialect : str
    tool, stepover : float
        A DXF outline's pocket, m.
    """

    panel: float = 2.54e-3
    source: str = "measured"
    orientation: str = "above"
    feed: float | None = None
    time_law: TimeLaw = field(default_factory=TimeLaw)
    tolerance: float = 1e-3
    dialect: str = "linuxcnc"
    tool: float = 10e-3
    stepover: float = 6e-3


@dataclass
class Session:
    """One visitor's program, parameters and last answers."""

    name: str = EXAMPLE
    data: bytes = field(default_factory=lambda: Session.example())
    params_json: bytes | None = None
    clamps: dict[tuple[Any, ...], Any] = field(default_factory=dict)
    _written: Path | None = field(default=None, init=False, repr=False)
    folder: tempfile.TemporaryDirectory[str] = field(default_factory=_folder)

    def close(self) -> None:
        """Remove the private folder of the uploads."""
        self.folder.cleanup()
        if self.folder in _FOLDERS:
            _FOLDERS.remove(self.folder)

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @staticmethod
    def example() -> bytes:
        """The example pocket program (``examples/pocket.nc``), shipped with the package."""
        return resources.files(__package__).joinpath("example_pocket.nc").read_bytes()

    def upload(self, name: str, data: bytes) -> None:
        """Take an uploaded program (refused: empty, too large, an unknown suffix)."""
        if not data:
            raise InputError(f"{Path(name).name or 'the upload'}: the file is empty.")
        if len(data) > MAX_UPLOAD:
            raise InputError(
                f"{name}: {len(data) / 2**20:.1f} MB is more than the {MAX_UPLOAD / 2**20:g} MB "
                "an upload may have."
            )
        safe = re.sub(r"[^A-Za-z0-9._-]", "_", Path(name).name) or "program.nc"
        from ..toolpath.formats import format_of

        if not Path(safe).suffix:
            safe += ".nc"  # G-code has no suffix of its own
        try:
            format_of(safe)
        except InputError as exc:
            raise InputError(str(exc).replace("unknown program type", "not a program:")) from None
        self.name, self.data = safe, data
        self._written = None

    def upload_params(self, name: str, data: bytes | None) -> None:
        """Take a parameter file of ``magclamp identify`` or ``parameters --json``."""
        if data is not None and len(data) > MAX_UPLOAD:
            raise InputError(f"{name}: too large for a parameter file.")
        self.params_json = data

    def message(self, exc: BaseException) -> str:
        """The command line's one line for ``exc``, the private folder's name left out."""
        return error_line(exc).replace(self.folder.name + "/", "")

    def _file(self) -> Path:
        """The program in the private folder, written once per upload (not per change)."""
        if self._written is None:
            p = Path(self.folder.name) / self.name
            p.write_bytes(self.data)
            self._written = p
        return self._written

    def program(self, inputs: Inputs) -> Any:
        """The program read as ``magclamp follow`` reads it."""
        from ..toolpath.formats import read_program

        p = self._file()
        dxf = p.suffix.lower() == ".dxf"
        feed = inputs.feed if inputs.feed is not None else (0.05 if dxf else None)
        return read_program(
            p,
            feed=feed,
            tool=inputs.tool if dxf else None,
            stepover=inputs.stepover if dxf else None,
            dialect=inputs.dialect,
        )

    def clamp(self, inputs: Inputs) -> Any:
        """The planar slave: from the panel, or from the uploaded parameter file.

        Kept per panel, source and file (the magnet wrench's table costs ~0.5 s), so that
        the max-feed search and a return to a panel reuse it.
        """
        key = (inputs.panel, inputs.source, inputs.orientation, self.params_json)
        if key not in self.clamps:
            if len(self.clamps) > 32:
                self.clamps.clear()
            self.clamps[key] = self._clamp(inputs)
        return self.clamps[key]

    def _clamp(self, inputs: Inputs) -> Any:
        """From the panel, or the parameter file as ``magclamp follow --params`` reads it."""
        from ..planar import PlanarParameters
        from ..planar.build import from_file

        if self.params_json is None:
            source = "magnets" if inputs.source == "magnets" else "measured"
            return PlanarParameters.for_panel(inputs.panel, source=source,  # type: ignore[arg-type]
                                              orientation=inputs.orientation)[0]  # fmt: skip
        p = Path(self.folder.name) / "parameters.json"
        p.write_bytes(self.params_json)
        try:  # a file that names its panel keeps it; an identification takes the page's
            return from_file(p, default_panel=inputs.panel)[0]
        except InputError as exc:
            raise InputError(
                f"the parameter file cannot be read: {self.message(exc).removeprefix('error: ')}"
            ) from None

    def check(self, inputs: Inputs) -> None:
        """Refuse what the command line refuses, before any work."""
        from .._validation import check_scalar

        check_scalar("tolerance", inputs.tolerance, "m", gt=0.0)
        check_scalar("panel", inputs.panel, "m", gt=0.0)
        if not isinstance(inputs.time_law, TimeLaw):
            raise InputError("`time_law` must be a TimeLaw.")
        if inputs.feed is not None:
            check_scalar("feed", inputs.feed, "m/s", gt=0.0)

    def follow(self, inputs: Inputs, progress: Any = None, cancel: Any = None) -> Any:
        """The verdict: ``follow`` on the program, judged against the tolerance.

        ``progress(done, total)`` hears of each stretch of samples; ``cancel()`` True stops
        the run (:class:`~magclamp.errors.Cancelled`). The max-feed search (ten runs more)
        is :meth:`max_feed`.
        """
        from dataclasses import replace

        from ..toolpath import follow

        self.check(inputs)
        path = self.program(inputs)
        res = follow(
            path,
            self.clamp(inputs),
            inputs.time_law,
            feed=inputs.feed if not hasattr(path, "pose") else None,
            progress=progress,
            cancel=cancel,
        )
        return replace(res, tolerance=inputs.tolerance, max_feed_note="not searched")

    def max_feed(self, inputs: Inputs, cancel: Any = None) -> tuple[float | None, str]:
        """``follow``'s max feed for the tolerance, m/s, and how it was found.

        ``cancel()`` True stops the search (:class:`~magclamp.errors.Cancelled`).
        """
        from ..toolpath import follow

        self.check(inputs)
        path = self.program(inputs)
        r = follow(path, self.clamp(inputs), inputs.time_law,
                   feed=inputs.feed if not hasattr(path, "pose") else None,
                   tolerance=inputs.tolerance, cancel=cancel)  # fmt: skip
        return r.max_feed, r.max_feed_note

    def probability(self, inputs: Inputs, samples: int = 64, cancel: Any = None) -> Any:
        """The probability of following when the parameters come from an identification.

        The identification's stiffness, damping and friction force sampled from their
        joint covariance (``follow --uncertainty`` on the uploaded file); None when no
        identification with a covariance was uploaded.
        """
        import json

        from ..uncertainty import IdentifiedClamp, Uncertainty, probability_of_following

        try:
            d = json.loads(self.params_json) if self.params_json else None
        except ValueError:
            return None
        if not isinstance(d, dict) or "covariance" not in d:
            return None
        self.check(inputs)
        unc = Uncertainty.of_identification(d, "the parameter file")
        path = self.program(inputs)
        if cancel is not None and cancel():
            raise Cancelled("the inputs changed.")
        return probability_of_following(
            path, IdentifiedClamp(d, inputs.panel), unc, inputs.time_law, inputs.tolerance,
            feed=inputs.feed if not hasattr(path, "pose") else None, samples=samples,
        )  # fmt: skip

    def optimize(self, inputs: Inputs, progress: Any = None) -> tuple[Any, bytes]:
        """``optimize`` on the program: the result and the optimized program's bytes.

        The bytes are :func:`~magclamp.toolpath.rewrite.rewrite_feeds`'s: written, read
        back and simulated once more, as ``magclamp optimize --out`` writes them.
        """
        from ..toolpath import optimize_feeds
        from ..toolpath.formats import format_of
        from ..toolpath.rewrite import rewrite_feeds

        self.check(inputs)
        path = self.program(inputs)
        if hasattr(path, "pose"):
            raise InputError(f"{self.name}: a time-stamped trajectory has no feeds to optimize.")
        res = optimize_feeds(path, self.clamp(inputs), inputs.tolerance, inputs.time_law,
                             progress=progress)  # fmt: skip
        if res.optimized is None:
            return res, b""
        fmt = format_of(self.name)
        text = "" if fmt.name == "dxf" else self.data.decode("utf-8-sig")
        out = rewrite_feeds(text, fmt.name, res, dialect=inputs.dialect, source=self.name)
        return res, out.data

    @staticmethod
    def report(res: Any, title: str) -> bytes:
        """A one-page HTML report of a verdict (figures inline, nothing fetched)."""
        from ..report.figures import follow_figure
        from ..report.html import Report

        rep = Report(f"Will it follow? {title}")
        rep.paragraph(f"Verdict: {res.verdict}. {res.verdict_reason}")
        rows = [(k, v, "") for k, v in res.as_dict().items() if not isinstance(v, dict | list)]
        rep.table("The verdict's numbers (SI).", ["quantity", "value", ""], rows, left=1)
        rep.figure(follow_figure(res, title=title), "The path coloured by the slave's error.")
        return rep.to_html().encode("utf-8")


def as_download(data: bytes) -> io.BytesIO:
    """Bytes as the file object a download widget serves."""
    return io.BytesIO(data)
