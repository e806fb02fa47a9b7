#!/usr/bin/env bash
# Soak test of checkpoint and restart (opt-in, docs/restart.md): the default case run for a long
# time while it is killed (SIGKILL, SIGTERM, SIGINT in turn) at random moments and resumed each
# time, then compared bit for bit with an uninterrupted run of the same case, run beside it.
#
#   bash scripts/soak.sh [BUILD_DIR] [DURATION] [INTERRUPTIONS]
#   SOAK_CASE=bench/cases/paper_soak.toml bash scripts/soak.sh build 60 50   # the paper's case
#
# DURATION: simulated time in sqrt(d/g) (default 3000: about an hour on the 2-core machine, where
# the two runs side by side did 400 sqrt(d/g) in 12 minutes under load); INTERRUPTIONS: how many
# times the run is stopped (default 6), spread evenly over DURATION at random moments. SOAK_CASE: a
# case file instead of the built-in case (its checkpoints must come more often than the
# interruptions, or a SIGKILL loses what was done since the last one). Output in BUILD_DIR/soak/ (kept: ref/ and test/ are complete runs).
# Exit 0 if the interrupted run ends identical to the uninterrupted one.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=${1:-build}
duration=${2:-3000}
interruptions=${3:-6}
ripples=$PWD/$build/src/ripples
[ -x "$ripples" ] || { echo "soak: $ripples not built (make build)"; exit 1; }
work=$PWD/$build/soak
rm -rf "$work"; mkdir -p "$work"
cd "$work"
export OMP_NUM_THREADS=1  # the same thread count in every process: bit for bit
set -m                     # background jobs with SIGINT not ignored

echo "soak: ${SOAK_CASE:-the default case}, duration $duration sqrt(d/g), $interruptions interruptions; $(date -u +%FT%TZ)"
start=$(date +%s)
case_arg=()
if [ -n "${SOAK_CASE:-}" ]; then case_arg=("$root/$SOAK_CASE"); [ -f "${case_arg[0]}" ] || { echo "soak: no case file $SOAK_CASE"; exit 1; }; fi
"$ripples" run "${case_arg[@]}" -o ref --duration "$duration" > ref.log 2>&1 &
ref_pid=$!

"$ripples" run "${case_arg[@]}" -o test --duration "$duration" > test.log 2>&1 &
pid=$!
signals=(KILL TERM KILL INT)
done_early=0
checkpoint_time() {
  /usr/bin/python3 -c "import h5py; print(float(h5py.File('test/checkpoint.h5','r').attrs['time']))" 2>/dev/null || echo 0
}
# Interruption i once the run is past (i + 1) / (INTERRUPTIONS + 2) of DURATION, then a random
# 0-9 s later (between checkpoints, at an unknown step).
for ((i = 0; i < interruptions; i++)); do
  target=$(( duration * (i + 1) / (interruptions + 2) ))
  while kill -0 "$pid" 2>/dev/null && [ ! -e test/checkpoint.h5 ]; do sleep 1; done
  while kill -0 "$pid" 2>/dev/null && /usr/bin/python3 -c "import sys; sys.exit(0 if $(checkpoint_time) < $target else 1)"; do
    sleep 2
  done
  sleep $(( RANDOM % 10 ))
  sig=${signals[$((i % ${#signals[@]}))]}
  if ! kill -0 "$pid" 2>/dev/null; then done_early=1; break; fi
  kill -"$sig" "$pid"
  rc=0; wait "$pid" || rc=$?
  t=$(/usr/bin/python3 -c "import h5py; print(round(float(h5py.File('test/checkpoint.h5','r').attrs['time']), 3))")
  # The killed run's files are readable: the checkpoint (above) and run.h5, every row the
  # checkpoint counts of every extendible dataset.
  /usr/bin/python3 - test <<'PY' || { echo "soak: after interruption $((i + 1)) the files are not readable"; exit 1; }
import sys, h5py
c = h5py.File(sys.argv[1] + "/checkpoint.h5", "r")
names = c["run_output/extendible"][()]
names = (names.decode() if isinstance(names, bytes) else names).split()
f = h5py.File(sys.argv[1] + "/run.h5", "r")
for n, r in zip(names, c["run_output/rows"][:]):
    assert f[n].shape[0] >= r, (n, f[n].shape, r)
    f[n][:r]
PY
  echo "soak: interruption $((i + 1)): SIG$sig, exit code $rc, last checkpoint at t = $t; files readable; resuming"
  case $sig in
    KILL) [ "$rc" = 137 ] || { echo "soak: SIGKILL gave exit code $rc"; exit 1; } ;;
    TERM) [ "$rc" = 143 ] || { echo "soak: SIGTERM gave exit code $rc, expected 143"; tail test.log; exit 1; } ;;
    INT) [ "$rc" = 130 ] || { echo "soak: SIGINT gave exit code $rc, expected 130"; tail test.log; exit 1; } ;;
  esac
  "$ripples" resume test >> test.log 2>&1 &
  pid=$!
done
[ "$done_early" = 0 ] || echo "soak: the run ended before interruption $((i + 1)); raise DURATION"
wait "$pid" || { echo "soak: the resumed run failed"; tail test.log; exit 1; }
wait "$ref_pid" || { echo "soak: the uninterrupted run failed"; tail ref.log; exit 1; }
echo "soak: both runs done in $(( $(date +%s) - start )) s"
grep -h "largest overlap" ref.log | tail -1
/usr/bin/python3 "$root/tests/data/cli/compare_runs.py" ref test --checkpoint
echo "soak: passed: $i interruptions, the resumed run is bit for bit the uninterrupted one"
