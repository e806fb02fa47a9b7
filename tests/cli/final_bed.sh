#!/usr/bin/env bash
# final_bed.h5 (docs/beds.md): the state a run ends in, as a bed file: its grains (positions,
# velocities, spins, sizes, fixed flags, ids) are the final checkpoint's bit for bit, its contact
# springs are those in contact, its box is the run's; and a run from it (bed.source = "file")
# starts from exactly those grains.
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
cd "$work"
"$ripples" run "$data/cli/small_transport.toml" -o r --duration 2 > r.log 2>&1 || { cat r.log; exit 1; }
printf '[domain]\nlx = 40\nheight = 200\n[bed]\nsource = "file"\nfile = "r/final_bed.h5"\n[time]\nduration = 0\n[wind]\nu_star = 6\n[output]\nsnapshot_interval = 0.1\nprogress_interval = 0\n' > from.toml
"$ripples" run from.toml -o s > s.log 2>&1 || { cat s.log; exit 1; }
/usr/bin/python3 - <<'PY'
import h5py, numpy as np
f = h5py.File("r/final_bed.h5", "r")
c = h5py.File("r/checkpoint.h5", "r")
g, s = f["grains"], c["simulation/grains"]
assert f.attrs["lx"] == 40 and f.attrs["height"] == 200, dict(f.attrs)
order = np.argsort(s["id"][:])
fo = np.argsort(g["id"][:])
for name in ("x", "z", "vx", "vz", "omega", "fixed", "id"):
    a, b = g[name][:][fo], s[name][:][order]
    assert a.dtype == b.dtype or name == "fixed", (name, a.dtype, b.dtype)
    assert np.array_equal(a, b), name
assert np.array_equal(g["diameter"][:][fo], 2 * s["radius"][:][order]), "diameter"
# The run from it starts from those grains: its first snapshot is the bed.
r = h5py.File("s/run.h5", "r")
snap = r["snapshots"][sorted(r["snapshots"])[0]]
pos = snap["position"][:]
ids = snap["id"][:]
so = np.argsort(ids)
assert np.array_equal(pos[so, 0], g["x"][:][fo]) and np.array_equal(pos[so, 2], g["z"][:][fo]), "the run from it moved the grains"
print(f"final_bed.h5: {len(fo)} grains as the checkpoint's, {len(f['contacts/spring'][:]) if 'spring' in f['contacts'] else 0} springs; a run from it starts there: passed")
PY
