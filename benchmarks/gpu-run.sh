#!/usr/bin/env bash
# The GPU run, ready to go (issue 18): on a machine with a GPU and EGL (an NVIDIA card, say),
# one command records what tessera sees there and how it measures, all under one folder:
#   1. tessera info --json (and nvidia-smi's clocks where it exists)
#   2. the seed configurations timed by gpu-timer and by cpu-finish, side by side
#      (each with --repeat rounds, compared by `tessera compare`, per pass by timing_side_by_side.py)
#   3. bench --quality at 1920x1080 (PSNR/SSIM and frame time per LOD setting)
#   4. the GL test tier (pass/fail per test as JUnit XML; golden failure images copied)
#   5. tessera report of all of it
# The whole run ends within GPU_RUN_BUDGET_S (default 480 s, the issue's 8 minutes): each step
# has a cap, never more than the time left, and a step that reaches it is interrupted (SIGINT:
# `tessera bench` then keeps and writes its complete rounds) and marked in summary.txt. A step
# that fails never stops the others; steps with no time left are skipped and marked.
#
#   bash benchmarks/gpu-run.sh [OUT_DIR]        # default benchmarks/results/gpu-<UTC time>
#
# Everything is configurable by environment, so the same script is checked quickly on llvmpipe:
#   GPU_RUN_SIZE=320x180 GPU_RUN_QUALITY_SIZE=160x90 GPU_RUN_FRAMES=20 GPU_RUN_REPEAT=2 \
#   GPU_RUN_VIEWS=1 GPU_RUN_LODS=parallax,screen:8 GPU_RUN_TESTS=none bash benchmarks/gpu-run.sh /tmp/check
# (gpu-timer is forced for its run whatever the renderer, so this exercises the timer-query
# path on llvmpipe too, where it under-reports vertex and tessellation work.)
set -uo pipefail
cd "$(dirname "$0")/.."

out=${1:-benchmarks/results/gpu-$(date -u +%Y%m%dT%H%M%SZ)}
tessera=${TESSERA:-.venv/bin/tessera}
python=${PYTHON:-.venv/bin/python}
size=${GPU_RUN_SIZE:-1920x1080}                 # seed configurations
quality_size=${GPU_RUN_QUALITY_SIZE:-1920x1080}
repeat=${GPU_RUN_REPEAT:-6}                     # 6 rounds: the first count with a full 95 % CI
frames=${GPU_RUN_FRAMES:-200}
orbit_step=${GPU_RUN_ORBIT_STEP:-0.02}          # identical views in every configuration and round
warmup=${GPU_RUN_WARMUP:-0.5}
views=${GPU_RUN_VIEWS:-8}
lods=${GPU_RUN_LODS:-}                          # empty: bench --quality's default list
tests=${GPU_RUN_TESTS:-tests/gl}                # "none" skips the test tier
budget_s=${GPU_RUN_BUDGET_S:-480}
# Caps per step (seconds), each cut to the time left in the budget; the report keeps its reserve.
cap_info=${GPU_RUN_CAP_INFO:-30}
cap_bench=${GPU_RUN_CAP_BENCH:-90}              # per timing method
cap_quality=${GPU_RUN_CAP_QUALITY:-120}
cap_tests=${GPU_RUN_CAP_TESTS:-150}
cap_report=${GPU_RUN_CAP_REPORT:-30}

