"""`python -m tessera.fuzz [--seconds N] [--targets dds,mesh,scene,image]` (what `make fuzz` runs).

Each target runs in its own atheris/libFuzzer process for N seconds, starting from a scratch
corpus under fuzz-corpus/<target> (kept between runs, so later runs start where earlier ones
stopped). Seeds: the DDS files of ../shared/testdata for `dds`; the mesh target's own
write_seeds (small OBJ/glTF files plus the real FBX/glTF test files) for `mesh`; the scene
file of the default bake (the cache's, baked if missing) for `scene`; the image target's own
write_seeds (PNG/JPEG/TGA in several modes) for `image`.

Per target the runner prints the executions, the seconds and the result, taken from libFuzzer's
final statistics. A finding (a crash, a timeout, an out-of-memory) leaves libFuzzer's
crash-*/timeout-*/oom-* file under fuzz-corpus/findings/<target>- and makes the exit status 1.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
TESTDATA = REPO.parent / "shared" / "testdata"
CORPUS_ROOT = Path("fuzz-corpus")
# Seed files above this size slow every execution of the DDS target without adding coverage.
MAX_SEED_BYTES = 2_000_000
RSS_LIMIT_MB = 4096


def _seed_dds(corpus: Path) -> int:
    count = 0
    for file in sorted((TESTDATA / "dds").glob("*.dds")):
        if file.stat().st_size < MAX_SEED_BYTES:
            (corpus / file.name).write_bytes(file.read_bytes())  # not copy(): the originals are read-only
            count += 1
    return count


def _seed_mesh(corpus: Path) -> int:
    from tessera.fuzz.mesh_target import write_seeds

    return write_seeds(corpus, TESTDATA if TESTDATA.is_dir() else None)


def _seed_scene(corpus: Path) -> int:
    from tessera.assets.bake.default_scene import default_scene_path

    # The scene target's first byte chooses file checks (odd: on); the rest is the TOML text.
    text = default_scene_path(bake_if_missing=True).read_bytes()
    (corpus / "baked-scene.toml").write_bytes(b"\x00" + text)
    (corpus / "baked-scene-checked.toml").write_bytes(b"\x01" + text)
    return 2


def _seed_image(corpus: Path) -> int:
    from tessera.fuzz.image_target import write_seeds

    return write_seeds(corpus)


TARGETS = {
    "dds": ("tessera.fuzz.dds_target", _seed_dds),
    "mesh": ("tessera.fuzz.mesh_target", _seed_mesh),
    "scene": ("tessera.fuzz.scene_target", _seed_scene),
    "image": ("tessera.fuzz.image_target", _seed_image),
}


@dataclass
class Outcome:
    name: str
    exit_code: int
    executions: int | None
    seconds: float
    finding: str | None  # libFuzzer's error line, or None

    def line(self) -> str:
        runs = "?" if self.executions is None else f"{self.executions:,}"
        result = f"FINDING: {self.finding}" if self.finding else ("no findings" if self.exit_code == 0
                                                                   else f"exit {self.exit_code}")
        return f"fuzz {self.name}: {runs} executions in {self.seconds:.0f} s; {result}"


_EXECUTED = re.compile(r"stat::number_of_executed_units:\s*(\d+)")
_DONE = re.compile(r"^Done (\d+) (?:runs )?in (\d+) second", re.M)


def parse_outcome(name: str, exit_code: int, log: str, seconds: float) -> Outcome:
    """Executions from libFuzzer's final statistics (-print_final_stats=1), else its 'Done' line."""
    executed = _EXECUTED.search(log) or _DONE.search(log)
    finding = next((line.strip() for line in log.splitlines() if line.startswith("==") and "ERROR" in line), None)
    if finding is None and exit_code != 0:
        finding = next((line.strip() for line in log.splitlines() if "Uncaught Python exception" in line), None)
    return Outcome(name, exit_code, int(executed.group(1)) if executed else None, seconds, finding)


def run_target(name: str, seconds: int, corpus_root: Path = CORPUS_ROOT) -> Outcome:
    module, seed = TARGETS[name]
    corpus = corpus_root / name
    corpus.mkdir(parents=True, exist_ok=True)
    findings = corpus_root / "findings"
    findings.mkdir(exist_ok=True)
    seeds = seed(corpus)
    command = [sys.executable, "-m", module, f"-max_total_time={seconds}", f"-rss_limit_mb={RSS_LIMIT_MB}",
               "-print_final_stats=1", f"-artifact_prefix={findings}/{name}-", str(corpus)]
    print(f"fuzz {name}: {seeds} seeds; {' '.join(command)}", flush=True)
    start = time.monotonic()
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace")
    outcome = parse_outcome(name, result.returncode, result.stdout, time.monotonic() - start)
    (corpus_root / f"{name}.log").write_text(result.stdout)
    return outcome


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tessera.fuzz")
    parser.add_argument("--seconds", type=int, default=60, help="time per target (default 60)")
    parser.add_argument("--targets", default=",".join(TARGETS), help="comma-separated: " + ",".join(TARGETS))
    args = parser.parse_args(argv)
    names = [n.strip() for n in args.targets.split(",") if n.strip()]
    unknown = [n for n in names if n not in TARGETS]
    if unknown:
        parser.error(f"unknown target(s) {', '.join(unknown)}; choose from {', '.join(TARGETS)}")
    outcomes = []
    for name in names:
        outcome = run_target(name, args.seconds)
        print(outcome.line(), flush=True)
        outcomes.append(outcome)
    print("fuzz summary:", "; ".join(o.line().removeprefix("fuzz ") for o in outcomes), flush=True)
    failed = [o.name for o in outcomes if o.exit_code != 0]
    if failed:
        print(f"fuzz: findings in {', '.join(failed)} (inputs under {CORPUS_ROOT / 'findings'})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
