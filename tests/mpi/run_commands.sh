#!/usr/bin/env bash
# `mpirun -np N ripples run` and `ripples resume` on several ranks (docs/cluster.md), on the small
# wind-blown bed of the restart tests (331 grains, 30 d; transport starts within 1 sqrt(d/g)):
#   1. on 2, 3 and 4 ranks run.h5 holds what the serial run's holds (every dataset, the same
#      shapes), the same to round-off over 2 sqrt(d/g), the contact counts exactly; final_bed.h5
#      and summary.toml are written;
#   2. two runs on 2 ranks are the same bit for bit;
#   3. stopped at t = 1 and resumed on as many ranks: bit for bit the uninterrupted run (run.h5 and
#      the checkpoint: the collision log and the diagnostics' blocks of 0.5 sqrt(d/g) included);
#      resumed on 3 ranks, and serially: the serial run to round-off; a serial checkpoint resumed
#      on 2 ranks: the serial run to round-off;
#   4. SIGTERM to mpirun, or to the ranks, stops every rank with a checkpoint, which resumes (OpenMPI kills the
#      ranks 1 s after forwarding the signal, odls_base_sigkill_timeout, which this small case's
#      final checkpoint beats: docs/cluster.md);
#   5. a numerical fault on the ranks stops them all with the message (exit 3), a configuration
#      error with its message (exit 2), the studies refuse several ranks: never a hang (the test's
#      timeout).
# Round-off: the serial run and the runs on ranks add each grain's loads in other orders (pairs
# across slab faces, other thread blocks). The difference starts at 1e-16 and grows in the
# granular flow: measured at most 1e-8 (relative) at t = 2 on 2-4 ranks, so 1e-6 leaves two
# orders of magnitude and is still far below any physical difference.
set -eu
ripples=$1 data=$2 mpiexec=$3
pid=
work=$(mktemp -d); trap '[ -z "$pid" ] || kill "$pid" 2>/dev/null || true; rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { local n=$1; shift; "$mpiexec" --oversubscribe -np "$n" "$ripples" "$@"; }
compare=$data/cli/compare_roundoff.py
same=$data/cli/compare_runs.py
cd "$work"
"$ripples" bed "$data/cli/small_bed.toml" -o bed.h5 > bed.log 2>&1 || { cat bed.log; exit 1; }
sed 's/^duration = .*/duration = 2/' "$data/cli/restart_case.toml" > case.toml
printf '[diagnostics]\nblock_time = 0.5\n' >> case.toml
passed=0
ok() { passed=$((passed + 1)); }
fail() { echo "FAILED: $*"; exit 1; }

# 1. serial against 2, 3, 4 ranks
"$ripples" run case.toml -o serial > serial.log 2>&1 || { cat serial.log; fail "the serial run"; }
for n in 2 3 4; do
  mpi "$n" run case.toml -o "np$n" > "np$n.log" 2>&1 || { cat "np$n.log"; fail "the run on $n ranks"; }
  grep -q "grains on $n ranks" "np$n.log" || { cat "np$n.log"; fail "no 'on $n ranks' line"; }
  [ "$(grep -c '^done: ' "np$n.log")" = 1 ] || fail "$n ranks: not one 'done' line (rank 0 alone prints it)"
  /usr/bin/python3 "$compare" serial "np$n" 1e-6 || fail "$n ranks against the serial run"
  ok
done

# 2. deterministic for a rank count
mpi 2 run case.toml -o np2_again > np2_again.log 2>&1 || { cat np2_again.log; fail "the second run on 2 ranks"; }
/usr/bin/python3 "$same" np2 np2_again --checkpoint > same.txt 2>&1 || { cat same.txt; fail "two runs on 2 ranks differ"; }
ok

# 3. restarts: on as many ranks bit for bit, on others to round-off
mpi 2 run case.toml -o half --duration 1 > half.log 2>&1 || { cat half.log; fail "the run to t = 1"; }
cp -r half half_on3; cp -r half half_serial
mpi 2 resume half --duration 2 > resume2.log 2>&1 || { cat resume2.log; fail "the resume on 2 ranks"; }
/usr/bin/python3 "$same" np2 half --checkpoint > same_resume.txt 2>&1 ||
  { cat same_resume.txt; fail "resumed on 2 ranks: not bit for bit"; }
