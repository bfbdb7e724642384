#!/usr/bin/env bash
# Runs every reduced paper study (examples/*_reduced.toml) with `kerf sweep`, one case per
# core, into out/studies/<name>. Resumable: run it again after an interruption and the
# finished cases are skipped. Usage: scripts/reduced_studies.sh [build dir] [study names...]
# The grit study runs in a 0.2 mm cell (grit_L02), long enough for F400; grit, the same study
# in the 0.1 mm cell that is too short for the coarse grits, runs only when named.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build/release}"
shift || true
studies=("$@")
[ ${#studies[@]} -gt 0 ] || studies=(wire_speed grit_L02 shape debris grain_count)
jobs="$(nproc)"
for s in "${studies[@]}"; do
  echo "== $s ($(date -u +%H:%M:%S) UTC)"
  "$build/app/kerf" sweep "$root/examples/${s}_reduced.toml" --out "$root/out/studies/$s" \
    --jobs "$jobs" --threads 1 --quiet || echo "!! $s: some cases failed (see out/studies/$s)"
done
echo "== done ($(date -u +%H:%M:%S) UTC)"
