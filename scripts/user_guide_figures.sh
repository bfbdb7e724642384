#!/usr/bin/env bash
# The figures of docs/USER-GUIDE.md, from one run of the default preset (`quick`), so that
# they can be made again after the model changes: runs `kerf run --out RUN_DIR --threads 1`
# (a few minutes on one free core; resumed if interrupted, skipped if RUN_DIR already
# holds a finished run), then copies the run's figures into docs/images/user-guide/ and its
# summary.json to docs/data/default_run_summary.json (the numbers README and the guide
# quote; tests/config/test_docs_facts.cpp holds them to it), and prints that summary.
# Usage: scripts/user_guide_figures.sh [build dir] [run dir] [docs dir]
#   defaults: build/release, out/user-guide-run and docs
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build/release}"
run="${2:-$root/out/user-guide-run}"
docs="${3:-$root/docs}"
kerf="$build/app/kerf"
dest="$docs/images/user-guide"
figures=(fig05_cross_section fig06_kerf_width fig07_partition_rates fig09_normal_forces)

[ -x "$kerf" ] || { echo "no kerf executable at $kerf (build first)" >&2; exit 2; }
if [ -f "$run/summary.json" ]; then
  echo "== $run holds a finished run; using it (delete it for a new run)"
elif [ -f "$run/checkpoint.kerf" ]; then
  echo "== resuming $run"
  "$kerf" run --resume --out "$run" --threads 1 --quiet
else
  echo "== kerf run --out $run --threads 1 (the default preset)"
  "$kerf" run --out "$run" --threads 1 --quiet
fi
# Redraw from the files, as `kerf report` does for any run directory.
"$kerf" report "$run"

mkdir -p "$dest"
for f in "${figures[@]}"; do
  [ -f "$run/figures/$f.png" ] || { echo "missing $run/figures/$f.png" >&2; exit 1; }
  cp "$run/figures/$f.png" "$dest/$f.png"
done
mkdir -p "$docs/data"
cp "$run/summary.json" "$docs/data/default_run_summary.json"
echo "== copied ${#figures[@]} figures into $dest and summary.json into $docs/data/"
/usr/bin/python3 - "$run/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for k in ("name", "stop_reason", "steps", "kerf_width_um", "crack_width_um", "sawing_rate_um_s",
          "rate_per_wire_speed", "feed_rate_um_s", "time_weighted_sawing_rate_um_s",
          "window_wire_bearing_steps", "window_wire_load_share", "window_wire_removal_share",
          "grains_lost", "initial_volume_fraction", "time_step_s", "dem_steps_per_period",
          "wall_time_s"):
    print(f"  {k} = {s.get(k)}")
PY
