"""`python -m tessera.fuzz [--seconds N] [--targets dds,mesh,scene]` (what `make fuzz` runs).

Each target runs in its own atheris/libFuzzer process for N seconds, starting from a scratch
corpus under fuzz-corpus/<target> seeded with the real-world files in ../shared/testdata
(when present); libFuzzer's final line (executions and speed) is echoed per target. A crash
leaves libFuzzer's crash-* file in the working folder and a non-zero exit.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

TARGETS = {"dds": ("tessera.fuzz.dds_target", "dds"), "mesh": ("tessera.fuzz.mesh_target", ("fbx", "gltf")),
           "scene": ("tessera.fuzz.scene_target", None)}
REPO = Path(__file__).resolve().parents[3]
TESTDATA = REPO.parent / "shared" / "testdata"


def seed_corpus(name: str, folders) -> Path:
    corpus = Path("fuzz-corpus") / name
    corpus.mkdir(parents=True, exist_ok=True)
    for folder in ([folders] if isinstance(folders, str) else folders or ()):
        for file in (TESTDATA / folder).glob("*"):
            if file.is_file() and file.stat().st_size < 2_000_000:
                shutil.copy(file, corpus / file.name)
    return corpus


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tessera.fuzz")
    parser.add_argument("--seconds", type=int, default=60, help="time per target (default 60)")
    parser.add_argument("--targets", default=",".join(TARGETS), help="comma-separated: " + ",".join(TARGETS))
    args = parser.parse_args(argv)
    failed = []
    for name in args.targets.split(","):
        module, seeds = TARGETS[name]
        corpus = seed_corpus(name, seeds)
        command = [sys.executable, "-m", module, f"-max_total_time={args.seconds}", "-rss_limit_mb=4096", str(corpus)]
        print(f"fuzz {name}: {' '.join(command)}", flush=True)
        result = subprocess.run(command, capture_output=True, text=True)
        summary = [line for line in result.stderr.splitlines() if line.startswith(("Done", "#")) or "ERROR" in line]
        print(f"fuzz {name}: exit {result.returncode}; {summary[-1] if summary else result.stderr[-500:]}", flush=True)
        if result.returncode != 0:
            failed.append(name)
    if failed:
        print(f"fuzz: findings in {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
