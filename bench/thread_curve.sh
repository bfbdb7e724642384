#!/usr/bin/env bash
# The paper's sawing scene on 1, 2, 4, ... threads (issue 11): one `kerf bench` process
# prepares the scene once and times every count from the same state (--thread-curve), so
# the counts differ in nothing but the threads and must end in the same state_hash.
#
#   bench/thread_curve.sh [KERF [COUNTS]]   KERF default build/release/app/kerf;
#                                            COUNTS default 1,2,4,... up to the usable cores
#   bench/thread_curve.sh --pack DIR         copies kerf and the shared libraries it loads
#                                            into DIR, for a machine that lacks them (the
#                                            device machine): there run
#                                            LD_LIBRARY_PATH=DIR bench/thread_curve.sh DIR/kerf
#
# On the device machine, from a session: `bench/thread_curve.sh --pack .device` here (.device/
# is git-ignored, about 9 MB), then one run with carry [".device"] and the command
# `LD_LIBRARY_PATH=.device bench/thread_curve.sh .device/kerf` (about 1 to 3 minutes).
#
# Prints the JSON line of `kerf bench --json` (thread_curve: one row per count, with its
# speedup over the first) and, on stderr, a row per count. With the paper preset the set-up
# (the wire crossing the gap at 100 times the lapping pressure, then 5 000 settling steps)
# took 76 s on this 2-core VM (2026-12-22); the timed rounds take seconds per count.
set -euo pipefail
cd "$(dirname "$0")/.."

if [[ "${1:-}" == "--pack" ]]; then
  dir=${2:?"--pack needs a directory"}
  mkdir -p "$dir"
  cp build/release/app/kerf "$dir/"
  # Every library the binary loads but the loader itself and the C library's own parts.
  ldd build/release/app/kerf | awk '$3 ~ /^\// {print $3}' |
    grep -Ev '/(libc|libm|libpthread|libdl|librt)\.so' | while read -r lib; do cp -L "$lib" "$dir/"; done
  du -sh "$dir"
  exit 0
fi

kerf=${1:-build/release/app/kerf}
cores=$(nproc)
counts=${2:-}
if [[ -z "$counts" ]]; then
  counts=1
  for ((t = 2; t <= cores; t *= 2)); do counts+=",$t"; done
  # The whole machine too where it is not a power of two.
  [[ "$counts" == *",$cores" || "$cores" == 1 ]] || counts+=",$cores"
fi
echo "threads $counts on $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)" >&2
rc=0
out=$("$kerf" bench --scene sawing --preset paper --approach-boost 100 --warmup 5000 \
  --steps 500 --repeat 5 --thread-curve "$counts" --json) || rc=$?
echo "$out"
# rc 1: the counts ended in different states (kerf said so on stderr); the rates still print.
[[ -n "$out" ]] && command -v python3 > /dev/null || exit "$rc"
python3 - "$out" >&2 <<'EOF'
import json, sys
j = json.loads(sys.argv[1])
print(f"{j['grains']:.0f} grains, {j['thread_curve'][0]['contacts_per_grain']:.3f} contacts per grain, "
      f"same state_hash on every count: {j['same_state_hash']}")
for r in j["thread_curve"]:
    s = r["seconds"]
    print(f"{r['threads']:3d} threads  {r['grain_steps_per_s']:.3e} grain-steps/s  "
          f"speedup {r['speedup']:.2f}  cpu/wall {s['cpu'] / s['total']:.2f}")
EOF
exit "$rc"