if [ -e "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ]; then
  echo "gpu-run: $out exists and is not empty; give a new folder (nothing is overwritten)" >&2
  exit 2
fi
for tool in "$tessera" "$python"; do
  if ! [ -x "$tool" ] && ! command -v "$tool" >/dev/null 2>&1; then
    echo "gpu-run: $tool not found; run 'make test' (or set TESSERA and PYTHON)" >&2
    exit 2
  fi
done
mkdir -p "$out"
summary="$out/summary.txt"
start_all=$(date +%s)
failed=0
: > "$summary"

# step NAME CAP COMMAND...: run with a cap no longer than the budget left (keeping the report's
# reserve, except for the report itself), log to NAME.txt, one summary line either way.
step() {
  local name=$1 cap=$2; shift 2
  local reserve=$cap_report
  [ "$name" = report ] && reserve=0
  local left=$(( start_all + budget_s - reserve - $(date +%s) ))
  [ "$cap" -gt "$left" ] && cap=$left
  if [ "$cap" -lt 5 ]; then
    printf '%-22s %-30s %4ds  %s\n' "$name" "skipped: budget spent" 0 "$*" | tee -a "$summary"
    failed=$(( failed + 1 ))
    return
  fi
  local t0 rc state=ok
  t0=$(date +%s)
  echo "== $name (cap ${cap}s): $*"
  timeout --signal=INT --kill-after=15 "$cap" "$@" > "$out/$name.txt" 2>&1
  rc=$?
  local took=$(( $(date +%s) - t0 ))
  if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then state="stopped at its ${cap}s cap"; elif [ $rc -ne 0 ]; then state="exit $rc"; fi
  [ "$state" = ok ] || failed=$(( failed + 1 ))
  printf '%-22s %-30s %4ds  %s\n' "$name" "$state" "$took" "$*" | tee -a "$summary"
  tail -n 3 "$out/$name.txt" | sed 's/^/   | /'
}

{
  echo "tessera gpu-run $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "commit: $(git rev-parse HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo ' (+ local changes)')"
  echo "host: $(uname -srm), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null)"
  echo "settings: budget ${budget_s}s, size $size, quality $quality_size, $repeat rounds x $frames frames, orbit step $orbit_step, warm-up $warmup s, $views views"
  echo "environment: $(env | grep -E '^(TESSERA_|LP_NUM_THREADS|MESA_|LIBGL_|__GL_|GALLIUM_|VK_ICD)' | tr '\n' ' ')"
} > "$out/machine.txt"
cat "$out/machine.txt"

step info "$cap_info" "$tessera" info --json
cp "$out/info.txt" "$out/info.json" 2>/dev/null
cat "$out/info.json"
if command -v nvidia-smi >/dev/null 2>&1; then
  nvidia-smi -q -d CLOCK,PERFORMANCE,TEMPERATURE > "$out/nvidia-smi.txt" 2>&1
  nvidia-smi --query-gpu=name,driver_version,pstate,clocks.sm,clocks.mem --format=csv >> "$out/machine.txt" 2>&1
fi

for timing in gpu-timer cpu-finish; do
  step "seed-$timing" "$cap_bench" "$tessera" bench --configs seed --timing "$timing" --repeat "$repeat" \
      --frames "$frames" --orbit-step "$orbit_step" --warmup "$warmup" --size "$size" --quiet \
      --out "$out/seed-$timing.json" --csv "$out/seed-$timing.csv"
done
if [ -f "$out/seed-gpu-timer.json" ] && [ -f "$out/seed-cpu-finish.json" ]; then
  step compare-timing 30 "$tessera" compare "$out/seed-cpu-finish.json" "$out/seed-gpu-timer.json"
  step timing-side-by-side 30 "$python" benchmarks/timing_side_by_side.py "$out/seed-gpu-timer.json" "$out/seed-cpu-finish.json"
fi

quality_args=(bench --quality --size "$quality_size" --views "$views" --quiet --out "$out/quality-$quality_size.json")
[ -n "$lods" ] && quality_args+=(--lods "$lods")
step "quality-$quality_size" "$cap_quality" "$tessera" "${quality_args[@]}"

if [ "$tests" != none ]; then
  # shellcheck disable=SC2086  # $tests may name several paths
  step gl-tests "$cap_tests" "$python" -m pytest -v -p no:cacheprovider --junitxml="$out/gl-tests.xml" $tests
  mkdir -p "$out/golden-failures"
  find tests/golden -name '*.actual.png' -newer "$out/machine.txt" -exec cp {} "$out/golden-failures/" \; 2>/dev/null
  find tests/golden -name '*.diff.png' -newer "$out/machine.txt" -exec cp {} "$out/golden-failures/" \; 2>/dev/null
fi

results=()
for f in "$out"/seed-*.json "$out"/quality-*.json; do [ -f "$f" ] && results+=("$f"); done
if [ ${#results[@]} -gt 0 ]; then
  step report "$cap_report" "$tessera" report "${results[@]}" -o "$out/report.html" --png "$out/figures"
fi

total=$(( $(date +%s) - start_all ))
verdict="within the ${budget_s}s budget"
[ "$total" -gt "$budget_s" ] && verdict="OVER the ${budget_s}s budget"
echo "total ${total}s, $verdict" | tee -a "$summary"
echo "results in $out"
[ "$failed" -eq 0 ] || { echo "gpu-run: $failed step(s) did not end ok (see $summary)" >&2; exit 1; }
