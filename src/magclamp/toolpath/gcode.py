"""A small G-code interpreter for the 2.5-D subset CAM systems emit (RS274/NGC).

Written here because no Python parser fits (planar notes, section 5: gcodeparser drops
modal continuation lines, pygcode is GPL and unmaintained). Understood: G0/G1/G2/G3
(I, J or R; G17 only; a zero K accepted), G20/G21, G90/G91, G90.1/G91.1, modal F (units
per minute), G4 dwells, modal continuation lines (``X10 Y5`` alone), N words, ``( )`` and
``;`` comments, ``%`` tape markers, several words per line. Z-only moves become time in
place; M, S, T words, tool length and work offsets are ignored with a note. Everything
else is refused with the file, the line and the feature's name.

Dialects (:data:`DIALECTS`) differ in the program number (``O1001`` alone on a line, the
first line of a Fanuc-style program, is noted and passed over in the fanuc, mach3 and
uccnc dialects; an O word is a subroutine to LinuxCNC and refused) and in the dwell's
unit: ``G4 P`` is seconds in LinuxCNC
and grbl, milliseconds in Fanuc-style controls, Mach3/UCCNC and Marlin (``G4 X`` is
seconds in Fanuc's, ``G4 S`` in Marlin's).

Arcs are checked as grbl checks them: the radius to the end point may differ from the
radius to the start by at most 0.005 mm or 0.1 % of the radius, whichever is larger;
within that, the arc runs from its start radius to its end radius as LinuxCNC's does (the
centre from the start, the radius blended along the sweep), so it ends where programmed.
With absolute arc centres (G90.1) both I and J are required: LinuxCNC reads a missing one
as 0, an incremental reading would take the start's coordinate; neither is safe to guess.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from .._validation import read_text
from ..errors import InputError
from .geometry import Arc, Dwell, Line, Move, Toolpath

__all__ = ["DIALECTS", "parse_gcode", "read_gcode"]

#: Controls whose G-code differs for the slave's motion: the dwell word and its unit (s).
DIALECTS: dict[str, dict[str, float]] = {
    "linuxcnc": {"P": 1.0},
    "grbl": {"P": 1.0},
    "fanuc": {"P": 1e-3, "X": 1.0},
    "mach3": {"P": 1e-3},
    "uccnc": {"P": 1e-3},
    "marlin": {"P": 1e-3, "S": 1.0},
}

_WORD = re.compile(r"([A-Za-z])\s*([-+]?(?:\d+\.?\d*|\.\d+))")
_COMMENT = re.compile(r"\([^)]*\)")
_OWORD = re.compile(r"^\s*(?:[Nn]\s*\d+\s*)?[Oo]\s*[\d<]")
#: A Fanuc-style program number: ``O1001`` alone on its line (not a subroutine call).
_PROGRAM_NUMBER = re.compile(r"^\s*[Oo]\s*\d+\s*$")
#: Dialects whose programs open with a program number.
_PROGRAM_NUMBERS = ("fanuc", "mach3", "uccnc")
#: G codes that change nothing for the slave's in-plane motion (noted, then ignored).
_IGNORED_G = {
    "G40": "cutter compensation off",
    "G43": "tool length offset",
    "G49": "tool length offset cancelled",
    "G54": "work offset",
    "G55": "work offset",
    "G56": "work offset",
    "G57": "work offset",
    "G58": "work offset",
    "G59": "work offset",
    "G61": "exact-stop mode (corners follow the time law's `corner`)",
    "G64": "path blending (corners follow the time law's `corner`)",
    "G80": "canned cycle cancelled",
    "G94": "feed per minute",
    "G98": "canned-cycle return level",
    "G99": "canned-cycle return level",
}
_REFUSED_G = {
    "G18": "arcs in the XZ plane (G18) are not supported: G17 only",
    "G19": "arcs in the YZ plane (G19) are not supported: G17 only",
    "G41": "cutter compensation (G41) is not supported: post-process the path with it",
    "G42": "cutter compensation (G42) is not supported: post-process the path with it",
    "G93": "inverse-time feed (G93) is not supported",
    "G95": "feed per revolution (G95) is not supported",
    "G28": "a return to home (G28) has no position in the program",
    "G81": "canned cycles (G81-G89) are not supported",
    "G15": "polar coordinates (G15/G16) are not supported",
    "G16": "polar coordinates (G15/G16) are not supported",
    "G68": "coordinate rotation (G68) is not supported",
    "G51": "scaling (G51) is not supported",
    "G10": "setting offsets in the program (G10) is not supported",
    "G52": "a local coordinate shift (G52) is not supported",
    "G92": "a coordinate shift (G92) is not supported",
    "G65": "macro calls (G65) are not supported",
    "G33": "threading (G33) is not supported",
}
#: Words and characters that name a feature rather than a value.
_FEATURES = {
    "O": "O-word subroutines and control flow are not supported",
    "#": "parameters and expressions (#, [ ]) are not supported",
    "[": "parameters and expressions (#, [ ]) are not supported",
    "A": "rotary axes (A, B, C) are not supported",
    "B": "rotary axes (A, B, C) are not supported",
    "C": "rotary axes (A, B, C) are not supported",
    "U": "secondary axes (U, V, W) are not supported",
    "V": "secondary axes (U, V, W) are not supported",
    "W": "secondary axes (U, V, W) are not supported",
    "L": "L words (loops, G10 data) are not supported",
    "Q": "Q words (peck depths, cycles) are not supported",
}
#: grbl's arc end-point tolerance: 0.005 mm, or 0.1 % of the radius.
ARC_TOL_ABS = 0.005e-3
ARC_TOL_REL = 1e-3


def read_gcode(path: Path | str, *, dialect: str = "linuxcnc") -> Toolpath:
    """Read a G-code file into a :class:`Toolpath` (SI); errors name the file and line.

    Parameters
    ----------
    path : Path or str
        The program (UTF-8 text).
    dialect : str
        The control it was written for (:data:`DIALECTS`), default LinuxCNC.
    """
    text = read_text(path, "G-code text", folder="a program")
    return parse_gcode(text, source=str(Path(path)), dialect=dialect)


def _fmt(code: str, value: float) -> str:
    return f"{code}{value:g}" if value != int(value) else f"{code}{int(value)}"


def parse_gcode(text: str, *, source: str = "<string>", dialect: str = "linuxcnc") -> Toolpath:
    r"""Interpret G-code text into a :class:`Toolpath`.

    Parameters
    ----------
    text : str
        The program.
    source : str
        Name used in messages.
    dialect : str
        The control it was written for (:data:`DIALECTS`): the dwell's word and unit.

    Returns
    -------
    Toolpath
        Moves in m and m/s, each with its line number; ``notes`` lists what was ignored.

    Raises
    ------
    InputError
        ``source:line: what`` for words it cannot read, unsupported codes, arcs that do not
        close, moves before a feed is set, a feed of zero, or a program with no move.

    Examples
    --------
    >>> tp = parse_gcode("G21 G90 G17\nG1 X10 Y0 F600\nG3 X10 Y10 I0 J5\nG1 X0\nY0")
    >>> [type(m).__name__ for m in tp], round(tp.length * 1e3, 4)  # 10 + 5 pi + 10 + 10
    (['Line', 'Arc', 'Line', 'Line'], 45.708)
    """
    if dialect not in DIALECTS:
        raise InputError(f"`dialect` must be one of {', '.join(DIALECTS)}; got {dialect!r}.")
    run = _Interpreter(source, dialect)
    for n, raw in enumerate(text.splitlines(), start=1):
        run.line(n, raw)
    if not run.moves:
        raise InputError(f"{source}: an empty program (no move).")
    return Toolpath(tuple(run.moves), source, tuple(run.notes), dialect)


class _Interpreter:
    """The modal state of a G-code program, advanced one line at a time."""

    def __init__(self, source: str, dialect: str) -> None:
        self.source, self.dialect = source, dialect
        self.dwell_words = DIALECTS[dialect]
        self.scale = 1e-3  # G21 (mm) by default
        self.absolute = True
        self.arc_absolute = False
        self.motion: int | None = None
        self.feed: float | None = None  # m/s
        self.x = self.y = self.z = 0.0
        self.moves: list[Move] = []
        self.notes: list[str] = []
        self.noted: set[str] = set()

    def fail(self, n: int, what: str) -> InputError:
        return InputError(f"{self.source}:{n}: {what}")

    def note(self, n: int, key: str, what: str) -> None:
        if key not in self.noted:
            self.noted.add(key)
            self.notes.append(f"line {n}: {key} ignored ({what})")

    def line(self, n: int, raw: str) -> None:
        """Interpret line ``n``: its modal codes, a dwell or a move."""
        words = self.words(n, raw)
        if words is None:
            return
        values, new_motion, dwell = self.codes(n, words)
        if "F" in values:
            if not values["F"] > 0:
                raise self.fail(n, f"a feed of {values['F']:g} is not > 0")
            self.feed = values["F"] * self.scale / 60.0
        if dwell:
            self.dwell(n, values)
            return
        if "P" in values:
            raise self.fail(n, "P outside a G4 dwell is not supported")
        if "K" in values:
            if values["K"] != 0.0:
                raise self.fail(
                    n,
                    f"K{values['K']:g}: an arc centre offset along Z is not supported on G17 "
                    "(XY) arcs; a zero K, as CAM posts emit, is accepted",
                )
            values.pop("K")
        if new_motion is not None:
            self.motion = new_motion
        if any(k in values for k in "XYZIJR"):  # else modal settings only
            self.move(n, values)

    def words(self, n: int, raw: str) -> list[tuple[str, float]] | None:
        """The line's words (letter, value), comments removed; None for no words."""
        line = _COMMENT.sub(" ", raw).split(";", 1)[0].strip()
        if "(" in line or ")" in line:
            raise self.fail(n, "unbalanced parenthesis in a comment")
        for ch in ("#", "["):
            if ch in line:
                raise self.fail(n, _FEATURES[ch])
        if self.dialect in _PROGRAM_NUMBERS and _PROGRAM_NUMBER.match(line):
            self.note(n, "O", "the program number")
            return None
        if _OWORD.match(line):
            raise self.fail(n, _FEATURES["O"])
        if not line or line == "%":
            return None
        words: list[tuple[str, float]] = []
        pos = 0
        for m in _WORD.finditer(line):
            if line[pos : m.start()].strip():
                raise self.fail(n, f"cannot read {line[pos : m.start()].strip()!r}")
            value = float(m.group(2))
            if not math.isfinite(value):  # 400 digits: a float of infinity
                raise self.fail(
                    n, f"{m.group(1).upper()}{m.group(2)[:12]}...: not a finite number"
                )
            words.append((m.group(1).upper(), value))
            pos = m.end()
        if line[pos:].strip():
            raise self.fail(n, f"cannot read {line[pos:].strip()!r}")
        return words

    def codes(
        self, n: int, words: list[tuple[str, float]]
    ) -> tuple[dict[str, float], int | None, bool]:
        """Apply the line's G codes; its axis and parameter words, motion code, dwell."""
        values: dict[str, float] = {}
        new_motion: int | None = None
        dwell = False
        s_dwell = "S" in self.dwell_words and any(
            lt == "G" and _fmt("G", v) == "G4" for lt, v in words
        )
        for letter, v in words:
            if letter == "G":
                code = _fmt("G", v)
                if code in ("G0", "G1", "G2", "G3"):
                    if new_motion is not None:
                        raise self.fail(n, "two motion codes on one line")
                    new_motion = int(v)
                elif code == "G4":
                    dwell = True
                else:
                    self.modal(n, code, v)
            elif letter == "M":
                self.note(n, _fmt("M", v), "machine function")
            elif letter in ("T", "H", "D") or (letter == "S" and not s_dwell):
                self.note(n, letter, "spindle, tool and offset words")
            elif letter == "N":
                continue
            elif letter in "XYZIJKRFP" or letter == "S":
                if letter in values:
                    raise self.fail(n, f"{letter} given twice")
                values[letter] = v
            elif letter in _FEATURES:
                raise self.fail(n, _FEATURES[letter])
            else:
                raise self.fail(n, f"word {letter}{v:g} is not supported")
        return values, new_motion, dwell

    def modal(self, n: int, code: str, v: float) -> None:
        """A G code that sets a mode (units, distance modes), is ignored, or is refused."""
        if code == "G17":
            pass
        elif code in ("G20", "G21"):
            self.scale = 25.4e-3 if code == "G20" else 1e-3
        elif code in ("G90", "G91"):
            self.absolute = code == "G90"
        elif code in ("G90.1", "G91.1"):
            self.arc_absolute = code == "G90.1"
        elif code in _IGNORED_G:
            self.note(n, code, _IGNORED_G[code])
        elif code in _REFUSED_G or (81 <= v <= 89):
            raise self.fail(n, _REFUSED_G.get(code, _REFUSED_G["G81"]))
        else:
            raise self.fail(n, f"{code} is not supported")

    def dwell(self, n: int, values: dict[str, float]) -> None:
        """G4: the dwell's one word, in the dialect's unit."""
        given = [w for w in self.dwell_words if w in values]
        if len(given) != 1 or values[given[0]] < 0:
            words_s = " or ".join(
                f"{w} ({'seconds' if u == 1.0 else 'milliseconds'})"
                for w, u in self.dwell_words.items()
            )
            raise self.fail(n, f"G4 needs one of {words_s} >= 0 in the {self.dialect} dialect")
        self.moves.append(
            Dwell((self.x, self.y), values[given[0]] * self.dwell_words[given[0]], n)
        )

    def move(self, n: int, values: dict[str, float]) -> None:
        """A straight move or an arc from the current point, in the modal motion."""
        motion, feed, x, y, z = self.motion, self.feed, self.x, self.y, self.z
        if motion is None:
            raise self.fail(n, "a move before any G0/G1/G2/G3")
        nx, ny, nz = (
            _target(values, k, c, self.scale, self.absolute)
            for k, c in zip("XYZ", (x, y, z), strict=True)
        )
        if motion in (0, 1):
            if any(k in values for k in "IJR"):
                raise self.fail(n, "I, J or R on a straight move")
            f = None if motion == 0 else feed
            if motion == 1 and f is None:
                raise self.fail(n, "G1 before any feed F")
            if (nx, ny) == (x, y):
                if nz != z:
                    self.moves.append(Dwell((x, y), 0.0, n, nz - z, f))
            else:
                self.moves.append(Line((x, y), (nx, ny), f, n, nz - z))
        else:
            if feed is None:
                raise self.fail(n, f"G{motion} before any feed F")
            start, end = (x, y), (nx, ny)
            sc, arc_abs = self.scale, self.arc_absolute
            arc = _arc(motion, start, end, values, sc, arc_abs, feed, n, nz - z, self.fail)
            self.moves.append(arc)
        self.x, self.y, self.z = nx, ny, nz


