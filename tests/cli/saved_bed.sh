#!/usr/bin/env bash
# A bed built and saved once (`ripples bed`), then a run that starts from it (bed.source = "file").
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$ripples" bed "$data/cli/small_bed.toml" -o "$work/bed.h5" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
# The same box, the bed read from the file.
printf '[domain]\nlx = 30\nheight = 60\n[bed]\nsource = "file"\nfile = "bed.h5"\n[time]\nduration = 0.5\n[wind]\nenabled = false\n[output]\nsnapshot_interval = 0.25\nprogress_interval = 0\n' > "$work/from_file.toml"
(cd "$work" && "$ripples" run from_file.toml --output out > log2 2>&1) || { cat "$work/log2"; exit 1; }
/usr/bin/python3 - "$work/bed.h5" "$work/out/run.h5" <<'PY'
import sys, h5py, numpy as np
bed, run = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
snaps = sorted(run["snapshots"])
first = run["snapshots"][snaps[0]]
assert first.attrs["step"] == 0
# Grains by id: the run re-sorts them by cell (neighbor.sort_every), which changes their order.
def by_id(g, name):
    return g[name][:][np.argsort(g["id"][:])]
pos = by_id(first, "position")
# The run starts exactly from the saved bed.
bx, bz = by_id(bed["grains"], "x"), by_id(bed["grains"], "z")
assert np.array_equal(pos[:, 0], bx) and np.array_equal(pos[:, 2], bz)
assert np.array_equal(by_id(first, "diameter"), by_id(bed["grains"], "diameter"))
# A settled bed stays settled: no grain moves by more than a hundredth of a diameter in 0.5.
last = by_id(run["snapshots"][snaps[-1]], "position")
dx = np.abs(last[:, 0] - pos[:, 0]); dx = np.minimum(dx, 30 - dx)
assert np.max(np.hypot(dx, last[:, 2] - pos[:, 2])) < 0.01, np.max(dx)
cfg = run["config"][()]
cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
assert 'source = "file"' in cfg
print("4 passed, 0 failed")
PY