ok
mpi 3 resume half_on3 --duration 2 > resume3.log 2>&1 || { cat resume3.log; fail "the resume on 3 ranks"; }
/usr/bin/python3 "$compare" serial half_on3 1e-6 || fail "written on 2 ranks, resumed on 3"
ok
"$ripples" resume half_serial --duration 2 > resume1.log 2>&1 || { cat resume1.log; fail "the serial resume"; }
/usr/bin/python3 "$compare" serial half_serial 1e-6 || fail "written on 2 ranks, resumed serially"
ok
"$ripples" run case.toml -o serial_half --duration 1 > serial_half.log 2>&1 || { cat serial_half.log; fail "the serial run to t = 1"; }
mpi 2 resume serial_half --duration 2 > resume_s2.log 2>&1 || { cat resume_s2.log; fail "a serial checkpoint resumed on 2 ranks"; }
/usr/bin/python3 "$compare" serial serial_half 1e-6 || fail "written serially, resumed on 2 ranks"
ok

# 4. SIGTERM to mpirun
sed 's/^duration = .*/duration = 400/' "$data/cli/restart_case.toml" > long.toml
"$mpiexec" --oversubscribe -np 2 "$ripples" run long.toml -o sig > sig.log 2>&1 &  # (mpirun's own pid)
pid=$!
for _ in $(seq 100); do [ -s sig/checkpoint.h5 ] && break; sleep 0.1; done
[ -s sig/checkpoint.h5 ] || { cat sig.log; fail "no checkpoint 10 s after the start"; }
sleep 1
kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" != 0 ] || fail "mpirun exited 0 after SIGTERM"
grep -q "stopped by SIGTERM" sig.log || { cat sig.log; fail "no 'stopped by SIGTERM' line"; }
t_stop=$(/usr/bin/python3 -c 'import h5py; print(h5py.File("sig/checkpoint.h5", "r").attrs["time"])')
mpi 2 resume sig --duration "$(/usr/bin/python3 -c "print($t_stop + 0.5)")" > sig_resume.log 2>&1 ||
  { cat sig_resume.log; fail "resuming the stopped run"; }
grep -q '^done: ' sig_resume.log || fail "the resumed run did not finish"
ok
# ... and SIGTERM to the ranks themselves (as docs/cluster.md advises): they exit 143.
"$mpiexec" --oversubscribe -np 2 "$ripples" run long.toml -o sig_ranks > sig_ranks.log 2>&1 &
pid=$!
for _ in $(seq 100); do [ -s sig_ranks/checkpoint.h5 ] && break; sleep 0.1; done
[ -s sig_ranks/checkpoint.h5 ] || { cat sig_ranks.log; fail "no checkpoint 10 s after the start"; }
sleep 1
pkill -TERM -f "^$ripples run long.toml -o sig_ranks"
rc=0; wait "$pid" || rc=$?
[ "$rc" != 0 ] || fail "mpirun exited 0 after its ranks got SIGTERM"
grep -q "stopped by SIGTERM" sig_ranks.log || { cat sig_ranks.log; fail "no 'stopped by SIGTERM' line"; }
/usr/bin/python3 -c 'import h5py; h5py.File("sig_ranks/checkpoint.h5", "r").attrs["time"]' || fail "no checkpoint"
ok

# 5. failures stop every rank, with the message
sed 's/^duration = .*/duration = 5\ndt = 0.02/' "$data/cli/restart_case.toml" > fault.toml
rc=0; mpi 2 run fault.toml -o fault > fault.log 2>&1 || rc=$?
[ "$rc" = 3 ] || { cat fault.log; fail "a fault on 2 ranks: exit code $rc, expected 3"; }
grep -q "numerical fault at t = " fault.log || { cat fault.log; fail "the fault's message is missing"; }
ok
printf '[domain]\nlx = -3\n' > bad.toml
rc=0; mpi 2 run bad.toml -o bad > bad.log 2>&1 || rc=$?
[ "$rc" = 2 ] || { cat bad.log; fail "a bad configuration on 2 ranks: exit code $rc, expected 2"; }
grep -q "configuration error: .*lx" bad.log || { cat bad.log; fail "the configuration error's message is missing"; }
ok
rc=0; mpi 2 threshold case.toml -o th --u-star 5 6 > th.log 2>&1 || rc=$?
[ "$rc" = 2 ] || { cat th.log; fail "a study on 2 ranks: exit code $rc, expected 2"; }
grep -q "only \`ripples run\` and \`ripples resume\` run on several ranks" th.log || { cat th.log; fail "no refusal message"; }
ok
echo "$passed passed, 0 failed"
