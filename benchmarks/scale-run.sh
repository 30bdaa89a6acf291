#!/usr/bin/env bash
# The "at scale" measurements of benchmarks/README.md, in one command:
#   bash benchmarks/scale-run.sh [OUT_DIR] [ROUNDS]
# writes the models and scenes (make_scale_scenes.py), times the engine-sized model's import,
# then benchmarks each scene ROUNDS times (default 3), the scenes interleaved round by round so
# a busy machine's drift is shared, and prints the medians (scale_summary.py).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out="${1:-/tmp/tessera-scale}"
rounds="${2:-3}"
python="${PYTHON:-$here/../.venv/bin/python}"
tessera=("$python" -m tessera)
configs="${SCALE_CONFIGS:-base,lighting+shadows+normalmap+pbr}"
frames="${SCALE_FRAMES:-20}"
size="${SCALE_SIZE:-1280x720}"

"$python" "$here/make_scale_scenes.py" "$out"
"$python" "$here/scale_summary.py" import "$out/engine.glb" | tee "$out/import.txt"
for round in $(seq 1 "$rounds"); do
  for scene in engine.glb instances-1.toml instances-4.toml instances-16.toml instances-64.toml distinct-64.toml; do
    "${tessera[@]}" bench --scene "$out/$scene" --configs "$configs" --frames "$frames" --orbit-step 0.05 \
      --warmup 1 --size "$size" --quiet --out "$out/${scene%.*}-round$round.json"
  done
done
"$python" "$here/scale_summary.py" frames "$out" | tee "$out/frames.txt"
