#!/usr/bin/env bash
# The paper's sawing scene on 1, 2, 4, ... threads: one `kerf bench` process
# prepares the scene once and times every count from the same state (--thread-curve), so
# the counts differ in nothing but the threads and must end in the same state_hash.
#
#   bench/thread_curve.sh [KERF [COUNTS]]   KERF default build/release/app/kerf;
#                                            COUNTS default 1,2,4,... up to the usable cores
#
# Prints the JSON line of `kerf bench --json` (thread_curve: one row per count, with its
# speedup over the first) and, on stderr, a row per count. With the paper preset the set-up
# (the wire crossing the gap at 100 times the lapping pressure, then 5 000 settling steps)
# took 76 s on a 2-core AMD EPYC VM; the timed rounds take seconds per count.
set -euo pipefail
cd "$(dirname "$0")/.."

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
