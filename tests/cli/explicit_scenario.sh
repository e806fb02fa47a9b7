#!/usr/bin/env bash
# An explicit scenario end to end: listed grains, tracked trajectories against free flight.
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$ripples" run "$data/cli/falling_grain.toml" --output "$work/out" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
/usr/bin/python3 - "$work/out/run.h5" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
tr = f["tracks"]
assert list(tr["ids"][:]) == [0, 1], tr["ids"][:]
t, x, z, vx, w = tr["time"][:], tr["x"][:], tr["z"][:], tr["vx"][:], tr["omega"][:]
assert len(t) >= 60, len(t)
# Velocity Verlet is exact for a constant force: only rounding separates it from the closed form.
err_z = np.max(np.abs(z[:, 0] - (50 - t**2 / 2)))
err_x = np.max(np.abs(x[:, 1] - np.mod(9 + 2 * t, 10)))
assert err_z < 1e-9, err_z
assert err_x < 1e-9, err_x
assert np.all(vx[:, 1] == 2.0) and np.all(w[:, 1] == 3.0)
assert abs(t[-1] - 3.0) < 0.051, t[-1]
print("3 passed, 0 failed")
PY
