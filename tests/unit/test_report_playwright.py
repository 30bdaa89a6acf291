"""The report in a browser driven by Playwright, with Debian's chromium (no browser download:
`executable_path`), as issue 6 asks: every chart image decodes, every table lays out with rows,
and the page has no script errors. A page with a broken image must fail the same check.

Issue 13: a report of benchmark and quality files is screenshot at a desktop and a narrow width
(the PNGs are kept in pytest's tmp folder, named in the test's output) and no element may reach
past the page's margins; the summary sentence counts each kind of file.
"""

import base64
import shutil

import pytest

from tessera.bench.schema import dumps
from tessera.cli import main

from test_bench_schema import sample_document
from test_report import write_quality_files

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


# Every element's box against the body's content box (inside its padding: the page margin).
OVERFLOW_PROBE = """() => {
  const box = document.body.getBoundingClientRect(), style = getComputedStyle(document.body);
  const left = box.left + parseFloat(style.paddingLeft), right = box.right - parseFloat(style.paddingRight);
  const outside = [];
  for (const element of document.body.querySelectorAll('*')) {
    const r = element.getBoundingClientRect();
    if (r.width === 0 && r.height === 0) continue;
    if (r.left < left - 0.5 || r.right > right + 0.5) {
      outside.push(`${element.tagName}${element.id ? '#' + element.id : ''} ${Math.round(r.left)}..${Math.round(r.right)}`);
    }
  }
  return {outside, left, right, scrollWidth: document.documentElement.scrollWidth,
          clientWidth: document.documentElement.clientWidth};
}"""


@pytest.fixture(scope="module")
def mixed_report(tmp_path_factory):
    """Two benchmark files with long renderer strings and two quality files: the devices table
    has four columns, the quality chart a log axis."""
    folder = tmp_path_factory.mktemp("mixed-report")
    long_name = "NVIDIA GeForce RTX 3080 Laptop GPU/PCIe/SSE2 (driver 550.54.14, a long renderer string)"
    documents = (sample_document(("base", "lighting", "displacement+lighting+shadows+normalmap")),
                 sample_document(("base", "lighting"), renderer=long_name))
    paths = [folder / "a-very-long-result-file-name-from-a-benchmark-run.json", folder / "b.json"]
    for path, document in zip(paths, documents):
        path.write_text(dumps(document))
    paths += write_quality_files(folder)
    assert main(["report", *map(str, paths), "-o", str(folder / "report.html")]) == 0
    return folder / "report.html"


def layout(browser, html_path, width, screenshot=None):
    page = browser.new_page(viewport={"width": width, "height": 900})
    page.goto(html_path.as_uri())
    if screenshot is not None:
        page.screenshot(path=str(screenshot), full_page=True)
    result = page.evaluate(OVERFLOW_PROBE)
    result["summary"] = page.inner_text("#summary")
    page.close()
    return result


@pytest.mark.parametrize("width", [1280, 800])
def test_nothing_reaches_past_the_page_margin(browser, mixed_report, width, tmp_path):
    shot = tmp_path / f"report-{width}.png"
    result = layout(browser, mixed_report, width, shot)
    print(f"screenshot: {shot}")
    assert result["outside"] == [], result
    assert result["scrollWidth"] <= result["clientWidth"], "the page scrolls sideways"
    assert result["summary"].startswith("6 charts from 2 benchmark files and 2 quality files")


def test_the_margin_check_catches_a_wide_table(browser, mixed_report, tmp_path):
    html = mixed_report.read_text().replace("</body>", '<table id="wide"><tr><td style="white-space: nowrap">'
                                            + "x" * 400 + "</td></tr></table></body>")
    (tmp_path / "wide.html").write_text(html)
    result = layout(browser, tmp_path / "wide.html", 1280)
    assert any(entry.startswith("TABLE#wide") for entry in result["outside"]), result