def _target(values: dict[str, float], k: str, cur: float, scale: float, absolute: bool) -> float:
    """The axis ``k`` after the move: programmed (absolute or incremental) or unchanged."""
    if k not in values:
        return cur
    return values[k] * scale if absolute else cur + values[k] * scale


def _arc(motion, start, end, values, scale, arc_absolute, feed, n, dz, fail):  # type: ignore[no-untyped-def]
    ccw = motion == 3
    sx, sy = start
    ex, ey = end
    if "R" in values:
        if "I" in values or "J" in values:
            raise fail(n, "an arc with both R and I/J")
        r = values["R"] * scale
        dx, dy = ex - sx, ey - sy
        d = math.hypot(dx, dy)
        if d == 0:
            raise fail(n, "an R arc needs an end point other than its start")
        if abs(r) < d / 2 * (1 - 1e-9):
            raise fail(n, f"R{values['R']:g} is shorter than half the chord ({d / 2 / scale:g})")
        h = math.sqrt(max(r * r - d * d / 4, 0.0))
        # centre to the left of the chord for a CCW arc < 180 deg (negative R: > 180)
        side = (1.0 if ccw else -1.0) * (1.0 if r > 0 else -1.0)
        cx = sx + dx / 2 - side * h * dy / d
        cy = sy + dy / 2 + side * h * dx / d
    else:
        if "I" not in values and "J" not in values:
            raise fail(n, f"G{motion} needs I/J or R")
        i, j = values.get("I", 0.0) * scale, values.get("J", 0.0) * scale
        if arc_absolute:
            if "I" not in values or "J" not in values:
                raise fail(
                    n,
                    "G90.1 (absolute arc centres) needs both I and J: a missing one is 0 to "
                    "LinuxCNC and the start's coordinate to others",
                )
            cx, cy = i, j
        else:
            cx, cy = sx + i, sy + j
    r0 = math.hypot(sx - cx, sy - cy)
    r1 = math.hypot(ex - cx, ey - cy)
    if r0 == 0:
        raise fail(n, "an arc of zero radius")
    if abs(r0 - r1) > max(ARC_TOL_ABS, ARC_TOL_REL * r0):
        raise fail(
            n,
            f"the arc does not close: radius {r0 / scale:.6g} to the start, "
            f"{r1 / scale:.6g} to the end",
        )
    a0 = math.atan2(sy - cy, sx - cx)
    a1 = math.atan2(ey - cy, ex - cx)
    sweep = a1 - a0
    if ccw:
        while sweep <= 1e-12:
            sweep += 2 * math.pi
    else:
        while sweep >= -1e-12:
            sweep -= 2 * math.pi
    return Arc((sx, sy), (ex, ey), (cx, cy), sweep, feed, n, dz)
