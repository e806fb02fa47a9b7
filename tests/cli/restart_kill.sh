#!/usr/bin/env bash
# SIGKILL at random moments (docs/restart.md): after every kill the last complete checkpoint loads
# and run.h5 opens (h5py) with at least the rows the checkpoint counts; `ripples resume` goes on
# from it; the run killed 8 times ends bit for bit identical to an uninterrupted one.
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
RANDOM=7  # the same kill delays every run (where they fall still depends on the machine's speed)
cp "$data/cli/restart_case.toml" "$work/case.toml"
"$ripples" bed "$data/cli/small_bed.toml" -o "$work/bed.h5" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
(cd "$work" && "$ripples" run case.toml -o ref > ref.log 2>&1) || { cat "$work/ref.log"; exit 1; }

check_after_kill() {  # the checkpoint loads; run.h5 opens and holds its rows
  /usr/bin/python3 - "$work/k" <<'PY'
import sys, h5py
d = sys.argv[1]
c = h5py.File(d + "/checkpoint.h5", "r")
assert c.attrs["format"] in (b"ripples-checkpoint", "ripples-checkpoint")
for name in ("x", "z", "vx", "vz", "omega", "fx", "fz", "torque", "id"):
    assert c["simulation/grains/" + name].shape == (331,), name
names = c["run_output/extendible"][()]
names = (names.decode() if isinstance(names, bytes) else names).split()
rows = c["run_output/rows"][:]
f = h5py.File(d + "/run.h5", "r")
for n, r in zip(names, rows):
    assert f[n].shape[0] >= r, (n, f[n].shape, r)
    f[n][:r]  # readable
print(f"t = {c.attrs['time']:.3f}: checkpoint loads, run.h5 holds its {len(names)} datasets' rows")
PY
}

cd "$work"
"$ripples" run case.toml -o k > k.log 2>&1 &
pid=$!
kills=0
for i in 1 2 3 4 5 6 7 8; do
  # The first kill only once a checkpoint exists (before it there is nothing to resume).
  waited=0
  while [ ! -e k/checkpoint.h5 ]; do  # the run may die or hang before its first checkpoint: say so
    kill -0 "$pid" 2>/dev/null || { echo "the run ended before its first checkpoint:"; tail -5 k.log; exit 1; }
    waited=$((waited + 1)); [ "$waited" -lt 1200 ] || { echo "no checkpoint after 60 s"; kill -9 "$pid"; exit 1; }
    sleep 0.05
  done
  sleep "0.$((RANDOM % 8 + 1))$((RANDOM % 10))"
  if kill -9 "$pid" 2>/dev/null; then kills=$((kills + 1)); fi
  wait "$pid" 2>/dev/null || true
  check_after_kill || { echo "after kill $i:"; tail -5 k.log; exit 1; }
  "$ripples" resume k >> k.log 2>&1 &
  pid=$!
done
wait "$pid" || { echo "the last resume failed:"; tail -5 k.log; exit 1; }
echo "$kills kills"
[ "$kills" -ge 5 ] || { echo "only $kills kills landed before the run ended: the case is too short"; exit 1; }
/usr/bin/python3 "$data/cli/compare_runs.py" ref k --checkpoint
echo "1 passed, 0 failed"
