#!/usr/bin/env bash
# Transport end to end: `ripples sweep` of two small wind-blown runs in parallel (resumed: a second
# call runs nothing), their summary table, and the diagnostics in run.h5 checked against each other:
# in steady transport the landing rate counted by hop crossings at a level equals the upward flux
# density phi(z) measured from the velocities there (two independent estimators of one flux).
# Then `ripples threshold` on three runs, end to end (the fit itself is tested in unit/test_threshold).
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cp "$data/cli/small_transport.toml" "$work/"
cat > "$work/sweep.toml" <<'TOML'
case = "small_transport.toml"
[set]
"time.duration" = 40
[grid]
"wind.u_star" = [7, 9]
TOML
"$ripples" sweep "$work/sweep.toml" -o "$work/out" -j 2 > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
grep -q "2 run, 0 already finished, 0 failed" "$work/log" || { cat "$work/log"; exit 1; }
"$ripples" sweep "$work/sweep.toml" -o "$work/out" -j 2 > "$work/log2" 2>&1 || { cat "$work/log2"; exit 1; }
grep -q "0 run, 2 already finished" "$work/log2" || { echo "second sweep ran again:"; cat "$work/log2"; exit 1; }
/usr/bin/python3 - "$work/out" <<'PY'
import csv, os, sys, h5py, numpy as np
out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "summary.csv"))))
assert [r["wind.u_star"] for r in rows] == ["7", "9"], rows
assert all(r["finished"] == "1" for r in rows)
q = [float(r["q_s"]) for r in rows]
assert q[1] > q[0] > 0, q  # more wind, more transport
with h5py.File(os.path.join(out, "summary.h5"), "r") as f:
    assert np.allclose(f["results/q_s"][:], q, rtol=1e-9)
    assert list(f["parameters/wind.u_star"][:]) == [7, 9]
for r in rows:
    with h5py.File(os.path.join(out, r["run"], "run.h5"), "r") as f:
        d, s = f["diagnostics"], f["diagnostics/summary"]
        # The horizontal flux density integrates to q_s (same samples: to round-off).
        assert abs(s["flux"][:].sum() * (d["z"][1] - d["z"][0]) - s["q_s"][0]) < 1e-9 * abs(s["q_s"][0])
        # Landing rate at each level 1-6 d above the bed against phi at the level (mean of the two
        # slabs beside it): two estimators of one flux. Their block errors are combined as if
        # independent (they are positively correlated, so this is generous) at 3 sigma, plus 5 % for
        # crossings missed between samples (every 5 steps) and the slab's offset from the level.
        levels, landing, phi = d["levels"][:], s["landing_rate"][:], s["phi"][:]
        el, ephi = s["landing_rate_error"][:], s["phi_error"][:]
        dz, zb = d["z"][1] - d["z"][0], s["z_bed"][0]
        checked = 0
        for k, z in enumerate(levels):
            if 1 <= z - zb <= 6:
                j = int(round(z / dz))
                ref = 0.5 * (phi[j - 1] + phi[j])
                eref = 0.5 * np.hypot(ephi[j - 1], ephi[j])
                tol = 3 * np.hypot(el[k], eref) + 0.05 * ref
                assert abs(landing[k] - ref) < tol, (r["run"], z - zb, landing[k], ref, tol)
                checked += 1
        assert checked >= 8, checked
print("sweep: 2 runs, summary, resume, flux identities: passed")
PY
# From a spun-up state (--spin-up) and for 200 sqrt(d/g): at 60, q_s was still relaxing from the spin-up
# wind (u_* = 7: -1.8 +- 0.1 over the run; 9: +2.3 +- 0.4), and
# the drift test (docs/transport.md) rightly calls such runs not steady.
"$ripples" threshold "$data/cli/small_transport.toml" -o "$work/th" --u-star 7 8 9 --duration 200 --spin-up 8 -j 2 > "$work/log3" 2>&1 \
  || { cat "$work/log3"; exit 1; }
grep -q "^u_th = " "$work/log3" || { cat "$work/log3"; exit 1; }
/usr/bin/python3 - "$work/th/threshold.toml" <<'PY'
import sys, tomllib
t = tomllib.load(open(sys.argv[1], "rb"))
u, e = t["u_threshold"]
# Three short runs of a small bed from a spun-up state: u_th must come out positive and below the smallest u_* used.
assert 0 < u < 7 and e > 0, (u, e)
assert t["density_ratio"] == 500 and t["reynolds"] == 22
assert sum(p["used"] for p in t["point"]) >= 2
print(f"threshold: u_th = {u:.3f} +- {e:.3f}: passed")
PY

# The threads of a sweep's runs come from the cores it may run on: restricted to one CPU by
# taskset, one run at a time gets one thread (on a 2-core machine, unrestricted, it would get 2).
printf 'case = "%s"\njobs = 1\n[set]\n"time.duration" = 0.2\n[grid]\n"bed.seed" = [3]\n' "$data/cli/small_transport.toml" > "$work/one_cpu.toml"
taskset -c 0 "$ripples" sweep "$work/one_cpu.toml" -o "$work/one_cpu" > "$work/log4" 2>&1 || { cat "$work/log4"; exit 1; }
grep -q "1 at once (1 thread each)" "$work/log4" || { cat "$work/log4"; exit 1; }
echo "sweep under taskset: 1 thread a run: passed"
