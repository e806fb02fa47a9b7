#!/usr/bin/env bash
# The quiescent bed's validation campaign (docs/results/quiescent.md), resumable: each sweep runs
# only its unfinished runs. About 80 minutes of one core on the 2-core machine.
#   bash validation/quiescent/run.sh [RIPPLES] [OUT]     (default build/src/ripples, runs/quiescent)
# Then: /usr/bin/python3 validation/quiescent/compare.py OUT/transport OUT/shallow sine=OUT/sine
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
ripples=${1:-build/src/ripples}
out=${2:-runs/quiescent}
mkdir -p "$out"
for s in transport sine shallow; do
  f=$here/$s.toml
  [ "$s" = shallow ] && f=$here/transport_shallow.toml
  "$ripples" sweep "$f" -o "$out/$s" -j 1
done
/usr/bin/python3 "$here/compare.py" "$out/transport" "$out/shallow" "sine=$out/sine"
