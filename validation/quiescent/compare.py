#!/usr/bin/python3
"""The quiescent bed against the full model: the same measurements on independent beds with the
option and without, their means with the standard error of the scatter between beds, and the
difference in units of its error.

    /usr/bin/python3 validation/quiescent/compare.py [--by KEY REFERENCE] TRANSPORT_SWEEP... [sine=SINE_SWEEP]...

The arguments are the output folders of `ripples sweep` on transport.toml (and
transport_shallow.toml) and, after `sine=`, on sine.toml. The runs are grouped by their
[quiescent] settings and each group with the option is compared with the runs without it; with
`--by time.steps_per_contact 30`, by that key, each group against the runs at the value 30. Prints a Markdown report: scalars (q_s, phi_b, the reptation share, the bed's volume
fraction, the sine mode's growth rate and speed) and profiles (phi(z), the volume fraction, the hop
length distributions at the bed and at the upper level), each profile as chi2 per bin of the
difference against its error and the largest |difference| / error.
"""
import math
import sys
import tomllib
from pathlib import Path

import h5py
import numpy as np


QUIESCENT_KEYS = ("hold_depth", "wake_depth", "wake_load", "rest_time", "wake_distance")


def setting(cfg, by):
    """The group of a run: by a config key ("time.steps_per_contact = 30"), or by default by its
    [quiescent] settings ("off", or "on, hold_depth = 6, ...")."""
    q = cfg.get("quiescent", {})
    if by:
        table, key = by.split(".")
        return f"{by} = {cfg.get(table, {}).get(key):g}" + (", quiescent bed on" if q.get("enabled") else "")
    return ("on, " + ", ".join(f"{k} = {q[k]:g}" for k in QUIESCENT_KEYS if k in q)) if q.get("enabled") else "off"


def runs(sweeps, by=None):
    """{setting: [run folders]} of the finished runs of the sweeps."""
    out = {}
    for sweep in sweeps:
        for d in sorted(Path(sweep).iterdir()):
            if not (d / "summary.toml").exists():
                continue
            cfg = tomllib.loads((d / "config.toml").read_text())
            out.setdefault(setting(cfg, by), []).append(d)
    return out


def value(x):
    return x[0] if isinstance(x, list) else x


def scalars(d):
    s = tomllib.loads((d / "summary.toml").read_text())
    r = {}
    for key, name in [("q_s", "q_s [d sqrt(g d)]"), ("erosion_rate", "phi_b [sqrt(g d)]"),
                      ("reptation_share", "reptation share"),
                      ("sigma_profile", "growth rate [sqrt(g/d)]"), ("speed_profile", "speed [sqrt(g d)]")]:
        if key in s:
            r[name] = value(s[key])
    with h5py.File(d / "run.h5", "r") as f:
        g = f["diagnostics/summary"]
        vf = g["volume_fraction"][:]
        z_bed = float(g["z_bed"][0])
        z = f["diagnostics/z"][:]  # the profiles' bin centres
        inside = (z > 3) & (z < z_bed - 3)  # the bed's interior, away from the floor and the surface
        if inside.any():
            r["bed volume fraction"] = float(vf[inside].mean())
    return r


def profiles(d):
    """The profiles; phi(z) and the volume fraction from 3 d under the bed level up (the transport
    layer), and phi(z) deeper down apart (there it is the upward speed of the bed's vibrations,
    which held grains do not have)."""
    with h5py.File(d / "run.h5", "r") as f:
        g = f["diagnostics/summary"]
        z = f["diagnostics/z"][:]
        z_bed = float(g["z_bed"][0])
        top = z >= z_bed - 3
        deep = (z < z_bed - 3) & (z > 1)
        return {"phi(z), z > z_bed - 3": g["phi"][:][top], "volume fraction(z), z > z_bed - 3": g["volume_fraction"][:][top],
                "volume fraction(z), below": g["volume_fraction"][:][deep][::-1],
                "phi(z), 1 < z < z_bed - 3": g["phi"][:][deep][::-1],
                "hop lengths at the bed": g["psi_bed"][:], "hop lengths at the upper level": g["psi_upper"][:]}


def mean_se(xs):
    xs = np.asarray(xs, dtype=float)
    n = len(xs)
    return xs.mean(axis=0), (xs.std(axis=0, ddof=1) / math.sqrt(n) if n > 1 else np.full_like(xs.mean(axis=0), np.nan))


def report(sweeps, title, by=None, reference=None):
    """Every group against the reference group: "off", or with --by the group of `reference`."""
    groups = runs(sweeps, by)
    print(f"### {title} ({', '.join(map(str, sweeps))})\n")
    ref = "off" if not by else f"{by} = {reference}"
    off = groups.pop(ref, [])
    for name, on in sorted(groups.items()):
        compare(off, on, name, ref)


def moving(runs):
    """The runs in which transport started (q_s above 0.05 d sqrt(g d)); the others named."""
    kept = []
    for d in runs:
        q = scalars(d).get("q_s [d sqrt(g d)]", 0)
        if q == q and q > 0.05:
            kept.append(d)
        else:
            print(f"- left out: {d.name}, transport never started (q_s = {q:.3g})")
    return kept


def compare(off, on, name, ref):
    off, on = moving(off), moving(on)
    print(f"{name}: {len(on)} beds, against {len(off)} beds with {ref}.\n")
    if len(off) < 2 or len(on) < 2:
        print("Fewer than 2 finished beds in a group: no errors yet.\n")
        return
    print(f"| quantity | {ref} | {name} | difference / its error |")
    print("| --- | --- | --- | --- |")
    so = [scalars(d) for d in off]
    sn = [scalars(d) for d in on]
    for name in so[0]:
        if not all(name in s for s in so + sn):
            continue
        mo, eo = mean_se([s[name] for s in so])
        mn, en = mean_se([s[name] for s in sn])
        z = (mn - mo) / math.hypot(eo, en) if math.hypot(eo, en) > 0 else float("nan")
        print(f"| {name} | {mo:.4g} +- {eo:.2g} | {mn:.4g} +- {en:.2g} | {z:+.2f} |")
    po = [profiles(d) for d in off]
    pn = [profiles(d) for d in on]
    for name in po[0]:
        # (the height profiles reach bed surface + 200 d: their lengths differ by a few bins)
        n = min(len(p[name]) for p in po + pn)
        a = np.array([p[name][:n] for p in po])
        b = np.array([p[name][:n] for p in pn])
        mo, eo = mean_se(a)
        mn, en = mean_se(b)
        err = np.hypot(eo, en)
        use = err > 0
        if not use.any():
            continue
        zz = (mn - mo)[use] / err[use]
        print(f"| {name} | {use.sum()} bins | | chi2/bin {np.mean(zz ** 2):.2f}, largest {np.max(np.abs(zz)):.2f} |")
    print()


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    by = reference = None
    if args[0] == "--by":
        by, reference, args = args[1], args[2], args[3:]
    transport = [a for a in args if not a.startswith("sine=")]
    sine = [a[len("sine="):] for a in args if a.startswith("sine=")]
    if transport:
        report(transport, "Transport", by, reference)
    if sine:
        report(sine, "One sine-bed mode", by, reference)


if __name__ == "__main__":
    main()
