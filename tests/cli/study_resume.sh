#!/usr/bin/env bash
# Interrupted points of a study resume from their checkpoints (docs/transport.md "Sweeps",
# docs/cluster.md): a sweep stopped by SIGTERM to its process group (as a Slurm time limit or a
# Ctrl-C stops it) mid-run and run again continues its points with `ripples resume`, and each
# point's run.h5 and final checkpoint are the uninterrupted sweep's bit for bit, its summary the
# same; the same for one point run as a Slurm array task (--point 1, the array script run by hand).
# A damaged checkpoint is named in the point's log and the point starts over, to the same result;
# a checkpoint of another case (the study's duration changed) is not resumed either.
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
set -m  # background jobs in their own process group, which the stop signal goes to
fail() { echo "$1"; [ -z "${2:-}" ] || cat "$2"; exit 1; }
cp "$data/cli/restart_case.toml" "$work/case.toml"
"$ripples" bed "$data/cli/small_bed.toml" -o "$work/bed.h5" > "$work/bed.log" 2>&1 || fail "bed" "$work/bed.log"
cd "$work"
cat > sweep.toml <<'TOML'
case = "case.toml"
jobs = 2
[set]
"time.duration" = 20
[grid]
"wind.u_star" = [8, 9]
TOML
p0=000_u_star=8 p1=001_u_star=9
"$ripples" sweep sweep.toml -o ref > ref.log 2>&1 || fail "the uninterrupted sweep failed" ref.log

# Starts "$@" in the background and stops its process group with SIGTERM once every point folder
# given in $POINTS has written its second checkpoint (t = 1: the run is under way, past its first
# rows); then waits until each of those points has checkpointed and exited (exit code 143).
interrupt() {
  "$@" > int.log 2>&1 &
  local pid=$! waited=0 d
  declare -A first=()
  for d in $POINTS; do
    until [ -e "$d/checkpoint.h5" ] && [ -n "${first[$d]:-}" ] && [ "$(stat -c %i "$d/checkpoint.h5")" != "${first[$d]}" ]; do
      [ -z "${first[$d]:-}" ] && [ -e "$d/checkpoint.h5" ] && first[$d]=$(stat -c %i "$d/checkpoint.h5")
      kill -0 "$pid" 2>/dev/null || fail "the study ended before $d was interrupted" int.log
      [ ! -e "$d/summary.toml" ] || fail "$d finished before it was interrupted: the case is too short" int.log
      waited=$((waited + 1)); [ "$waited" -lt 3000 ] || { kill -9 -- -"$pid"; fail "no second checkpoint of $d in 60 s" int.log; }
      sleep 0.02
    done
  done
  kill -TERM -- -"$pid"
  wait "$pid" || true
  waited=0
  for d in $POINTS; do
    until grep -q "stopped at t = .* by signal 15" "$d/log.txt"; do
      ! grep -q "ripples: error" "$d/log.txt" || fail "$d failed instead of stopping" "$d/log.txt"
      waited=$((waited + 1)); [ "$waited" -lt 1200 ] || fail "$d did not stop in 60 s" "$d/log.txt"
      sleep 0.05
    done
    [ ! -e "$d/summary.toml" ] || fail "$d finished although interrupted" "$d/log.txt"
  done
}
same_point() {  # run folder $1 is the reference's $2 bit for bit, its summary too
  /usr/bin/python3 "$data/cli/compare_runs.py" "ref/$2" "$1" --checkpoint || fail "$1 differs from ref/$2" "$1/log.txt"
  cmp "ref/$2/summary.toml" "$1/summary.toml" || fail "$1: summary.toml differs"
}

# A local sweep, both points interrupted, run again.
POINTS="s/$p0 s/$p1" interrupt "$ripples" sweep sweep.toml -o s
"$ripples" sweep sweep.toml -o s > s.log 2>&1 || fail "the sweep run again failed" s.log
grep -q "2 to run (2 from their checkpoint)" s.log || fail "the points were not resumed" s.log
for p in $p0 $p1; do
  grep -q "^\[sweep\] resumed $p from t = " s.log || fail "no progress line of $p resumed" s.log
  grep -q "^\[sweep\] resumed from t = " "s/$p/log.txt" || fail "$p's log" "s/$p/log.txt"
  grep -q "^\[resume\] .* from t = " "s/$p/log.txt" || fail "$p was not run by ripples resume" "s/$p/log.txt"
  grep -q "stopped at t = " "s/$p/log.txt" || fail "$p's log lost its first part" "s/$p/log.txt"
  same_point "s/$p" "$p"
done
cmp ref/summary.csv s/summary.csv || fail "summary.csv differs"
echo "sweep interrupted and run again: both points resumed, bit for bit: passed"

# A point as a Slurm array task (the array script's command), interrupted, submitted again.
"$ripples" sweep sweep.toml -o p --slurm > gen.log 2>&1 || fail "--slurm" gen.log
POINTS="p/$p1" SLURM_ARRAY_TASK_ID=1 SLURM_CPUS_PER_TASK=1 interrupt bash p/slurm/array.sbatch
SLURM_ARRAY_TASK_ID=1 SLURM_CPUS_PER_TASK=1 bash p/slurm/array.sbatch > task1.log 2>&1 || fail "task 1 again" task1.log
grep -q -- "--point 1: finished p/$p1 (resumed from t = " task1.log || fail "task 1 did not resume" task1.log
same_point "p/$p1" "$p1"
echo "array task interrupted and submitted again: resumed, bit for bit: passed"

# A damaged checkpoint: named in the log, the point starts over (the same run).
POINTS="p/$p0" SLURM_ARRAY_TASK_ID=0 SLURM_CPUS_PER_TASK=1 interrupt bash p/slurm/array.sbatch
size=$(stat -c %s "p/$p0/checkpoint.h5")
printf '\xff\xfe' | dd of="p/$p0/checkpoint.h5" bs=1 seek=$((size / 2)) conv=notrunc status=none
"$ripples" sweep sweep.toml -o p --point 0 > task0.log 2>&1 || fail "task 0 again" task0.log
grep -q "started $p0 over: its checkpoint cannot be resumed" task0.log || fail "no start-over line" task0.log
grep -q "checkpoint.h5 cannot be resumed (.*): the run starts over" "p/$p0/log.txt" || fail "log" "p/$p0/log.txt"
! grep -q "^\[resume\]" "p/$p0/log.txt" || fail "a damaged checkpoint was resumed" "p/$p0/log.txt"
same_point "p/$p0" "$p0"
"$ripples" sweep sweep.toml -o p --gather > gather.log 2>&1 || fail "gather" gather.log
cmp ref/summary.csv p/summary.csv || fail "the gathered summary.csv differs"
echo "damaged checkpoint: named, started over, the same run: passed"

# A checkpoint of another case: the study's duration changed; the point starts over.
sed 's/"time.duration" = 20/"time.duration" = 2/' sweep.toml > short.toml
POINTS="c/$p0" interrupt "$ripples" sweep sweep.toml -o c --point 0
"$ripples" sweep short.toml -o c --point 0 > c.log 2>&1 || fail "the changed study failed" c.log
grep -q "cannot be resumed (it is of another case: in \[time\]: now \"duration = 2" "c/$p0/log.txt" \
  || fail "another case" "c/$p0/log.txt"
echo "checkpoint of another case: started over: passed"
echo "4 passed, 0 failed"
