#!/usr/bin/python3
"""Reads a ripples run file with h5py and checks it has the layout of src/ripples/io/run_output.hpp.

Usage: /usr/bin/python3 scripts/check_h5py_layout.py RUN.h5

Prints the time series with their lengths, the number of snapshots and the shape of the first
snapshot's positions. Exits 1, listing what is wrong, if the layout is not met (2 if the file
cannot be opened).
"""
import sys

import h5py
import numpy as np

SNAPSHOT_FIELDS = {  # name: (dtype, extra dimensions after N)
    "position": (np.float64, (3,)),
    "velocity": (np.float64, (3,)),
    "spin": (np.float64, ()),
    "diameter": (np.float64, ()),
    "id": (np.uint64, ()),
    "fixed": (np.uint8, ()),
}
TRACK_FIELDS = ("x", "z", "vx", "vz", "omega")


def dataset(f, path, problems, dtype=None, ndim=None):
    """f[path] if it is a dataset of that dtype and rank, else None (and a problem noted)."""
    d = f.get(path)
    if not isinstance(d, h5py.Dataset):
        problems.append(f"{path}: missing or not a dataset")
        return None
    if dtype is not None and d.dtype != dtype:
        problems.append(f"{path}: dtype {d.dtype}, expected {np.dtype(dtype)}")
    if ndim is not None and d.ndim != ndim:
        problems.append(f"{path}: shape {d.shape}, expected {ndim} dimension(s)")
        return None
    return d


def check(f):
    problems = []
    for name in ("ripples_version", "git_hash", "units"):
        if not isinstance(f.attrs.get(name), str):
            problems.append(f"attribute {name} of / missing or not a string")
    config = dataset(f, "config", problems, ndim=0)
    if config is not None:
        if h5py.check_string_dtype(config.dtype) is None:
            problems.append("config: not a string")
        else:
            config.asstr()[()]  # decodes as text

    series = f.get("timeseries")
    names = list(series) if isinstance(series, h5py.Group) else []
    if not names or names[0] != "time":
        problems.append(f"timeseries: columns {names}, expected 'time' first")
    lengths = {}
    for name in names:
        d = dataset(f, f"timeseries/{name}", problems, np.float64, 1)
        if d is not None:
            lengths[name] = len(d)
            if d.maxshape != (None,):
                problems.append(f"timeseries/{name}: not extendible (maxshape {d.maxshape})")
    if len(set(lengths.values())) > 1:
        problems.append(f"timeseries: lengths differ {lengths}")
    print("time series:")
    for name, n in lengths.items():
        print(f"  {name}: {n}")

    snapshots = f.get("snapshots")
    groups = list(snapshots) if isinstance(snapshots, h5py.Group) else []
    if not isinstance(snapshots, h5py.Group):
        problems.append("snapshots: missing group")
    for i, name in enumerate(groups):
        if name != f"{i:06d}":
            problems.append(f"snapshots/{name}: expected the name {i:06d}")
        g = snapshots[name]
        if not (isinstance(g, h5py.Group) and "time" in g.attrs and "step" in g.attrs
                and np.issubdtype(np.asarray(g.attrs["step"]).dtype, np.integer)):
            problems.append(f"snapshots/{name}: not a group with attributes time and step")
            continue
        n = None
        for field, (dtype, extra) in SNAPSHOT_FIELDS.items():
            d = dataset(f, f"snapshots/{name}/{field}", problems, dtype, 1 + len(extra))
            if d is None:
                continue
            n = d.shape[0] if n is None else n
            if d.shape != (n,) + extra:
                problems.append(f"snapshots/{name}/{field}: shape {d.shape}, "
                                f"expected {(n,) + extra}")
    print(f"snapshots: {len(groups)}")
    if groups and isinstance(snapshots[groups[0]].get("position"), h5py.Dataset):
        print(f"first snapshot position shape: {snapshots[groups[0]]['position'].shape}")

    tracks = f.get("tracks")
    if not isinstance(tracks, h5py.Group):
        problems.append("tracks: missing group")
    elif "ids" in tracks:
        ids = dataset(f, "tracks/ids", problems, np.uint64, 1)
        time = dataset(f, "tracks/time", problems, np.float64, 1)
        if ids is not None and time is not None:
            for field in TRACK_FIELDS:
                d = dataset(f, f"tracks/{field}", problems, np.float64, 2)
                if d is not None and d.shape != (len(time), len(ids)):
                    problems.append(f"tracks/{field}: shape {d.shape}, expected "
                                    f"{(len(time), len(ids))}")
            print(f"tracks: {len(ids)} grains, {len(time)} samples")
    return problems


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    try:
        f = h5py.File(sys.argv[1], "r")
    except OSError as e:
        print(f"{sys.argv[1]}: cannot open: {e}", file=sys.stderr)
        return 2
    with f:
        problems = check(f)
    for p in problems:
        print(f"{sys.argv[1]}: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
