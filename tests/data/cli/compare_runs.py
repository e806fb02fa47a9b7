#!/usr/bin/env python3
"""Compares two run folders bit for bit: every dataset and attribute of run.h5 (the output.dir line
of /config aside) and, with --checkpoint, of checkpoint.h5 (the /config dataset aside).
Exit 0 if identical, 1 with the first differences listed otherwise.
Usage: compare_runs.py REF_DIR TEST_DIR [--checkpoint]"""
import sys
import h5py
import numpy as np


def config_text(ds):
    text = ds[()]
    text = text.decode() if isinstance(text, bytes) else text
    return "\n".join(l for l in text.splitlines() if not l.startswith("dir = "))


def same_value(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind == "O":
        return list(a.ravel()) == list(b.ravel())
    return a.tobytes() == b.tobytes()  # bit for bit: NaN == NaN, 0.0 != -0.0


def compare(path_a, path_b, skip):
    diffs = []
    fa, fb = h5py.File(path_a, "r"), h5py.File(path_b, "r")
    names_a, names_b = [], []
    fa.visit(names_a.append)
    fb.visit(names_b.append)
    for extra in sorted(set(names_a) ^ set(names_b)):
        diffs.append(f"{extra}: only in {'the first' if extra in names_a else 'the second'}")
    count = 0
    for name in ["/"] + sorted(set(names_a) & set(names_b)):
        a, b = fa[name], fb[name]
        if set(a.attrs) != set(b.attrs):
            diffs.append(f"{name}: attributes {sorted(a.attrs)} != {sorted(b.attrs)}")
        for k in set(a.attrs) & set(b.attrs):
            if not same_value(a.attrs[k], b.attrs[k]):
                diffs.append(f"{name}@{k}: {a.attrs[k]} != {b.attrs[k]}")
        if isinstance(a, h5py.Dataset):
            count += 1
            if name in skip:
                if skip[name] and config_text(a) != config_text(b):
                    diffs.append(f"{name}: differs (beyond output.dir)")
                continue
            if not same_value(a[()], b[()]):
                diffs.append(f"{name}: differs (shapes {a.shape}, {b.shape})")
    return count, diffs


def main():
    ref, test = sys.argv[1], sys.argv[2]
    files = [("run.h5", {"config": True})]
    if "--checkpoint" in sys.argv[3:]:
        files.append(("checkpoint.h5", {"config": True}))
    failed = False
    for name, skip in files:
        count, diffs = compare(f"{ref}/{name}", f"{test}/{name}", skip)
        if diffs:
            failed = True
            print(f"{name}: {len(diffs)} differences:", *diffs[:20], sep="\n  ")
        else:
            print(f"{name}: {count} datasets identical")
    sys.exit(1 if failed else 0)


main()
