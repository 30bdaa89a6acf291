"""The report renders in a real browser: headless Chromium (Debian's `chromium`, installed by
`scripts/system-deps.sh test`) loads a copy of the page with a probe script that writes each
image's decoded size and each table's laid-out height into the DOM, and --dump-dom returns it.
test_report_playwright.py checks the same page through Playwright driving that chromium."""

import re
import shutil
import subprocess

import pytest

from tessera.bench.schema import dumps
from tessera.cli import main

from test_bench_schema import sample_document

PROBE = """<script>
window.addEventListener('load', () => {
  for (const img of document.images) {
    img.setAttribute('data-natural-width', img.naturalWidth);
    img.setAttribute('data-natural-height', img.naturalHeight);
  }
  for (const table of document.querySelectorAll('table')) {
    table.setAttribute('data-rendered-height', Math.round(table.getBoundingClientRect().height));
    table.setAttribute('data-overflow', Math.round(table.getBoundingClientRect().right - document.body.getBoundingClientRect().right));
  }
  document.body.setAttribute('data-probe', 'done');
});
</script>"""

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--virtual-time-budget=10000"]


def rendered_dom(html_path, profile) -> str:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    assert chromium, "Debian's chromium is needed for this test: run `bash scripts/system-deps.sh test`"
    completed = subprocess.run([chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", "--dump-dom",
                                html_path.as_uri()], capture_output=True, text=True, timeout=90)
    assert completed.returncode == 0, completed.stderr[-2000:]
    assert 'data-probe="done"' in completed.stdout, "the page did not finish loading"
    return completed.stdout


def probed_copy(html: str, path):
    path.write_text(html.replace("</body>", PROBE + "</body>"))
    return path


@pytest.fixture(scope="module")
def report_html(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    a = sample_document(("base", "lighting", "displacement+lighting"))
    b = sample_document(("base", "displacement+lighting"), renderer="NVIDIA GeForce RTX 3080/PCIe/SSE2")
    paths = [folder / "a.json", folder / "b.json"]
    for path, document in zip(paths, (a, b)):
        path.write_text(dumps(document))
    assert main(["report", *map(str, paths), "-o", str(folder / "report.html")]) == 0
    return (folder / "report.html").read_text()


def test_charts_decode_and_tables_render_in_chromium(report_html, tmp_path):
    dom = rendered_dom(probed_copy(report_html, tmp_path / "probe.html"), tmp_path / "profile")
    widths = [int(w) for w in re.findall(r'data-natural-width="(\d+)"', dom)]
    heights = [int(h) for h in re.findall(r'data-natural-height="(\d+)"', dom)]
    assert len(widths) == 5 and all(w >= 800 for w in widths) and all(h >= 300 for h in heights)
    tables = [int(h) for h in re.findall(r'data-rendered-height="(\d+)"', dom)]
    assert len(tables) == 6 and all(h > 40 for h in tables)  # devices + one per chart, laid out with rows
    assert dom.count("<tr>") >= 6 * 2
    devices = re.search(r'<table id="devices-table"[^>]*data-overflow="(-?\d+)"', dom)
    assert devices and int(devices.group(1)) <= 0, "the devices table runs past the page margin"


def test_the_probe_sees_a_broken_image(report_html, tmp_path):
    # Corrupt the first embedded PNG: the browser must report it as undecodable (width 0),
    # which shows the check above can fail.
    broken = re.sub(r"base64,[A-Za-z0-9+/]{200}", "base64," + "A" * 200, report_html, count=1)
    dom = rendered_dom(probed_copy(broken, tmp_path / "broken.html"), tmp_path / "profile")
    widths = [int(w) for w in re.findall(r'data-natural-width="(\d+)"', dom)]
    assert widths[0] == 0 and all(w >= 800 for w in widths[1:])
