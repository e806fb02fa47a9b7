#!/usr/bin/env bash
# The wind profiles of run.h5 (docs/wind.md): /profiles holds one row per output.profile_interval
# on the column's nodes /profiles/z; /profiles_mean is the mean of the rows from
# output.average_start on (profiles_mean_samples of them); at every row tau_p + tau_f is the
# imposed stress rho_f u_*^2 (the momentum balance of the column), u grows with height, and phi
# (the volume fraction on /profiles/phi_z) is the bed's below its surface and 0 high above it.
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
cd "$work"
"$ripples" run "$data/cli/small_transport.toml" -o r > r.log 2>&1 || { cat r.log; exit 1; }
/usr/bin/python3 - <<'PY'
import h5py, numpy as np
f = h5py.File("r/run.h5", "r")
p, m = f["profiles"], f["profiles_mean"]
t = p["time"][:]
z = p["z"][:]
assert len(t) >= 20 and np.all(np.diff(t) > 0), t  # duration 20, profile_interval 1
for name in ("u", "l", "tau_p", "tau_f"):
    assert p[name].shape == (len(t), len(z)), (name, p[name].shape)
after = t >= 10 - 1e-9  # average_start = 10
n = int(f.attrs["profiles_mean_samples"])
assert n == after.sum(), (n, after.sum())
for name in ("u", "l", "tau_p", "tau_f", "phi"):
    mean = p[name][:][after].mean(axis=0)
    assert np.allclose(m[name][:], mean, rtol=1e-12, atol=1e-15), name
tau0 = f.attrs["rho_f"] * f.attrs["u_star"] ** 2
total = p["tau_p"][:] + p["tau_f"][:]
assert np.allclose(total, tau0, rtol=1e-12, atol=1e-15 * tau0), abs(total - tau0).max()
u = p["u"][:]
assert np.all(np.diff(u, axis=1) >= -1e-12), "u decreases with height"
phi = p["phi"][:]
pz = p["phi_z"][:]
bed = f["diagnostics/summary/z_bed"][0]
assert np.all(phi[:, pz < bed - 3].mean(axis=1) > 0.4), "phi inside the bed"
assert np.all(phi[:, pz > bed + 40] < 0.01), "phi high above the bed"
print(f"profiles: {len(t)} rows on {len(z)} nodes, the mean of {n}, tau_p + tau_f = rho_f u*^2: passed")
PY
