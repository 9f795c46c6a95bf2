"""One registry of the recording formats: file suffix -> reader and writer.

A new format is one module with a ``read_*`` (and optionally a ``write_*``) function and
one line in :data:`FORMATS`; :func:`read_recording`, :func:`write_recording`, the CLI's
folder scans and the report all take the list from here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..atomic import write_atomic
from ..errors import InputError, RecordingError
from .base import Recording
from .delimited import read_csv, write_csv
from .lvm import read_lvm
from .mat import read_mat, write_mat
from .tdms import read_tdms, write_tdms
from .uff import read_uff, write_uff

__all__ = ["FORMATS", "SUFFIXES", "Format", "format_for", "read_recording", "write_recording"]

Reader = Callable[..., Recording]
Writer = Callable[[Recording, Path], bytes]


@dataclass(frozen=True)
class Format:
    """A recording format: its name, file suffixes, reader and (optional) writer."""

    name: str
    suffixes: tuple[str, ...]
    reader: Reader
    writer: Writer | None = None
    #: The reader takes ``progress=`` (a bar while it reads a long file).
    shows_progress: bool = False
    #: The reader takes ``time=``, the name of the time column or variable.
    names_time: bool = False


#: Every format magclamp reads, in the order error messages list them.
FORMATS: tuple[Format, ...] = (
    Format("CSV", (".csv",), read_csv, write_csv, shows_progress=True, names_time=True),
    Format("NI TDMS", (".tdms",), read_tdms, write_tdms),
    Format("UFF 58", (".uff", ".unv"), read_uff, write_uff),
    Format("MATLAB", (".mat",), read_mat, write_mat, names_time=True),
    Format("LabVIEW LVM", (".lvm",), read_lvm),
    # text exports (numpy.savetxt, loggers): the CSV reader, delimiter from the data
    Format("delimited text", (".txt", ".dat"), read_csv, shows_progress=True, names_time=True),
)

#: Every suffix a recording may have (lower case).
SUFFIXES: tuple[str, ...] = tuple(s for f in FORMATS for s in f.suffixes)


def format_for(path: Path) -> Format | None:
    """The format of ``path`` by its suffix, or None.

    Parameters
    ----------
    path : Path
        A file name; its suffix chooses the format.
    """
    ext = path.suffix.lower()
    return next((f for f in FORMATS if ext in f.suffixes), None)


def read_recording(
    path: Path | str,
    *,
    fs: float | None = None,
    progress: bool = False,
    time: str | None = None,
) -> Recording:
    """Read a recording, the format chosen by the file's extension.

    Parameters
    ----------
    path : Path or str
        Any suffix in :data:`SUFFIXES` (``.csv``, ``.tdms``, ``.uff``/``.unv``, ``.mat``,
        ``.lvm``).
    fs : float, optional
        Sample rate in Hz, for files without a time base.
    progress : bool
        A progress bar on stderr while a long text file is read (CSV).
    time : str, optional
        The name of the time column (CSV) or variable (MAT) when it is not ``time``.

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        The file is missing, empty, truncated, not of its declared format, has no
        channel, non-finite samples, or time that does not increase; the message names
        the file and what is wrong.
    """
    p = Path(path)
    if not p.exists():
        raise RecordingError(f"{p}: no such file.")
    if p.is_dir():
        raise RecordingError(f"{p}: is a folder, not a recording.")
    if p.stat().st_size == 0:
        raise RecordingError(f"{p}: empty file.")
    fmt = format_for(p)
    if fmt is None:
        raise RecordingError(
            f"{p}: unknown format {p.suffix.lower()!r}; expected {', '.join(SUFFIXES)}."
        )
    kw: dict[str, object] = {"fs": fs}
    if fmt.shows_progress:
        kw["progress"] = progress
    if time is not None:
        if not fmt.names_time:
            raise RecordingError(
                f"{p}: `time` names the time column of a CSV or MAT file; a {fmt.name} "
                "file carries its own time base."
            )
        kw["time"] = time
    return fmt.reader(p, **kw)


def write_recording(rec: Recording, path: Path | str) -> None:
    """Write a recording in the format of ``path``'s suffix, atomically.

    Parameters
    ----------
    rec : Recording
        What to write.
    path : Path or str
        Destination; its suffix chooses the format. Written atomically.
    """
    path = Path(path)
    fmt = format_for(path)
    if fmt is None or fmt.writer is None:
        writable = ", ".join(s for f in FORMATS if f.writer for s in f.suffixes)
        raise InputError(f"{path}: write {writable}; got {path.suffix.lower()!r}.")
    write_atomic(path, fmt.writer(rec, path))
