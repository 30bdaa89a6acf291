"""`tessera report`: charts and tables from benchmark result files, as one HTML page."""

from __future__ import annotations

from pathlib import Path

HELP = "draw the benchmark figures from result JSON files into a self-contained HTML page"
DESCRIPTION = """Draw the thesis' benchmark figures from any number of `tessera bench` result files,
one series per file (labelled by device): FPS per configuration, frames in the run, frame-time
percentiles, per-pass cost and cost relative to the base configuration, each with a table of
its numbers; `tessera bench --quality` files add the quality-against-cost curve. The HTML embeds
its images, so it can be mailed or attached as one file.

  tessera report laptop.json desktop.json -o report.html --png figures/
"""


def add_arguments(parser) -> None:
    parser.add_argument("results", nargs="+", metavar="RESULTS.json",
                        help="files written by `tessera bench --out` (and `tessera bench --quality --out`)")
    parser.add_argument("-o", "--output", default="report.html", metavar="FILE", help="HTML file to write (default report.html)")
    parser.add_argument("--png", metavar="DIR", help="also write each chart as DIR/<chart>.png (the folder is created)")
    from tessera.commands.args import add_technique_path_argument

    add_technique_path_argument(parser)  # their short labels and names on the charts


def run(args) -> int:
    from tessera.errors import TesseraError
    from tessera.io import atomic_write, check_writable, write_text
    from tessera.report.charts import all_charts
    from tessera.report.data import BENCH, QUALITY, Series, label_series, load_series
    from tessera.report.html import build_html, plural, summary

    from tessera.bench.quality import QUALITY_SCHEMA
    from tessera.bench.schema import read_json
    from tessera.report.quality import quality_chart, validate_quality_json

    documents = [(Path(p), read_json(p)) for p in args.results]
    is_quality = [isinstance(d, dict) and d.get("schema") == QUALITY_SCHEMA for _, d in documents]
    bench_paths = [p for (p, _), quality in zip(documents, is_quality) if not quality]
    loaded = iter(load_series(bench_paths) if bench_paths else ())
    # One list in the order given, so labels are unique over benchmark and quality files alike.
    series = label_series([Series("", p, validate_quality_json(d, p), QUALITY) if quality else next(loaded)
                           for (p, d), quality in zip(documents, is_quality)])
    check_writable(args.output)  # before the charts are drawn, not after
    png_dir = Path(args.png) if args.png else None
    if png_dir is not None:
        if png_dir.exists() and not png_dir.is_dir():
            raise TesseraError(png_dir, "exists and is not a folder")
        try:
            png_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise TesseraError(png_dir, f"cannot create the folder: {exc.strerror}") from None
        check_writable(png_dir / "chart.png")
    bench = [s for s in series if s.kind == BENCH]
    charts = all_charts(bench) if bench else []
    if any(is_quality):
        charts.append(quality_chart([s for s in series if s.kind == QUALITY]))
    if png_dir is not None:
        for chart in charts:
            atomic_write(png_dir / f"{chart.slug}.png", chart.png)
    write_text(args.output, build_html(series, charts))
    print(f"wrote {args.output} ({summary(len(charts), series)})"
          + (f" and {plural(len(charts), 'PNG')} in {png_dir}" if png_dir else ""))
    return 0
