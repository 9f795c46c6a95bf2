"""The documentation site: built with warnings as errors, every tutorial run, every code
block executed, no broken link, and the pages rendering in headless Chromium with their
figures and equations and nothing fetched from the network."""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
pytest.importorskip("sphinx_gallery")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    src = tmp_path_factory.mktemp("docs") / "docs"
    shutil.copytree(DOCS, src, ignore=shutil.ignore_patterns("_build", "tutorials_gallery"))
    out = src / "_build" / "html"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-W",
            "--keep-going",
            "-q",
            "-b",
            "html",
            str(src),
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    return out


def test_every_tutorial_ran_and_drew_its_figures(site):
    pages = sorted((site / "tutorials_gallery").glob("tut_*.html"))
    assert len(pages) == 7
    for page in pages:
        html = page.read_text()
        assert "sphx-glr-single-img" in html or "sphx-glr-multi-img" in html, page.name


def test_no_broken_internal_links(site):
    bad = []
    for page in site.rglob("*.html"):
        if "_static" in page.parts:  # the theme's templates, not pages
            continue
        for href in re.findall(r'href="([^"#?]+)[^"]*"', page.read_text()):
            if re.match(r"[a-z]+:", href):
                continue
            if not (page.parent / href).resolve().exists():
                bad.append(f"{page.relative_to(site)} -> {href}")
    assert not bad, bad[:10]


def test_the_code_blocks_of_the_docs_run(tmp_path, monkeypatch, capsys):
    from magclamp.cli import main

    monkeypatch.chdir(DOCS.parent)
    for rst in DOCS.rglob("*.rst"):
        text = rst.read_text()
        for block in re.findall(r".. code-block:: python\n\n((?:    .*\n|\n)+)", text):
            code = "\n".join(line[4:] for line in block.splitlines())
            exec(compile(code, str(rst), "exec"), {})
        for block in re.findall(r".. code-block:: text\n\n((?:    .*\n|\n)+)", text):
            joined = re.sub(r"\\\n\s*", " ", "\n".join(line[4:] for line in block.splitlines()))
            for line in joined.splitlines():
                line = line.split("#")[0].strip()
                if line.startswith("magclamp "):
                    assert main(shlex.split(line)[1:]) == 0, line
    capsys.readouterr()


PROBE = """<script>
window.addEventListener('load', () => setTimeout(() => {
  const imgs = [...document.images].map(i => i.complete && i.naturalWidth > 0);
  const fetched = performance.getEntriesByType('resource').map(e => e.name)
    .filter(n => !n.startsWith('file:'));
  const math = document.querySelectorAll('mjx-container').length;
  document.title = 'PROBE' + JSON.stringify({images: imgs, fetched: fetched, math: math});
}, 3000));
</script></body>"""


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(_chromium() is None, reason="Debian's chromium could not be installed here")
@pytest.mark.parametrize(
    ("page", "math", "images"),
    [
        ("theory/planar.html", True, False),
        ("theory/magnetics.html", True, False),
        ("tutorials_gallery/tut_05_pocket.html", False, True),
        ("index.html", False, False),
    ],
)
def test_pages_render_offline_with_figures_and_equations(site, tmp_path, page, math, images):
    target = site / page
    probe = target.with_name("probe_" + target.name)
    probe.write_text(target.read_text().replace("</body>", PROBE))
    cmd = [
        _chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--allow-file-access-from-files", f"--user-data-dir={tmp_path / 'profile'}",
        "--host-resolver-rules=MAP * ~NOTFOUND", "--virtual-time-budget=15000",
        "--dump-dom", probe.as_uri(),
    ]  # fmt: skip
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    m = re.search(r"<title>PROBE(.*?)</title>", out)
    assert m, "the page did not finish loading"
    state = json.loads(m.group(1).replace("&quot;", '"'))
    assert state["fetched"] == [], f"{page} fetched {state['fetched']}"
    assert all(state["images"]), f"a figure of {page} failed to load"
    if images:
        assert len(state["images"]) >= 1
    if math:
        assert state["math"] > 0, f"no equation rendered on {page}"


def test_no_page_loads_scripts_or_styles_from_the_network(site):
    # issue 20, point 12: the gallery's computation-times page loaded jQuery and DataTables
    # from CDNs (and each build rewrote it in the tracked tree)
    remote = re.compile(r"<(?:script|link)[^>]+(?:src|href)=\"(?:https?:)?//", re.IGNORECASE)
    bad = [
        str(p.relative_to(site))
        for p in site.rglob("*.html")
        if remote.search(p.read_text(encoding="utf-8", errors="replace"))
    ]
    assert bad == []
    assert not (site / "sg_execution_times.html").exists()
