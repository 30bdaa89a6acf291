"""Two `tessera bench` results of the same configurations timed by different methods, side by side.

    python benchmarks/timing_side_by_side.py seed-gpu-timer.json seed-cpu-finish.json

Per configuration: the wall-clock frame time (median of the rounds' medians, with its CI) under
each method, and each pass's mean time as that method measured it. gpu-timer reads GL timer
queries frames later without stalling; cpu-finish brackets each pass with glFinish and the CPU
clock. The frame times show what the glFinish calls cost the frame; the pass times show where the
two methods disagree about the work (on llvmpipe, timer queries miss the vertex/tessellation
stages, which Mesa runs in the calling thread). Used by benchmarks/gpu-run.sh.
"""

from __future__ import annotations

import sys

from tessera.bench.schema import PASS_NAMES, load_bench_json
from tessera.bench.stability import interval_text
from tessera.errors import TesseraError


def side_by_side(documents: list[dict]) -> list[str]:
    methods = [d["settings"]["timing"] for d in documents]
    results = [{r["config"]: r for r in d["results"]} for d in documents]
    configs = [name for name in results[0] if all(name in other for other in results[1:])]
    header = ["config"] + [f"frame ms [{m}]" for m in methods] + [f"{p} [{m}]" for p in PASS_NAMES for m in methods]
    rows = [header]
    for name in configs:
        row = [name]
        for per_method in results:
            across = per_method[name]["across_rounds"]
            interval = interval_text(across["ci_low_ms"], across["ci_high_ms"], across["ci_level"])
            row.append(f"{across['median_ms']:.3f} ({interval})")
        for part in PASS_NAMES:
            row.extend(f"{per_method[name]['passes_ms'][part]:.3f}" for per_method in results)
        rows.append(row)
    widths = [max(len(row[i]) for row in rows) for i in range(len(header))]
    device = documents[0]["device"]
    lines = [f"{device['renderer']} ({device.get('driver', '?')}), {'x'.join(map(str, documents[0]['settings']['size']))}; "
             "frame ms = wall clock, median of the rounds' medians (CI); pass columns = mean ms per frame by each method"]
    lines.extend("  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip() for row in rows)
    return lines


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print("usage: timing_side_by_side.py A.json B.json [...]", file=sys.stderr)
        return 2
    try:
        documents = [load_bench_json(path) for path in argv]
    except TesseraError as exc:
        print(f"timing_side_by_side: {exc.one_line()}", file=sys.stderr)
        return 2
    print("\n".join(side_by_side(documents)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
