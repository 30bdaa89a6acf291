"""The report in a browser driven by Playwright, with Debian's chromium (no browser download:
`executable_path`), as issue 6 asks: every chart image decodes, every table lays out with rows,
and the page has no script errors. A page with a broken image must fail the same check."""

import base64
import shutil

import pytest

from tessera.bench.schema import dumps
from tessera.cli import main

from test_bench_schema import sample_document

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    assert chromium, "Debian's chromium is needed for this test: run `bash scripts/system-deps.sh test`"
    with sync_playwright() as playwright:
        instance = playwright.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        yield instance
        instance.close()


def rendered(browser, html_path):
    page = browser.new_page()
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(html_path.as_uri())
    images = page.evaluate("Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.naturalHeight])")
    tables = page.evaluate("Array.from(document.querySelectorAll('table')).map(t => "
                           "[t.getBoundingClientRect().height, t.querySelectorAll('tbody tr').length])")
    page.close()
    return images, tables, errors


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    paths = [folder / "a.json", folder / "b.json"]
    documents = (sample_document(("base", "lighting", "displacement+lighting")),
                 sample_document(("base", "displacement+lighting"), renderer="NVIDIA GeForce RTX 3080/PCIe/SSE2"))
    for path, document in zip(paths, documents):
        path.write_text(dumps(document))
    assert main(["report", *map(str, paths), "-o", str(folder / "report.html")]) == 0
    return folder / "report.html"


def test_every_chart_and_table_renders(browser, report):
    images, tables, errors = rendered(browser, report)
    assert len(images) == 5 and all(done and width > 300 and height > 100 for done, width, height in images)
    assert len(tables) >= 6 and all(height > 20 and rows >= 1 for height, rows in tables)
    assert errors == []


def test_a_broken_chart_is_caught(browser, report, tmp_path):
    html = report.read_text()
    start = html.index("data:image/png;base64,") + len("data:image/png;base64,")
    broken = html[:start] + base64.b64encode(b"not a png").decode() + html[html.index('"', start):]
    (tmp_path / "broken.html").write_text(broken)
    images, _, _ = rendered(browser, tmp_path / "broken.html")
    assert any(width == 0 for _, width, _ in images)
