#!/usr/bin/env bash
# The performance report of docs/performance.md, in one invocation (about 20-25 minutes on the
# 2-core machine; run it on a quiet machine: other work on the cores ruins the 2-thread numbers).
#   bash bench/run_performance.sh [BUILD_DIR]
# 1. bed45k, ripples (1 and all cores; skins 0.2 and 0.5; sorted or not) and LAMMPS (1 and all
#    ranks) side by side, with the ratios (bench/run_bed45k.sh).
# 2. Cost against N: the settled bed at 11,250 grains (poured once), 45,000, 450,000 and 990,000
#    (the 45,000-grain bed tiled 10 and 22 times), one thread, particle-steps/s and memory.
# 3. The coupled transport step at u_*/u_th = 3 (u_* = 3.94, u_th = 1.31: docs/scaling.md) on
#    10,000 grains (L_x = 750 d), 1 and all threads, against the DEM step alone, with phase shares.
# 4. The Google Benchmark microbenchmarks (contact law, pair contacts, neighbour build, re-sort).
# 5. The paper's case in steady transport, `ripples run` from a saved state (bench/paper_case.sh).
# Everything is also written to BUILD_DIR/bench/performance/*.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
ncores=${BENCH_THREADS:-$(nproc)}
work=$build/bench
out=$work/performance
mkdir -p "$out" "$work/prep"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cores), $(date -u '+%Y-%m-%d %H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg)"

echo "== 1. bed45k side by side with LAMMPS"
bash bench/run_bed45k.sh "$build" 2>&1 | tee "$out/bed45k.txt"

echo "== 2. cost against N (1 thread, skin 0.2 d as bed45k)"
{
  "$work/bench_bed45k" --grains 11250 --lx 850 --bed "$work/prep/bed11k_bed.h5" --steps 4000 --threads 1 --skin 0.2
  for k in 1 10 22; do
    "$work/bench_bed45k" --bed "$work/bed45k_bed.h5" --tile "$k" --steps $((4000 / k + 200)) --threads 1 --skin 0.2
  done
} | tee "$out/scaling.jsonl"
/usr/bin/python3 - "$out/scaling.jsonl" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
base = rows[0]
for r in rows:
    print(f"{r['grains']:>9,d} grains: {r['particle_steps_per_s']:.3e} particle-steps/s "
          f"({r['particle_steps_per_s'] / base['particle_steps_per_s']:.2f} of the smallest), "
          f"{r['bytes_per_grain']:.0f} bytes per grain in the simulation, max RSS {r['max_rss_mib']:.0f} MiB")
PY

echo "== 3. coupled transport step at u*/u_th = 3"
for t in 1 "$ncores"; do
  "$work/bench_coupled_step" --grains 10000 --lx 750 --u-star 3.94 --bed "$work/prep/coupled10k_bed.h5" \
    --state "$work/prep/coupled10k_u394.h5" --steps 1500 --repeat 3 --threads "$t" --label "$t thread(s)" 2>&1
done | tee "$out/coupled.txt"

echo "== 4. microbenchmarks"
"$work/bench_micro" --benchmark_min_time=0.2 2>&1 | tee "$out/micro.txt"

echo "== 5. the paper's case in steady transport (bench/paper_case.sh, one repeat)"
REPEAT=${REPEAT:-1} DURATION=${DURATION:-12} bash bench/paper_case.sh "$build/src/ripples" 2>&1 | tee "$out/paper_case.txt"
