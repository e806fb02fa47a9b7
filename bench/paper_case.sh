#!/usr/bin/env bash
# The paper's case in steady transport (cases/paper_emergence_u3.toml: 45,000 grains over
# L_x = 3400 d, u_*/u_th = 3), timed the way a user runs it: `ripples run` with the case's outputs
# and diagnostics, from a saved transport state so that it takes minutes, not hours.
#   bash bench/paper_case.sh [RIPPLES [OTHER_RIPPLES ...]]
# RIPPLES: the executables to compare (default build/src/ripples); each is timed on 1 thread and on
# all cores, with the quiescent bed off and on (where the executable knows it), the executables
# alternated within each repeat (as bench/ab.sh does) so that a change of the machine's load falls
# on all of them. Environment:
#   PAPER_STATE   a saved transport state (a run's final_bed.h5) of the case; default: made once in
#                 build/bench/prep/paper_u3 by running the case for 150 sqrt(d/g) (about 10 minutes)
#   DURATION      simulated time of each timed run [sqrt(d/g)], default 20; the rate is measured over
#                 its second half (the wind's averages and the held bed are built in the first)
#   REPEAT        repeats, default 2
#   QUIESCENT     the [quiescent] keys of the "on" variant (default: enabled = true, the defaults)
#   RANKS         also time each executable on this many MPI ranks of 1 thread (`mpirun -np RANKS
#                 ripples run`, outputs and diagnostics included; the quiescent bed off only)
# Prints one line per run and a table of the medians: simulated time per wall second and, from the
# run's own end-of-run line, the share of each phase of the step.
set -euo pipefail
cd "$(dirname "$0")/.."
bins=("$@")
[ ${#bins[@]} -eq 0 ] && bins=(build/src/ripples)
for b in "${bins[@]}"; do
  [ -x "$b" ] || { echo "paper_case.sh: $b is not an executable" >&2; exit 2; }
done
duration=${DURATION:-20}
repeat=${REPEAT:-2}
ncores=$(nproc)
work=build/bench/paper_case
mkdir -p "$work"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p') ($ncores cores), $(date -u '+%Y-%m-%d %H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg)"

state=${PAPER_STATE:-}
if [ -z "$state" ]; then
  state=build/bench/prep/paper_u3/final_bed.h5
  if [ ! -f "$state" ]; then
    echo "making the transport state (once): the case for 150 sqrt(d/g) into build/bench/prep/paper_u3" >&2
    rm -rf build/bench/prep/paper_u3
    "${bins[0]}" run cases/paper_emergence_u3.toml -o build/bench/prep/paper_u3 --duration 150 > build/bench/prep/paper_u3.log 2>&1
  fi
fi
[ -f "$state" ] || { echo "paper_case.sh: no transport state at $state" >&2; exit 2; }
state=$(realpath "$state")

# The timed case: the paper case's settings, from the state, no spin-up, no snapshots.
case_file() {  # $1: off | on
  cat <<EOF
[domain]
lx = 3400
[bed]
source = "file"
file = "$state"
[time]
duration = $duration
[wind]
u_star_over_threshold = 3
u_threshold = 1.31
[neighbor]
skin_max = 2
[output]
snapshot_interval = 0
profile_interval = 1
progress_interval = 2
average_start = $(awk -v d="$duration" 'BEGIN { print d / 2 }')
[diagnostics]
x_bin = 20
block_time = 2
[checks]
max_overlap = 0.75
EOF
  if [ "$1" = on ]; then
    printf '[quiescent]\n%b\n' "${QUIESCENT:-enabled = true}"
  fi
}
case_file off > "$work/off.toml"
case_file on > "$work/on.toml"

# The rate over the second half of a run from its progress lines ("t = T / D sqrt(d/g) | wall W s").
rate() {
  /usr/bin/python3 - "$1" "$duration" <<'PY'
import re, sys
rows = [(float(m.group(1)), float(m.group(2))) for m in
        (re.search(r"t = ([0-9.]+) / [0-9.]+ sqrt\(d/g\) \| wall ([0-9.]+) s", l) for l in open(sys.argv[1])) if m]
half = float(sys.argv[2]) / 2
a = min(rows, key=lambda r: abs(r[0] - half))
b = rows[-1]
print(f"{(b[0] - a[0]) / (b[1] - a[1]):.4f}" if b[1] > a[1] else "nan")
PY
}

results=$work/results.txt
: > "$results"
layouts=(1t "${ncores}t")
[ "${RANKS:-1}" -gt 1 ] && layouts+=("${RANKS}r")
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for r in $(seq 1 "$repeat"); do
  for layout in "${layouts[@]}"; do
    # Nt: one process of N threads; Nr: N MPI ranks of one thread each.
    threads=${layout%[tr]} launch=()
    if [ "${layout: -1}" = r ]; then
      launch=(mpirun --oversubscribe --bind-to core -np "$threads")
      threads=1
    fi
    for variant in off on; do
      [ ${#launch[@]} -gt 0 ] && [ "$variant" = on ] && continue
      for k in "${!bins[@]}"; do
        b=${bins[$k]}
        out=$work/run_${k}_${variant}_${layout}
        rm -rf "$out"
        if ! OMP_NUM_THREADS=$threads "${launch[@]}" "$b" run "$work/$variant.toml" -o "$out" > "$out.log" 2>&1; then
          if grep -q "unknown table \[quiescent\]" "$out.log"; then continue; fi
          echo "paper_case.sh: $b failed on $variant, $threads thread(s):" >&2
          tail -3 "$out.log" >&2
          exit 1
        fi
        v=$(rate "$out.log")
        phases=$(sed -n 's/^\[run\] the steps took [^:]*: //p' "$out.log")
        held=$(sed -n 's/^\[quiescent\] \([0-9]*\) of \([0-9]*\) free grains held.*/\1 of \2 held/p' "$out.log")
        diag=$(sed -n 's/^\[transport\] the diagnostics took .*(\([0-9.]*\) %)/\1/p' "$out.log")
        echo "repeat $r | $b | $layout | quiescent $variant | $v sqrt(d/g) per wall s | diagnostics ${diag:-?} % of the run | ${phases:-} ${held:+| $held}"
        echo "$k $layout $variant $v" >> "$results"
        rm -rf "$out"
      done
    done
  done
done

echo "== medians (simulated time per wall second in steady transport; ratio to the first executable, quiescent off)"
/usr/bin/python3 - "$results" "${bins[@]}" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
bins = sys.argv[2:]
med = {}
for k, t, v, x in rows:
    med.setdefault((int(k), t, v), []).append(float(x))
layouts = list(dict.fromkeys(r[1] for r in rows))  # Nt: N threads; Nr: N ranks of 1 thread
one = statistics.median(med[(0, "1t", "off")])
for t in layouts:
    base = statistics.median(med[(0, t, "off")])
    for (k, tt, v), xs in sorted(med.items()):
        if tt != t:
            continue
        m = statistics.median(xs)
        print(f"{t} | {bins[k]} | quiescent {v} | {m:.3f} sqrt(d/g)/s "
              f"(min {min(xs):.3f}, max {max(xs):.3f}) | {m / base:.2f}x | {m / one:.2f}x the first on 1 thread")
PY
