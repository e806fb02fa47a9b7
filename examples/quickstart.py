#!/usr/bin/env python3
"""A first run from Python: a small bed blown at u_* = 6 sqrt(g d), q_s watched while it runs, then
the transport figures of the paper's supplement (Figs. S3a, S4, S5a) from its results.

    PYTHONPATH=build/python /usr/bin/python3 examples/quickstart.py [OUT]

About a minute on two cores. The figures go to OUT/figures (OUT: quickstart_out)."""
import os
import sys

import ripples

out = sys.argv[1] if len(sys.argv) > 1 else "quickstart_out"

# The case: the built-in one (s = 500, R = 22) with a smaller box and a shorter run; the keys of
# docs/config.md, as a dict (dotted keys or nested tables).
case = ripples.Case({
    "domain.lx": 40, "domain.height": 200,
    "bed.count": 500, "bed.seed": 3,
    "wind.u_star": 6,
    "time.duration": 120,
    "output.progress_interval": 0, "output.average_start": 40,
    "diagnostics.block_time": 4,
})

# Watch the flux while it runs: the callback gets a dict (time, q_s, u_star, ...) about every
# `interval` seconds of wall time.
history = []


def watch(info):
    history.append((info["time"], info["q_s"]))
    print(f"t = {info['time']:6.1f} sqrt(d/g)   q_s = {info['q_s']:.3f} d sqrt(g d)", flush=True)


result = ripples.run(case, out, progress=watch, interval=2.0)
print(f"{result.steps} steps to t = {result.time:.1f} sqrt(d/g) in {result.wall_seconds:.0f} s")

# The results as numpy arrays, and the steady-state flux with its error from the run's summary.
res = ripples.open(out)
q, err = res.summary["q_s"]
t = res.timeseries["time"]
print(f"steady q_s = {q:.3f} +- {err:.3f} {res.timeseries.units['q_s']} over {len(t)} samples of the time series")

# Figs. S3a (profiles near the bed), S4 (hop lengths), S5a (the flux share of short hops).
figures = ripples.plots.transport(res)
written = figures.save(os.path.join(out, "figures"))
for path in written:
    print("wrote", os.path.join(out, "figures", path))
