#!/usr/bin/env python3
"""Compares two run folders of the same case to round-off: a run on several MPI ranks against
the serial one, or a run resumed on another rank count. run.h5 must hold the same datasets with
the same shapes; the numbers must agree to a relative (and absolute, near zero) tolerance; the
step numbers exactly. Snapshots and tracks are matched by grain id (several
ranks write the grains in id order, a serial run in its own sorted order). The contact counts may
differ by 2 (a pair at the edge of touching; a decomposition that counts pairs twice is off by
hundreds). final_bed.h5 and
summary.toml, when present, must be present in both.
Exit 0 if they agree, 1 with the first disagreements listed otherwise.
Usage: compare_roundoff.py REF_DIR TEST_DIR [RTOL]"""
import sys
from pathlib import Path

import h5py
import numpy as np

# Datasets that hold whole-run fits or error estimates of few samples, or a dominant mode chosen
# among near-equal ones: a round-off difference may move them by more than round-off.
SKIP_PREFIXES = ("bed_analysis/summary", "diagnostics/summary", "config")
EXACT = ("timeseries/step",)
COUNTS = {"timeseries/contacts": 2}


def datasets(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj) if isinstance(obj, h5py.Dataset) else None)
    return out


def by_id(values, ids):
    """The rows (axis 0: one a grain) in id order."""
    return values[np.argsort(ids, kind="stable")]


def main():
    ref, test = Path(sys.argv[1]), Path(sys.argv[2])
    rtol = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-9
    problems = []
    a, b = h5py.File(ref / "run.h5", "r"), h5py.File(test / "run.h5", "r")
    da, db = datasets(a), datasets(b)
    if set(da) != set(db):
        problems.append(f"datasets only in {ref}: {sorted(set(da) - set(db))[:5]}, only in {test}: "
                        f"{sorted(set(db) - set(da))[:5]}")
    for name in sorted(set(da) & set(db)):
        if name.startswith(SKIP_PREFIXES):
            continue
        x, y = da[name][()], db[name][()]
        if isinstance(x, bytes) or getattr(x, "dtype", np.dtype("O")).kind not in "fiub":
            continue
        if x.shape != y.shape:
            problems.append(f"{name}: shape {x.shape} against {y.shape}")
            continue
        if name.startswith("snapshots/") and x.ndim >= 1:
            group = name.rsplit("/", 1)[0]
            if f"{group}/id" in da:
                x, y = by_id(x, da[f"{group}/id"][()]), by_id(y, db[f"{group}/id"][()])
        if name in COUNTS:
            if np.max(np.abs(x - y)) > COUNTS[name]:
                problems.append(f"{name}: differs by more than {COUNTS[name]} (first at {np.argmax(np.abs(x - y) > 2)})")
            continue
        if name in EXACT or x.dtype.kind in "iub":
            if not np.array_equal(x, y):
                problems.append(f"{name}: not equal (first at {np.argmax(x != y)})")
            continue
        scale = max(float(np.max(np.abs(x))) if x.size else 0.0, 1e-300)
        bad = ~np.isclose(x, y, rtol=rtol, atol=rtol * scale, equal_nan=True)
        if np.any(bad):
            k = int(np.argmax(bad.ravel()))
            problems.append(f"{name}: {int(bad.sum())} of {x.size} values differ beyond {rtol:g} (first: "
                            f"{x.ravel()[k]!r} against {y.ravel()[k]!r})")
    for extra in ("final_bed.h5", "summary.toml"):
        if (ref / extra).exists() != (test / extra).exists():
            problems.append(f"{extra} in one folder only")
    if (ref / "final_bed.h5").exists() and (test / "final_bed.h5").exists():
        fa, fb = h5py.File(ref / "final_bed.h5", "r"), h5py.File(test / "final_bed.h5", "r")
        ia, ib = fa["grains/id"][()], fb["grains/id"][()]
        if not np.array_equal(np.sort(ia), np.sort(ib)):
            problems.append("final_bed.h5: not the same grains")
        else:
            for key in ("x", "z", "vx", "vz", "omega"):
                x, y = by_id(fa["grains/" + key][()], ia), by_id(fb["grains/" + key][()], ib)
                if not np.allclose(x, y, rtol=rtol, atol=rtol * max(float(np.max(np.abs(x))), 1e-300)):
                    problems.append(f"final_bed.h5: grains/{key} differ beyond {rtol:g}")
    if problems:
        print(f"{ref} against {test}: {len(problems)} disagreements:")
        for p in problems[:20]:
            print("  " + p)
        return 1
    print(f"{ref} and {test} agree to {rtol:g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
