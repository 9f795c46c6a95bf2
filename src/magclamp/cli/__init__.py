"""The ``magclamp`` command line: parses, calls the library, formats. No physics here.

Exit status: 0 success, 2 bad input or usage (one line ``error: ...`` on stderr),
1 internal error. Nothing is printed on stdout when a command fails. The commands live
in :mod:`.models` and :mod:`.data`, the shared pieces in :mod:`._util`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import InputError, MagclampError
from . import app, data, design, follow, models, optimize, sweep
from ._util import Parser, UsageError, check_outputs

__all__ = ["build_parser", "main"]

EXIT_OK, EXIT_INTERNAL, EXIT_USAGE = 0, 1, 2


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``magclamp``."""
    from .. import __version__

    p = Parser(prog="magclamp", description="Motion models of magnetic master-slave clamps.")
    p.add_argument("--version", action="version", version=f"magclamp {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    models.register(sub)
    data.register(sub)
    follow.register(sub)
    optimize.register(sub)
    sweep.register(sub)
    design.register(sub)
    app.register(sub)
    return p


#: Library parameters that messages name (in backticks) and the command-line flag of each:
#: the library speaks of its parameters, the command line of its options.
FLAGS = {
    "band": "--band",
    "box": "--box",
    "channel": "--channel",
    "corner": "--corner",
    "duration": "--duration",
    "fit": "--fit",
    "fs": "--fs",
    "gap": "--gap",
    "hammer": "--hammer",
    "method": "--method",
    "mode": "--mode",
    "offset": "--offset",
    "panel": "--panel",
    "peak_force": "--peak-force",
    "resume": "--resume",
    "scheduler": "--scheduler",
    "time": "--time",
}


def in_flags(text: str) -> str:
    """``text`` with each library parameter of :data:`FLAGS` in backticks as its flag.

    The time law's parameters are named by their own flags (:class:`TimeLaw`'s fields).
    """
    from ..toolpath.law import TimeLaw

    flags = {**FLAGS, **{name: o.flag for name, o in TimeLaw.options().items()}}
    for name, flag in flags.items():
        text = text.replace(f"`{name}`", flag)
    return text


def _one_line_warning(message, category, filename, lineno, file=None, line=None):  # type: ignore[no-untyped-def]
    print(f"warning: {in_flags(str(message).splitlines()[0])}", file=sys.stderr)


def run() -> None:
    """The ``magclamp`` command: :func:`main`, then out.

    After Ctrl-C or SIGTERM the process leaves at once (its files are already removed and
    its line printed): the interpreter's own finalization of the compiled kernels takes
    about a second, and an interrupted command should stop within one.
    """
    import os

    status = main()
    if status in (EXIT_INTERRUPTED, EXIT_TERMINATED):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    raise SystemExit(status)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``magclamp``; return the exit status."""
    import warnings

    args_list = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args_list
    shown = warnings.showwarning
    if not debug:
        warnings.showwarning = _one_line_warning  # warnings as one line each, no source
    try:
        return _main(args_list, debug)
    finally:
        warnings.showwarning = shown


#: Exit status after Ctrl-C (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130


def _resume_hint(args: list[str]) -> str:
    """What to run to continue: a zarr sweep resumes, anything else starts again."""
    if args and args[0] == "sweep" and any(a.endswith(".zarr") for a in args):
        again = [a for a in args if a != "--resume"]
        return "resume with: magclamp " + " ".join([*again, "--resume"])
    return "nothing was written; run the command again to start over"


#: Exit status after SIGTERM (128 + 15).
EXIT_TERMINATED = 143


def _main(args_list: list[str], debug: bool) -> int:
    import signal
    import traceback

    from ..errors import Cancelled
    from ._work import STOP, interruptible

    try:
        args = build_parser().parse_args(args_list)
        check_outputs(args)
        with interruptible(getattr(args.func, "cooperative", False)):
            out = args.func(args)
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    except (KeyboardInterrupt, Cancelled) as exc:
        if isinstance(exc, Cancelled) and not STOP():
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        if debug:  # the traceback, and still the status of an interruption
            traceback.print_exc()
        print(f"interrupted; {_resume_hint(args_list)}", file=sys.stderr)
        return EXIT_TERMINATED if STOP.signal == signal.SIGTERM else EXIT_INTERRUPTED
    except (UsageError, MagclampError, InputError) as exc:
        if debug:  # the traceback, and still the status of bad input
            traceback.print_exc()
        msg = in_flags(str(exc).replace("\n", " "))
        print(f"error: {msg}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as exc:
        if debug:
            raise
        print(
            f"error: internal error ({type(exc).__name__}: {exc}); rerun with --debug",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    if not getattr(args, "json", False):
        status = getattr(out, "status", EXIT_OK)
        out = in_flags(out)
        if status != EXIT_OK:
            from ._util import Output

            out = Output(out, status)
    try:
        print(out)
        sys.stdout.flush()
    except BrokenPipeError:  # the reader went away (| head): end quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:  # a full disk behind a redirect
        print(f"error: cannot write the output ({exc.strerror or exc})", file=sys.stderr)
        return EXIT_INTERNAL
    return int(getattr(out, "status", EXIT_OK))
