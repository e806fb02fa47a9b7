#!/usr/bin/env bash
# q_s over a long horizon on 2 ranks against the serial run, with errors from independent beds.
# Beyond a few sqrt(d/g) the run on ranks and the serial run part ways (the flow's chaos grows
# their round-off difference), so each pair is two realisations of the same bed and wind; the
# decomposition is right if their q_s agree on average. 8 beds (bed.seed 1-8) of the small
# transport case (500 grains, 40 d) at u_* = 9 (at its own u_* = 6 most beds of this size never
# start moving, and the rest carry 2: too bimodal to compare), each run serially and on 2 ranks
# for 40 sqrt(d/g); q_s is each run's steady-state mean (summary.toml), about 7.2 with a scatter of
# 4 % between beds. The test: the mean of the 8 paired differences is within 4 of its standard
# errors (from the differences' scatter) of zero, which resolves a bias of about 5 % of q_s. With 7
# degrees of freedom |t| > 4 happens by chance 0.5 % of the time.
set -eu
ripples=$1 data=$2 mpiexec=$3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cd "$work"
for seed in 1 2 3 4 5 6 7 8; do
  sed -e "s/^seed = .*/seed = $seed/" -e 's/^duration = .*/duration = 40/' -e 's/^block_time = .*/block_time = 4/' \
    -e 's/^profile_interval = .*/profile_interval = 5/' -e 's/^u_star = .*/u_star = 9/' "$data/cli/small_transport.toml" > "case$seed.toml"
done
# The serial runs two at a time (one core each), the runs on 2 ranks one at a time.
for pair in "1 2" "3 4" "5 6" "7 8"; do
  for seed in $pair; do "$ripples" run "case$seed.toml" -o "serial$seed" > "serial$seed.log" 2>&1 & done
  wait
done
for seed in 1 2 3 4 5 6 7 8; do
  [ -f "serial$seed/summary.toml" ] || { cat "serial$seed.log"; exit 1; }
  "$mpiexec" --oversubscribe -np 2 "$ripples" run "case$seed.toml" -o "ranks$seed" > "ranks$seed.log" 2>&1 ||
    { cat "ranks$seed.log"; exit 1; }
done
/usr/bin/python3 - <<'PY'
import math, statistics, sys, tomllib
def q(folder):
    with open(f"{folder}/summary.toml", "rb") as f:
        return tomllib.load(f)["q_s"][0]  # [value, error]
serial = [q(f"serial{s}") for s in range(1, 9)]
ranks = [q(f"ranks{s}") for s in range(1, 9)]
d = [b - a for a, b in zip(serial, ranks)]
mean, err = statistics.mean(d), statistics.stdev(d) / math.sqrt(len(d))
qs = statistics.mean(serial)
print(f"q_s serial {qs:.4f} +- {statistics.stdev(serial) / math.sqrt(8):.4f}, on 2 ranks "
      f"{statistics.mean(ranks):.4f} +- {statistics.stdev(ranks) / math.sqrt(8):.4f} (8 beds); paired difference "
      f"{mean:+.4f} +- {err:.4f}")
ok = abs(mean) <= 4 * err and qs > 1  # (and the beds in transport, or the test says nothing)
print("1 passed, 0 failed" if ok else "FAILED: q_s on 2 ranks differs from the serial run's")
sys.exit(0 if ok else 1)
PY
