"""``magclamp app``: a local page for the question "will it follow?".

Drop a program, move the panel thickness and the feed, and see the verdict, where the
slave falls behind, how fast the program may run, and the optimized program to download.
Served on the loopback interface (127.0.0.1) by default; needs the ``app`` extra
(``pip install 'magclamp[app]'``: Panel and Bokeh).
"""

from __future__ import annotations

from typing import Any

from ..errors import InputError

__all__ = ["serve"]


def serve(
    *, port: int = 5006, host: str = "127.0.0.1", show: bool = True, threaded: bool = False
) -> Any:
    """Serve the page until interrupted.

    Parameters
    ----------
    port : int
        TCP port (0: any free one).
    host : str
        Interface to listen on; the loopback interface by default, so that only this
        machine reaches the page.
    show : bool
        Open the page in the default browser.
    threaded : bool
        Return the running server (for tests) instead of blocking.
    """
    try:
        import panel as pn
    except ImportError:
        raise InputError(
            "the app needs Panel: pip install 'magclamp[app]' (make test installs it)."
        ) from None
    from . import work
    from .page import build, limits

    work.start()  # the workers load the kernels while the first page opens

    origins = [f"{host}:{port}", f"localhost:{port}", f"127.0.0.1:{port}"]
    return pn.serve(
        {"/": build},
        port=port,
        address=host,
        show=show,
        threaded=threaded,
        title="magclamp: will it follow?",
        websocket_origin=origins,
        **limits(),
    )
