#!/usr/bin/env bash
# Studies as Slurm jobs (docs/cluster.md), without Slurm: `--slurm` writes a job array of the
# study's points, a gather job and submit.sh, and runs nothing. Here each array task's script is run
# by hand, with SLURM_ARRAY_TASK_ID set as Slurm would, one after the other, then the gather job's;
# the summary and fit files must be those of the same study run on one machine, byte for byte (the
# runs are deterministic). For `ripples sweep`, `threshold` (with its spin-up job first) and
# `dispersion`. submit.sh runs against a stand-in sbatch that records its calls: each job after the
# one before (--dependency=afterok). Then the refusals (exit 2, nothing written).
set -eu
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cd "$work"
cp "$data/cli/small_transport.toml" "$data/cli/sine_bed.toml" .
fail() { echo "$1"; [ -z "${2:-}" ] || cat "$2"; exit 1; }

# Runs the jobs of study folder $1 ($2 points) as Slurm would: [spin-up,] tasks 0 .. $2-1, gather.
run_jobs() {
  local d=$1 n=$2 i
  if [ -e "$d/slurm/spin-up.sbatch" ]; then
    bash "$d/slurm/spin-up.sbatch" > spin.log 2>&1 || fail "$d: the spin-up job failed" spin.log
  fi
  for ((i = 0; i < n; i++)); do
    SLURM_ARRAY_TASK_ID=$i SLURM_CPUS_PER_TASK=1 bash "$d/slurm/array.sbatch" > "task$i.log" 2>&1 \
      || fail "$d: array task $i failed" "task$i.log"
    grep -q -- "--point $i: finished $d/$(printf %03d "$i")_" "task$i.log" || fail "$d: task $i" "task$i.log"
  done
  bash "$d/slurm/gather.sbatch" > gather.log 2>&1 || fail "$d: the gather job failed" gather.log
  grep -q -- "--gather: $n of the $n runs finished" gather.log || fail "$d: gather" gather.log
}
# The array line, one task per point, and the jobs' command: the study's, with --point/--gather.
check_scripts() {
  local d=$1 n=$2 cmd=$3
  grep -qx "#SBATCH --array=0-$((n - 1))" "$d/slurm/array.sbatch" || fail "$d: array line" "$d/slurm/array.sbatch"
  grep -qxF "exec '$ripples' '$cmd' $4 --point \"\$SLURM_ARRAY_TASK_ID\"" "$d/slurm/array.sbatch" \
    || fail "$d: the task's command" "$d/slurm/array.sbatch"
  grep -qxF "exec '$ripples' '$cmd' $4 --gather" "$d/slurm/gather.sbatch" || fail "$d: gather command" "$d/slurm/gather.sbatch"
  if ls -d "$d"/[0-9][0-9][0-9]_* > /dev/null 2>&1; then fail "$d: --slurm ran something"; fi
}

# --- ripples sweep: two winds, with the #SBATCH options.
cat > sweep.toml <<'TOML'
case = "small_transport.toml"
[set]
"time.duration" = 6
"output.average_start" = 2
[grid]
"wind.u_star" = [7, 9]
TOML
"$ripples" sweep sweep.toml -o local -j 2 > local.log 2>&1 || fail "local sweep" local.log
"$ripples" sweep sweep.toml -o sl -j 2 --slurm --slurm-time 0:10:00 --slurm-partition debug --slurm-account proj \
  --slurm-cpus 2 --sbatch=--qos=short --sbatch=--mem=2G > gen.log 2>&1 || fail "sweep --slurm" gen.log
grep -q "submit with: bash $work/sl/slurm/submit.sh" gen.log || fail "instructions" gen.log
check_scripts sl 2 sweep "'sweep.toml' '-o' 'sl' '-j' '2'"
for line in "--time=0:10:00" "--partition=debug" "--account=proj" "--cpus-per-task=2" "--qos=short" "--mem=2G" \
  "--output=$work/sl/slurm/logs/array-%A_%a.out"; do
  grep -qxF -- "#SBATCH $line" sl/slurm/array.sbatch || fail "array.sbatch: no #SBATCH $line" sl/slurm/array.sbatch
done
grep -qx 'export OMP_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"' sl/slurm/array.sbatch || fail "threads" sl/slurm/array.sbatch
grep -qxF "#SBATCH --cpus-per-task=1" sl/slurm/gather.sbatch && grep -qxF "#SBATCH --time=30:00" sl/slurm/gather.sbatch \
  && grep -qxF "#SBATCH --partition=debug" sl/slurm/gather.sbatch || fail "gather.sbatch" sl/slurm/gather.sbatch
[ -d sl/slurm/logs ] || fail "no folder for Slurm's logs"
# Resumed: a task whose point has finished runs nothing.
run_jobs sl 2
SLURM_ARRAY_TASK_ID=0 bash sl/slurm/array.sbatch > again.log 2>&1 || fail "task 0 again" again.log
grep -q "is finished already; nothing run" again.log || fail "task 0 ran again" again.log
cmp local/summary.csv sl/summary.csv || fail "summary.csv differs"
for r in local/[0-9]*; do cmp "$r/summary.toml" "sl/${r#local/}/summary.toml" || fail "$r: summary.toml differs"; done
/usr/bin/python3 - local/summary.h5 sl/summary.h5 <<'PY'
import sys, h5py, numpy as np
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
names = []
a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
assert len(names) > 10, names
for n in names:
    x, y = a[n][()], b[n][()]
    assert (x == y) if isinstance(x, bytes) else np.array_equal(x, y, equal_nan=True), n
