"""``magclamp app``: serve the page on this machine."""

from __future__ import annotations

import argparse
import signal
import sys
from typing import Any

from ..errors import InputError
from ._util import Parser


def cmd_app(a: argparse.Namespace) -> str:
    """Run ``magclamp app`` until Ctrl-C."""
    from ..app import serve, work
    from ..app.session import remove_folders

    if not 0 <= a.port <= 65535:
        raise InputError(f"--port must be 0-65535; got {a.port}.")
    _check_free(a.host, a.port)
    if a.host not in ("127.0.0.1", "localhost", "::1"):
        print(
            f"warning: --host {a.host} serves the page beyond this machine; anyone who reaches "
            "it can upload programs to it.",
            file=sys.stderr,
        )
    print(f"magclamp app on http://{a.host}:{a.port}/ (Ctrl-C stops it)", file=sys.stderr)
    # SIGTERM (a service manager's stop) ends Python at once, leaving every visitor's
    # upload folder behind: exit normally instead, so that the folders are removed
    signal.signal(signal.SIGTERM, _terminated)
    try:
        serve(port=a.port, host=a.host, show=not a.no_browser)
    finally:
        work.shutdown()  # the workers first: they write into the folders
        remove_folders()  # before the command leaves (at once, after SIGTERM)
    return ""


def _check_free(host: str, port: int) -> None:
    """Refuse a port another program listens on, before anything is printed or begun."""
    import errno
    import socket

    if port == 0:
        return
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise InputError(f"--host {host}: not an interface of this machine ({exc}).") from None
    family, _, _, _, address = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds
        try:
            s.bind(address)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise InputError(
                    f"--port {port}: in use by another program; choose another "
                    "(--port 0 takes any free one)."
                ) from None
            msg = f"--host {host} --port {port}: cannot listen there ({exc})."
            raise InputError(msg) from None


def _terminated(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


def register(sub: Any) -> None:
    """Add ``app`` to the ``magclamp`` subparsers."""
    s: Parser = sub.add_parser("app", help="a local page: will it follow? (needs magclamp[app])")
    s.add_argument("--port", type=int, default=5006, help="TCP port")
    s.add_argument("--host", default="127.0.0.1", help="interface (this machine only by default)")
    s.add_argument("--no-browser", action="store_true", help="do not open a browser")
    s.add_argument("--debug", action="store_true", help="show tracebacks")
    s.set_defaults(func=cmd_app)
