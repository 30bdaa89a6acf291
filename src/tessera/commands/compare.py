"""`tessera compare A.json B.json`: is B faster, slower, or not significantly different, per configuration."""

from __future__ import annotations

HELP = "compare two benchmark results per configuration: faster, slower, or no significant difference"
DESCRIPTION = """Compare two `tessera bench --out` results configuration by configuration, like
`pyperf compare_to`. Each configuration is judged by its rounds' median frame times; the change
is B against A, estimated by Hodges-Lehmann on the logarithms with Lehmann's distribution-free
confidence interval (the Mann-Whitney test's), and called significant only when that interval
excludes no change. "faster by 20 %" means B's frame time is 20 % lower than A's. Rounds come
from `tessera bench --repeat N`: with fewer than 4 rounds in each run no difference can be
significant at 95 %, and compare says so. Settings that differ between the runs are listed.

Exit status 0 whatever the verdicts; 2 (one line) when a file cannot be read.

  tessera bench --configs seed --repeat 6 --frames 60 --orbit-step 0.05 --out a.json
  tessera bench --configs seed --repeat 6 --frames 60 --orbit-step 0.05 --msaa 0 --out b.json
  tessera compare a.json b.json
"""


def _level(text: str) -> float:
    import argparse

    try:
        value = float(text.rstrip("%")) / (100.0 if text.endswith("%") else 1.0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a confidence level like 0.95 or 95%, not {text!r}") from None
    if not 0.5 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"must be between 0.5 and 1 (exclusive), not {text!r}")
    return value


def add_arguments(parser) -> None:
    parser.add_argument("a", metavar="A.json", help="the reference result (`tessera bench --out`)")
    parser.add_argument("b", metavar="B.json", help="the result compared against it")
    parser.add_argument("--level", type=_level, default=0.95, metavar="L",
                        help="confidence level of the intervals (default 0.95; also written 95%%)")


def run(args) -> int:
    from pathlib import Path

    from tessera.bench.compare import compare_documents, describe, differing_settings, median_or_none
    from tessera.bench.schema import load_bench_json

    a, b = load_bench_json(args.a), load_bench_json(args.b)
    a_name, b_name = Path(args.a).name, Path(args.b).name
    if a_name == b_name:
        a_name, b_name = str(args.a), str(args.b)
    for label, name, document in (("A", a_name, a), ("B", b_name, b)):
        print(f"{label}: {name} — {_run_line(document)}")
        for line in document["warnings"]:
            print(f"   warning: {line}")
    for line in differing_settings(a, b):
        print(f"differs: {line}")
    percent = f"{args.level:.0%}".replace("%", " %")
    print(f"per configuration: median of the rounds' median frame times (wall clock); change = B against A: the median "
          f"of the B/A ratios of all round pairs (Hodges-Lehmann; not the ratio of the two medians when rounds scatter), "
          f"{percent} CI distribution-free (Mann-Whitney)")
    comparisons = compare_documents(a, b, args.level)
    width = max(len(c.config) for c in comparisons)
    for c in comparisons:
        cells = [_ms_cell(median_or_none(c.a_rounds), len(c.a_rounds)), _ms_cell(median_or_none(c.b_rounds), len(c.b_rounds))]
        print(f"{c.config:<{width}}  A {cells[0]:<22} B {cells[1]:<22} {describe(c, 'A', 'B', args.level)}")
    return 0


def _ms_cell(value: float | None, rounds: int) -> str:
    if value is None:
        return "—"
    return f"{value:.2f} ms ({rounds} round{'s' if rounds != 1 else ''})"


def _run_line(document: dict) -> str:
    settings, device = document["settings"], document["device"]
    run = f"{settings['frames']} frames" if settings.get("frames") else f"{settings['duration_s']:g} s"
    busy = device.get("busy") or {}
    machine = (f", other processes {busy['other_cpu_share']:.1%} of {busy['cpus']} CPUs"
               if busy.get("other_cpu_share") is not None else "")
    load = busy.get("load_average_start") or device.get("load_average")
    return (f"{device['renderer']}, {'x'.join(map(str, settings['size']))}, {settings['repeat']} round(s) x {run}, "
            f"timing {settings['timing']}, LOD {settings['lod']}, MSAA {settings['msaa']}{machine}"
            + (f", load {load[0]:g} at the start" if load else "")
            + f", {document['schema']}")
