#!/usr/bin/env bash
# SIGINT and SIGTERM (docs/restart.md): the run writes a final checkpoint at the end of the current
# step and exits with 130 / 143, run.h5 closed and valid; `ripples resume` then ends bit for bit
# identical to an uninterrupted run. A second ripples run on the same folder discards the old
# checkpoint; a resume with a changed configuration is refused (exit 2).
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
set -m  # background jobs in their own process group, with SIGINT not ignored
cp "$data/cli/restart_case.toml" "$work/case.toml"
"$ripples" bed "$data/cli/small_bed.toml" -o "$work/bed.h5" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
cd "$work"
"$ripples" run case.toml -o ref > ref.log 2>&1 || { cat ref.log; exit 1; }
passed=0
for sig in INT TERM; do
  expected=$([ $sig = INT ] && echo 130 || echo 143)
  rm -rf s
  "$ripples" run case.toml -o s > s.log 2>&1 &
  pid=$!
  waited=0
  # The signal goes once the run has written its second checkpoint (t = 1: checkpoints are
  # renamed into place, so the file's inode changes), not after a sleep: on a loaded machine the
  # run has then taken steps, on a fast one it is far from its end (t = 40). The run may die or
  # hang before: say so.
  first=""
  while :; do
    kill -0 "$pid" 2>/dev/null || { echo "the run ended before its second checkpoint:"; tail -5 s.log; exit 1; }
    waited=$((waited + 1)); [ "$waited" -lt 2400 ] || { echo "no second checkpoint after 120 s"; kill -9 "$pid"; exit 1; }
    now=$(stat -c %i s/checkpoint.h5 2>/dev/null || true)
    if [ -n "$now" ]; then
      [ -z "$first" ] && first=$now
      [ "$now" != "$first" ] && break
    fi
    sleep 0.05
  done
  kill -$sig "$pid"
  rc=0; wait "$pid" || rc=$?
  [ "$rc" = "$expected" ] || { echo "SIG$sig: exit code $rc, expected $expected"; cat s.log; exit 1; }
  grep -q "stopped at t = .* by signal" s.log || { echo "SIG$sig: no stop message"; cat s.log; exit 1; }
  # run.h5 was closed: h5dump reads it whole; the checkpoint is of the step the signal stopped at.
  h5dump -H s/run.h5 > /dev/null || { echo "SIG$sig: h5dump cannot read run.h5"; exit 1; }
  /usr/bin/python3 - s <<'PY'
import sys, re, h5py
d = sys.argv[1]
c = h5py.File(d + "/checkpoint.h5", "r")
f = h5py.File(d + "/run.h5", "r")
log = open(d + "/../s.log").read()
step = int(re.search(r"\(step (\d+)\) by signal", log).group(1))
assert c.attrs["step"] == step, (c.attrs["step"], step)
assert 0 < c.attrs["time"] < 20
assert f["timeseries/time"][-1] <= c.attrs["time"] + 1e-12
print(f"checkpoint at step {step}, run.h5 valid")
PY
  "$ripples" resume s > r.log 2>&1 || { echo "SIG$sig: resume failed"; cat r.log; exit 1; }
  /usr/bin/python3 "$data/cli/compare_runs.py" ref s --checkpoint
  passed=$((passed + 1))
done
# Checkpoints by wall-clock time alone: several within a run of a few seconds.
sed 's/^checkpoint_interval = 1/checkpoint_interval = 0\ncheckpoint_wall_interval = 0.3/' case.toml > wall.toml
"$ripples" run wall.toml -o w > w.log 2>&1 || { cat w.log; exit 1; }
n=$(sed -n 's/.*; \([0-9]*\) checkpoints in .*/\1/p' w.log)
[ "${n:-0}" -ge 3 ] || { echo "wall-clock checkpoints: $n in a run of several seconds"; cat w.log; exit 1; }
echo "$n checkpoints by wall-clock time"
passed=$((passed + 1))
# A changed configuration is refused, naming the key.
sed -i 's/^u_star = 9.0/u_star = 8.0/' s/config.toml
rc=0; "$ripples" resume s > c.log 2>&1 || rc=$?
[ "$rc" = 2 ] && grep -q "u_star = 8.0" c.log || { echo "changed config: exit $rc"; cat c.log; exit 1; }
rc=0; "$ripples" resume nowhere > n.log 2>&1 || rc=$?
[ "$rc" = 3 ] && grep -q "no checkpoint" n.log || { echo "missing checkpoint: exit $rc"; cat n.log; exit 1; }
echo "$((passed + 2)) passed, 0 failed"
