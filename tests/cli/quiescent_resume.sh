#!/usr/bin/env bash
# The quiescent bed through the command line (docs/config.md "[quiescent]"): a run of the restart
# case with the option holds and wakes grains, says so at its end, and a run stopped half-way and
# resumed writes run.h5 and the checkpoint bit for bit as the uninterrupted one.
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
"$ripples" bed "$data/cli/small_bed.toml" -o "$work/bed.h5" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
cd "$work"
# The bed of 300 grains is about 6 d deep: held under 2 d, checked every 0.1 sqrt(d/g).
{ sed 's/^duration = 40/duration = 12/' "$data/cli/restart_case.toml"
  printf '[quiescent]\nenabled = true\nhold_depth = 2\nwake_depth = 1\nrest_time = 0.3\ncheck_interval = 0.1\n'; } > case.toml
"$ripples" run case.toml -o ref > ref.log 2>&1 || { cat ref.log; exit 1; }
line=$(grep '^\[quiescent\]' ref.log) || { echo "no [quiescent] line at the end of the run"; cat ref.log; exit 1; }
echo "$line"
held=$(echo "$line" | sed -n 's/^\[quiescent\] \([0-9]*\) of .* \([0-9]*\) holds and \([0-9]*\) wakes.*/\1 \2 \3/p')
read -r now holds wakes <<< "$held"
[ "${holds:-0}" -gt 50 ] && [ "${wakes:-0}" -gt 0 ] || { echo "too few holds ($holds) or wakes ($wakes)"; exit 1; }
"$ripples" run case.toml -o s --duration 6 > s.log 2>&1 || { cat s.log; exit 1; }
"$ripples" resume s --duration 12 > r.log 2>&1 || { cat r.log; exit 1; }
/usr/bin/python3 "$data/cli/compare_runs.py" ref s --checkpoint
echo "1 passed, 0 failed"
