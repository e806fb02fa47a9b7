#!/usr/bin/env bash
# A numerical fault (docs/restart.md): a time step near the contact time makes grains overlap far
# beyond checks.max_overlap within a few steps; the run stops with exit code 3 and a message naming
# the grains, the time, the step and the cause, and the last checkpoint (t = 0) is left as it was.
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
"$ripples" bed "$data/cli/small_bed.toml" -o "$work/bed.h5" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
sed 's/^duration = .*/duration = 5\ndt = 0.02/' "$data/cli/restart_case.toml" > "$work/case.toml"
cd "$work"
rc=0; "$ripples" run case.toml -o f > f.log 2>&1 || rc=$?
[ "$rc" = 3 ] || { echo "exit code $rc, expected 3"; cat f.log; exit 1; }
for part in "numerical fault at t = " ", step " "grain id " "overlap by " "checks.max_overlap = 0.6 d" \
            "time step is too large for the stiffness: dt = 0.02, t_c = " \
            "lower time.dt or raise time.steps_per_contact" "last checkpoint, at t = 0 (step 0), is kept in f/checkpoint.h5"; do
  grep -qF "$part" f.log || { echo "the message lacks \"$part\":"; cat f.log; exit 1; }
done
/usr/bin/python3 - <<'PY'
import h5py, numpy as np
c = h5py.File("f/checkpoint.h5", "r")
assert c.attrs["step"] == 0, c.attrs["step"]
assert np.all(np.isfinite(c["simulation/grains/vx"][:]))
h5py.File("f/run.h5", "r")
PY
echo "1 passed, 0 failed"