PY
# submit.sh: the array, then the gather job after it; its options go to every sbatch.
mkdir bin
cat > bin/sbatch <<'SH'
#!/usr/bin/env bash
echo "$*" >> "$SBATCH_LOG"
echo "$(( $(wc -l < "$SBATCH_LOG") + 40 ));cluster"
SH
chmod +x bin/sbatch
PATH="$work/bin:$PATH" SBATCH_LOG="$work/sbatch.log" bash sl/slurm/submit.sh --hold > submit.log 2>&1 || fail "submit.sh" submit.log
printf '%s\n' "--parsable --hold $work/sl/slurm/array.sbatch" \
  "--parsable --hold --dependency=afterok:41 $work/sl/slurm/gather.sbatch" | cmp - sbatch.log || fail "sbatch calls" sbatch.log
grep -q "array job 41 (2 points), gather job 42" submit.log || fail "submit.sh's message" submit.log
echo "sweep --slurm: passed"

# --- ripples threshold with --spin-up: three jobs, each after the one before.
args="--u-star 7 9 --duration 60 --spin-up 8 --spin-up-duration 60"
"$ripples" threshold small_transport.toml -o th_local $args -j 2 > local.log 2>&1 || fail "local threshold" local.log
"$ripples" threshold small_transport.toml -o th $args --slurm > gen.log 2>&1 || fail "threshold --slurm" gen.log
quoted=$(printf "'%s' " small_transport.toml -o th $args)
check_scripts th 2 threshold "${quoted% }"
grep -qxF "exec '$ripples' 'threshold' ${quoted% } --spin-up-only" th/slurm/spin-up.sbatch || fail "spin-up" th/slurm/spin-up.sbatch
[ ! -e th/spin-up ] || fail "threshold --slurm ran the spin-up"
# A point before the spin-up has finished is refused.
set +e
SLURM_ARRAY_TASK_ID=1 bash th/slurm/array.sbatch > early.log 2>&1
rc=$?
set -e
[ "$rc" = 3 ] && grep -q "the spin-up run has not finished" early.log || fail "a point before the spin-up: rc $rc" early.log
run_jobs th 2
for f in threshold.toml summary.csv spin-up/summary.csv; do cmp "th_local/$f" "th/$f" || fail "threshold: $f differs"; done
: > sbatch.log
PATH="$work/bin:$PATH" SBATCH_LOG="$work/sbatch.log" bash th/slurm/submit.sh > submit.log 2>&1 || fail "submit.sh" submit.log
printf '%s\n' "--parsable $work/th/slurm/spin-up.sbatch" "--parsable --dependency=afterok:41 $work/th/slurm/array.sbatch" \
  "--parsable --dependency=afterok:42 $work/th/slurm/gather.sbatch" | cmp - sbatch.log || fail "sbatch calls" sbatch.log
echo "threshold --slurm: passed"

# --- ripples dispersion: three modes.
args="--modes 1 2 3 --duration 12"
"$ripples" dispersion sine_bed.toml -o d_local $args -j 2 > local.log 2>&1 || fail "local dispersion" local.log
"$ripples" dispersion sine_bed.toml -o d $args --slurm --slurm-time 5 > gen.log 2>&1 || fail "dispersion --slurm" gen.log
quoted=$(printf "'%s' " sine_bed.toml -o d $args)
check_scripts d 3 dispersion "${quoted% }"
run_jobs d 3
for f in dispersion.toml summary.csv; do cmp "d_local/$f" "d/$f" || fail "dispersion: $f differs"; done
echo "dispersion --slurm: passed"

# --- Refusals: exit 2 with a message naming the option, nothing written.
n=0
while IFS='|' read -r args want; do
  set +e
  # shellcheck disable=SC2086
  "$ripples" $args < /dev/null > bad.log 2>&1
  rc=$?
  set -e
  [ "$rc" = 2 ] || fail "$args: expected exit 2, got $rc" bad.log
  grep -qF -- "$want" bad.log || fail "$args: expected '$want'" bad.log
  [ ! -e bad ] || fail "$args: a refused command wrote bad/"
  n=$((n + 1))
done <<'REFUSED'
sweep sweep.toml -o bad --slurm --slurm-time 1h|--slurm-time 1h: not a Slurm time limit
sweep sweep.toml -o bad --slurm --slurm-gather-time 10:xx|--slurm-gather-time 10:xx: not a Slurm time limit
sweep sweep.toml -o bad --slurm --slurm-cpus 0|--slurm-cpus 0: expected 1 to 4096
sweep sweep.toml -o bad --slurm --slurm-partition a;b|--slurm-partition 'a;b': not a partition name
sweep sweep.toml -o bad --slurm --sbatch=qos|--sbatch 'qos': expected one sbatch option
sweep sweep.toml -o bad --slurm-time 1:00|--slurm-time requires --slurm
sweep sweep.toml -o bad --slurm --point 1|--slurm excludes --point
sweep sweep.toml -o bad --point 2|--point 2: the study has 2 points (0 to 1)
sweep sweep.toml -o bad --gather|sweep --gather: bad is not a folder of runs
threshold small_transport.toml -o bad --u-star 7 9 --spin-up-only|--spin-up-only requires --spin-up
dispersion sine_bed.toml -o bad --modes 1 2 3 --fit-only --slurm|--fit-only excludes --slurm
REFUSED
[ "$n" = 11 ] || fail "$n of the 11 refusals checked"
echo "cli.slurm passed"
