"""The demo report in a real browser: every figure loads, nothing is fetched."""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import pytest

PROBE = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images].map(i => i.complete && i.naturalWidth > 0);
  const fetched = performance.getEntriesByType('resource').map(e => e.name);
  document.title = 'PROBE' + JSON.stringify({images: imgs, fetched: fetched});
});
</script></body>"""


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(
    _chromium() is None, reason="Debian's chromium could not be installed here (make test tries)"
)
def test_report_renders_in_headless_chromium(tmp_path, demo_folder):
    report = demo_folder[0] / "report.html"
    probe = tmp_path / "probe.html"
    probe.write_text(report.read_text().replace("</body>", PROBE))
    cmd = [
        _chromium(),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        "--virtual-time-budget=10000",
        "--dump-dom",
        probe.as_uri(),
    ]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    m = re.search(r"<title>PROBE(.*?)</title>", out)
    assert m, "the page did not finish loading"
    state = json.loads(m.group(1).replace("&quot;", '"'))
    assert len(state["images"]) >= 8
    assert all(state["images"]), "a figure failed to load"
    assert state["fetched"] == [], f"the report fetched {state['fetched']}"
