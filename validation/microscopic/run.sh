#!/usr/bin/env bash
# The microscopic parameters' campaign (docs/results/microscopic.md), resumable: each sweep runs
# only its unfinished runs, one at a time. Nine sweeps of nine runs (u_*/u_th = 2, 3, 4 on three
# beds); about 45 minutes of one core a sweep, kn_10 about 2.5 hours (its time step is 3.2 times
# shorter): 8-9 hours in all.
#   bash validation/microscopic/run.sh [RIPPLES] [OUT]      (default build/src/ripples, runs/microscopic)
# Then: PYTHONPATH=build/python /usr/bin/python3 validation/microscopic/compare.py OUT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
ripples=${1:-build/src/ripples}
out=${2:-runs/microscopic}
mkdir -p "$out"
for s in reference restitution_mode e_0.5 e_0.7 e_0.9 mu_0.3 mu_0.8 kn_0.2 kn_10; do
  "$ripples" sweep "$here/$s.toml" -o "$out/$s" -j 1
done
