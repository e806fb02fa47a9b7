#!/usr/bin/env bash
# The slab decomposition against OpenMP threads, in one invocation, alternated, each REPS times:
#   bed45k (the settled bed of bench_bed45k): 1 thread, 2 threads (OpenMP, one process),
#     2 ranks x 1 thread (MPI), and LAMMPS on 2 ranks;
#   the paper's case in transport (bench_mpi_transport from a saved transport state, the engine
#     alone): 1 thread, 2 threads, 2 ranks x 1 thread.
#   bash bench/run_mpi.sh [BUILD_DIR]
# Environment: BENCH_STEPS (bed45k's timed steps, default 3000), REPS (default 3), SKIP_LAMMPS=1,
# PAPER_STATE (default build/bench/prep/paper_u3/final_bed.h5, made by bench/paper_case.sh;
# skipped when missing), TRANSPORT_TIME (timed simulated time, default 5).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
steps=${BENCH_STEPS:-3000}
reps=${REPS:-3}
work=$build/bench/prep
mkdir -p "$work"
bed=$work/bed45k_bed.h5
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
echo "machine: $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cores), $(date -u +%Y-%m-%d), commit $(git rev-parse --short HEAD)"
# The bed once, serially (a run under mpirun would pour it on every rank).
[ -e "$bed" ] || OMP_NUM_THREADS=2 "$build/bench/bench_bed45k" --bed "$bed" --steps 10 --threads 1 > /dev/null
out=$build/bench/mpi.jsonl
: > "$out"
for r in $(seq "$reps"); do
  OMP_NUM_THREADS=1 "$build/bench/bench_bed45k" --bed "$bed" --steps "$steps" --threads 1 2 --skin 0.2 --sort-every 1000 >> "$out"
  OMP_NUM_THREADS=1 mpirun --oversubscribe --bind-to core -np 2 "$build/bench/bench_bed45k" --bed "$bed" --steps "$steps" \
    --threads 1 --skin 0.2 --sort-every 1000 >> "$out"
  if [ "${SKIP_LAMMPS:-0}" != 1 ]; then
    perf=$(OMP_NUM_THREADS=1 mpirun --oversubscribe -np 2 lmp -in bench/lammps/bed45k.in -var nrun "$steps" -log none 2>&1 \
      | grep "^Performance:" | tail -1)
    ts=$(printf '%s\n' "$perf" | sed -n 's/.*, \([0-9.]*\) timesteps\/s.*/\1/p')
    echo "{\"code\": \"lammps\", \"ranks\": 2, \"threads\": 1, \"particle_steps_per_s\": $(awk -v t="$ts" 'BEGIN{print t*45000}')}" >> "$out"
  fi
  state=${PAPER_STATE:-$build/bench/prep/paper_u3/final_bed.h5}
  if [ -f "$state" ]; then
    tr=(--case cases/paper_emergence_u3.toml --state "$state" --time "${TRANSPORT_TIME:-5}")
    for nt in 1 2; do
      OMP_NUM_THREADS=$nt "$build/bench/bench_mpi_transport" "${tr[@]}" --threads "$nt" | sed 's/"code": "ripples"/"code": "transport"/' >> "$out"
    done
    OMP_NUM_THREADS=1 mpirun --oversubscribe --bind-to core -np 2 "$build/bench/bench_mpi_transport" "${tr[@]}" \
      | sed 's/"code": "ripples"/"code": "transport"/' >> "$out"
  fi
done
/usr/bin/python3 - "$out" <<'PY'
import json, sys, statistics as st
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
groups = {}
for r in rows:
    key = (r["code"], r.get("ranks", 1), r["threads"])
    groups.setdefault(key, []).append(r)
print(f"{'code':9} {'ranks':>5} {'threads':>7} {'particle-steps/s':>22} {'comm share (rank 0)':>20} {'bytes/step (rank 0)':>20}")
for key, rs in groups.items():
    base = st.median(r["particle_steps_per_s"] for r in groups[(key[0] if key[0] != "lammps" else "ripples", 1, 1)])
    ps = [r["particle_steps_per_s"] for r in rs]
    comm = [r.get("comm_share_rank0", 0) for r in rs]
    by = [r.get("bytes_per_step_rank0", 0) for r in rs]
    print(f"{key[0]:9} {key[1]:5d} {key[2]:7d} {st.median(ps):12.3e} (x{st.median(ps)/base:4.2f}) "
          f"{st.median(comm):20.3f} {st.median(by):20.0f}   runs: {', '.join(f'{p:.3e}' for p in ps)}"
          + (f"; sqrt(d/g) per s: {st.median(r['sim_time_per_s'] for r in rs):.3f}" if key[0] == "transport" else ""))
PY
