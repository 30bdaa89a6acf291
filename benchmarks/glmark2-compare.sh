#!/usr/bin/env bash
# Full-scene frame time of tessera beside glmark2's shadow scene, measured in the same run on
# the same renderer (issue 7). Needs Debian's glmark2-x11 and xvfb; starts its own Xvfb.
#   bash benchmarks/glmark2-compare.sh [FRAMES]
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-5}
display=:$(( 90 + RANDOM % 100 ))
Xvfb "$display" -screen 0 1280x720x24 >/dev/null 2>&1 &
xvfb=$!
trap 'kill $xvfb 2>/dev/null' EXIT
sleep 1
echo "== machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), LP_NUM_THREADS=${LP_NUM_THREADS:-unset}"
echo "== glmark2 --off-screen -s 1280x720 -b shadow"
DISPLAY=$display glmark2 --off-screen -s 1280x720 -b shadow 2>&1 | grep -E "GL_RENDERER|\[shadow\]"
for lod in parallax screen seed; do
  echo "== .venv/bin/tessera bench --configs displacement+lighting+shadows+normalmap --frames $frames --warmup 0 --size 1280x720 --lod $lod"
  .venv/bin/tessera bench --configs displacement+lighting+shadows+normalmap --frames "$frames" --warmup 0 \
      --size 1280x720 --lod "$lod" --quiet 2>&1 | grep -E "llvmpipe|config|displacement|cpu-finish" | cut -c1-170
done
