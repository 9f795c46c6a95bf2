"""A small builder for one self-contained HTML report (figures embedded, no network)."""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from ..atomic import write_atomic
from .figures import png_bytes

__all__ = ["Report"]

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:60rem;
margin:2rem auto;padding:0 1rem;color:#222;line-height:1.45}
h1{font-size:1.7rem}h2{font-size:1.3rem;border-bottom:1px solid #ccc;padding-bottom:.2rem;
margin-top:2.2rem}table{border-collapse:collapse;margin:.6rem 0;font-size:.9rem}
th,td{border:1px solid #ccc;padding:.25rem .55rem;text-align:right}th{background:#f2f2f2}
td.l,th.l{text-align:left}caption{caption-side:top;text-align:left;font-weight:600;
padding:.3rem 0}figure{margin:1rem 0}figcaption{font-size:.9rem;color:#444}
img{max-width:100%}.note{background:#fff7e0;border-left:4px solid #f0b400;padding:.5rem .8rem}
"""


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.5g}"
    return html.escape(str(v))


class Report:
    """Collects headings, text, tables and figures, and writes one HTML file.

    Parameters
    ----------
    title : str
        Page title and top heading.
    """

    def __init__(self, title: str) -> None:
        self.title = title
        self._parts: list[str] = []
        self._n_fig = 0
        self._n_tab = 0

    def heading(self, text: str, level: int = 2) -> None:
        """Add a section heading."""
        self._parts.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def paragraph(self, text: str, *, note: bool = False) -> None:
        """Add a paragraph of plain text (escaped)."""
        cls = ' class="note"' if note else ""
        self._parts.append(f"<p{cls}>{html.escape(text)}</p>")

    def table(
        self, caption: str, head: Sequence[str], rows: Sequence[Sequence[Any]], *, left: int = 0
    ) -> None:
        """Add a table; the first ``left`` columns are left-aligned text."""
        self._n_tab += 1

        def cls(i: int) -> str:
            return ' class="l"' if i < left else ""

        th = "".join(f"<th{cls(i)}>{html.escape(h)}</th>" for i, h in enumerate(head))
        body = "".join(
            "<tr>" + "".join(f"<td{cls(i)}>{_cell(c)}</td>" for i, c in enumerate(r)) + "</tr>"
            for r in rows
        )
        self._parts.append(
            f"<table><caption>Table {self._n_tab}. {html.escape(caption)}</caption>"
            f"<thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>"
        )

    def figure(self, fig: Figure, caption: str) -> None:
        """Add a figure, embedded as a base64 PNG, with a numbered caption."""
        self._n_fig += 1
        data = base64.b64encode(png_bytes(fig)).decode("ascii")
        alt = html.escape(caption.split(".")[0])
        self._parts.append(
            f'<figure><img alt="{alt}" src="data:image/png;base64,{data}">'
            f"<figcaption>Figure {self._n_fig}. {html.escape(caption)}</figcaption></figure>"
        )

    def to_html(self) -> str:
        """The whole page."""
        return (
            '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1>" + "\n".join(self._parts) + "</body></html>"
        )

    def write(self, path: Path) -> Path:
        """Write the page atomically and return its path."""
        write_atomic(path, self.to_html().encode("utf-8"))
        return path
