#!/usr/bin/env bash
# Bad input beyond bad configs: config files that are missing, unreadable or not
# TOML; sweep files, threshold files and the studies' numeric options; output that cannot be written (read-only folders, a full disk, /dev/full); bed files and
# checkpoints that are missing, corrupt, truncated or unsealed. Each must stop with a non-zero exit code (2: the config or
# the command line, 3: the run) and a message naming what is wrong, never a crash (134, 139) or
# a hang. Cases that need root (mount, mknod) or a non-root user (chmod) say why they are skipped.
set -u
ripples=$1 data=$2
fuzz=$data/fuzz
fail=0 n=0 skipped=0
work=$(mktemp -d)
mounts=()
cleanup() {
  for m in "${mounts[@]}"; do umount "$m" 2>/dev/null; done
  chmod -R u+rwx "$work" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
chmod 755 "$work"  # cases run as nobody read their files here
cd "$work" || exit 1

check() {  # name, expected exit code, regex the message must match, command...
  local name=$1 code=$2 expect=$3; shift 3
  n=$((n + 1))
  local out rc
  out=$(timeout 30 "$@" 2>&1); rc=$?
  if [ "$rc" -eq 124 ]; then echo "FAIL $name: no answer within 30 s (a hang)"; fail=$((fail + 1)); return 1; fi
  if [ "$rc" -ne "$code" ]; then echo "FAIL $name: exit $rc, expected $code: $out"; fail=$((fail + 1)); return 1; fi
  if ! grep -qE -- "$expect" <<<"$out"; then
    echo "FAIL $name: message '$out' does not match '$expect'"; fail=$((fail + 1)); return 1
  fi
  echo "ok   $name: $(tail -n 1 <<<"$out")"
}
skip() { echo "skip $1: $2"; skipped=$((skipped + 1)); }
fail_case() { echo "FAIL $1: $2"; fail=$((fail + 1)); }

# As root, chmod does not stop reads or writes: those cases run as nobody when setpriv can.
as_user=()
if [ "$(id -u)" -eq 0 ]; then
  if command -v setpriv >/dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups "$ripples" --version >/dev/null 2>&1; then
    as_user=(setpriv --reuid=65534 --regid=65534 --clear-groups)
  else
    as_user=(none)
  fi
fi
can_mount=0
mkdir probe_mount
if mount -t tmpfs -o size=4k tmpfs probe_mount 2>/dev/null; then can_mount=1; umount probe_mount; fi

# ---- Config files.
check missing_file_config 2 "nonexistent.toml: cannot read: no such file" "$ripples" config nonexistent.toml
check missing_file_bed 2 "nonexistent.toml: cannot read: no such file" "$ripples" bed nonexistent.toml -o bed.h5 &&
  if [ -e bed.h5 ]; then fail_case missing_file_bed "wrote bed.h5"; fi
printf '[time]\nduration = 1\n' > unreadable.toml
chmod 000 unreadable.toml
if [ "${as_user[0]:-}" = none ]; then
  skip unreadable_file "running as root without setpriv: chmod 000 does not stop root from reading"
else
  check unreadable_file 2 "unreadable.toml: cannot read: Permission denied" "${as_user[@]}" "$ripples" run unreadable.toml
fi
head -c 600 "$fuzz/bed/rough.h5" > binary.toml  # a bed file's first bytes: its ripples header, then HDF5
check binary_not_toml 2 "binary.toml: TOML syntax error at line 1, column 1" "$ripples" run binary.toml
printf 'This is a note, not a configuration.\n' > prose.toml
check prose_not_toml 2 "prose.toml: TOML syntax error at line 1" "$ripples" run prose.toml
mkfifo fifo.toml  # not a regular file: refused, not read (a reader would wait for a writer forever)
check fifo_config 2 "fifo.toml: cannot read" "$ripples" run fifo.toml

# ---- Output that cannot be written.
quick='[domain]\nlx = 6\nheight = 20\n[bed]\nsource = "file"\nfile = "%s"\n[time]\nduration = %s\n[wind]\nenabled = false\n[output]\ndir = "%s"\nsnapshot_interval = 0.02\nprogress_interval = 0\n'
# shellcheck disable=SC2059
printf "$quick" "$fuzz/bed/rough.h5" 0.01 out > ok.toml
check saved_bed_runs 0 "done: " "$ripples" run ok.toml  # the baseline of the cases below
rm -rf out
touch a_file
# shellcheck disable=SC2059
printf "$quick" "$fuzz/bed/rough.h5" 0.01 a_file/out > under_file.toml
check output_under_a_file 3 'output.dir = "a_file/out": cannot create it' "$ripples" run under_file.toml
mkdir ro_dir
chmod 555 ro_dir
chmod 644 ok.toml
# shellcheck disable=SC2059
printf "$quick" "$fuzz/bed/rough.h5" 0.01 ro_dir/out > in_ro_dir.toml
# shellcheck disable=SC2059
printf "$quick" "$fuzz/bed/rough.h5" 0.01 ro_dir > ro_dir.toml
if [ "${as_user[0]:-}" = none ]; then
  skip output_in_read_only_dir "running as root without setpriv: chmod 555 does not stop root from writing"
else
  check output_in_read_only_dir 3 'output.dir = "ro_dir/out": cannot create it: Permission denied' "${as_user[@]}" "$ripples" run in_ro_dir.toml
  check output_is_read_only_dir 3 'output.dir = "ro_dir" is not writable' "${as_user[@]}" "$ripples" run ro_dir.toml
fi
if [ "$can_mount" -eq 1 ]; then
  mkdir ro_fs && mount -t tmpfs -o ro,size=64k tmpfs ro_fs && mounts+=("$work/ro_fs")
  # shellcheck disable=SC2059
  printf "$quick" "$fuzz/bed/rough.h5" 0.01 ro_fs/out > ro_fs.toml
  check output_on_read_only_fs 3 'output.dir = "ro_fs/out": cannot create it: Read-only file system' "$ripples" run ro_fs.toml
  # A disk that fills while writing: config.toml, bed.h5, run.h5 or run.xdmf, depending on the size.
  mkdir full && mount -t tmpfs -o size=4k tmpfs full && mounts+=("$work/full")
  # shellcheck disable=SC2059
  printf "$quick" "$fuzz/bed/rough.h5" 5 full/out > full.toml
  for size in 4k 12k 40k 100k; do
    rm -rf full/out
    mount -o remount,size=$size full
    check "disk_full_at_$size" 3 "full/out/(config\.toml|bed\.h5|run\.h5|run\.xdmf)[.a-z]*'?:? .*(cannot|No space)|cannot write full/out/" "$ripples" run full.toml
  done
else
  skip output_on_read_only_fs "mount is not permitted here (needs root)"
  skip disk_full "mount is not permitted here (needs root): no tiny file system to fill"
fi
check config_to_dev_full 3 "stdout|No space|cannot write" bash -c '"$0" config "$1" > /dev/full' "$ripples" ok.toml
if [ "$(id -u)" -eq 0 ]; then
  mknod null_device c 1 3  # like /dev/null: a bed written "to" it must not replace the device
  check bed_onto_device 3 "null_device" "$ripples" bed "$data/cli/falling_grain.toml" -o null_device
  if [ ! -c null_device ]; then fail_case bed_onto_device "the device node was replaced by a regular file"; fi
else
  skip bed_onto_device "mknod needs root"
fi
check bed_into_missing_dir 3 "nodir/bed.h5" "$ripples" bed "$data/cli/falling_grain.toml" -o nodir/bed.h5

# ---- Bed files (bed.source = "file"): refused with exit 3 and a message naming the file.
# Beds and checkpoints carry an integrity header (magic, length, SHA-256) in their HDF5 user block,
# checked before HDF5 parses a byte (src/ripples/io/sealed_file.hpp, docs/reliability.md); a file
# edited with h5py is sealed again with fuzz/seal.py so that the checks behind the header run.
seal() { /usr/bin/python3 "$data/../../fuzz/seal.py" "$@"; }
flip_byte() {  # file, offset: xor 0xff into that byte, in place
  /usr/bin/python3 -c 'import sys; p, at = sys.argv[1], int(sys.argv[2]); b = bytearray(open(p, "rb").read()); b[at] ^= 0xff; open(p, "wb").write(b)' "$1" "$2"
}
size_of() { stat -c %s "$1"; }
bed_case() {  # name, bed file, regex
  # shellcheck disable=SC2059
  printf "$quick" "$2" 0.01 "out_$1" > "bed_$1.toml"
  check "bed_$1" 3 "$3" "$ripples" run "bed_$1.toml"
  if [ -e "out_$1/run.h5" ]; then fail_case "bed_$1" "a run started from a refused bed"; fi
}
bed_case missing "$work/missing.h5" "missing.h5': no such file"
: > empty.h5
bed_case empty "$work/empty.h5" "empty.h5': is empty \(0 bytes\), not a ripples bed file"
bed_case text "$data/cli/small_bed.toml" "small_bed.toml': was not written by ripples \(no ripples header\).*not an HDF5 file"
bed_case truncated_half "$fuzz/bed/rough_truncated_half.h5" "rough_truncated_half.h5': is truncated: 6960 of 13920 bytes"
bed_case truncated_2k "$fuzz/bed/rough_truncated_2k.h5" "rough_truncated_2k.h5': is truncated: 2048 of 13920 bytes"
bed_case superblock_only "$fuzz/bed/rough_superblock_only.h5" "rough_superblock_only.h5': is truncated: 608 of 13920 bytes"
rough_size=$(size_of "$fuzz/bed/rough.h5")
cp "$fuzz/bed/rough.h5" flipped_middle.h5 && flip_byte flipped_middle.h5 $((rough_size / 2))
bed_case flipped_byte_middle "$work/flipped_middle.h5" "flipped_middle.h5': is corrupt: checksum mismatch"
cp "$fuzz/bed/rough.h5" flipped_superblock.h5 && flip_byte flipped_superblock.h5 520  # HDF5's superblock version
bed_case flipped_byte_superblock "$work/flipped_superblock.h5" "flipped_superblock.h5': is corrupt: checksum mismatch"
cp "$fuzz/bed/rough.h5" flipped_header.h5 && flip_byte flipped_header.h5 40  # in the stored SHA-256
bed_case flipped_byte_header "$work/flipped_header.h5" "flipped_header.h5': is corrupt: checksum mismatch"
cp "$fuzz/bed/rough.h5" flipped_magic.h5 && flip_byte flipped_magic.h5 3
bed_case flipped_byte_magic "$work/flipped_magic.h5" "flipped_magic.h5': was not written by ripples \(no ripples header\)"
head -c $((rough_size - 1)) "$fuzz/bed/rough.h5" > truncated_1.h5
bed_case truncated_one_byte "$work/truncated_1.h5" "truncated_1.h5': is truncated: $((rough_size - 1)) of $rough_size bytes"
{ cat "$fuzz/bed/rough.h5"; printf 'x'; } > appended.h5  # the header's length is now wrong
bed_case wrong_length "$work/appended.h5" "appended.h5': is corrupt: $((rough_size + 1)) bytes, but its ripples header says $rough_size"
if /usr/bin/python3 -c "import h5py" 2>/dev/null; then
  /usr/bin/python3 - "$fuzz/bed/rough.h5" <<'PY'
import shutil, sys, h5py
shutil.copy(sys.argv[1], "nan.h5")
with h5py.File("nan.h5", "r+") as f:
    x = f["grains/x"][:]
    x[3] = float("nan")
    f["grains/x"][:] = x
shutil.copy(sys.argv[1], "version.h5")
with h5py.File("version.h5", "r+") as f:
    f.attrs["format_version"] = 2
with h5py.File("other.h5", "w") as f:
    f["x"] = [1.0, 2.0]
PY
  cp nan.h5 nan_unsealed.h5
  seal nan.h5 version.h5
  bed_case nan "$work/nan.h5" "nan.h5': /grains/x\[3\] is not finite"
  bed_case edited_not_sealed "$work/nan_unsealed.h5" "nan_unsealed.h5': is corrupt: checksum mismatch"
  bed_case format_version "$work/version.h5" "version.h5': format_version 2 is not supported"
  bed_case not_a_bed "$work/other.h5" "other.h5': was not written by ripples \(no ripples header\): an HDF5 file.*ripples bed CONFIG -o FILE"
else
  skip bed_nan "python3-h5py is not installed"
fi
# Found by fuzz/fuzz_bed (docs/reliability.md): a dataset that claims 2^53 grains, refused by the
# reader behind a valid header (the crasher sealed again); the crasher itself has no header.
bed_case huge_dataset "$fuzz/bed/huge_dims_bad_alloc_sealed.h5" "huge_dims_bad_alloc_sealed.h5'.*/grains/id claims"
bed_case huge_dataset_unsealed "$fuzz/crashes/bed/ours_huge_dims_bad_alloc.h5" "ours_huge_dims_bad_alloc.h5': was not written by ripples \(no ripples header\)"
# Found by fuzz/fuzz_bed: corrupt global heaps on which HDF5 1.10.8 itself crashes (SIGSEGV), loops
# forever or overlaps a memcpy (h5dump and h5py crash on them too). They have no ripples header,
# and any byte changed in a sealed file breaks its checksum: HDF5 never sees them.
bed_case hdf5_crash "$fuzz/crashes/bed/hdf5_vlen_string_segv.h5" "hdf5_vlen_string_segv.h5': was not written by ripples \(no ripples header\)"
bed_case hdf5_hang "$fuzz/crashes/bed/hdf5_vlen_string_hang.h5" "hdf5_vlen_string_hang.h5': was not written by ripples \(no ripples header\)"
bed_case hdf5_memcpy_overlap "$fuzz/crashes/bed/hdf5_vlen_string_memcpy_overlap.h5" "hdf5_vlen_string_memcpy_overlap.h5': was not written by ripples \(no ripples header\)"

# ---- Checkpoints (`ripples resume`): refused with exit 3 before run.h5 is touched.
# shellcheck disable=SC2059
printf "$quick" "$fuzz/bed/rough.h5" 0.02 ckpt_run > ckpt.toml
printf 'checkpoint_interval = 0.01\n' >> ckpt.toml
if check checkpoint_written 0 "done: " "$ripples" run ckpt.toml && [ -f ckpt_run/checkpoint.h5 ]; then
  ckpt_size=$(size_of ckpt_run/checkpoint.h5)
  resume_case() {  # name, regex, command that makes DIR/checkpoint.h5 from the good one (in $1's copy)
    local name=$1 expect=$2; shift 2
    rm -rf "ckpt_$name" && cp -r ckpt_run "ckpt_$name"
    (cd "ckpt_$name" && "$@") || { fail_case "checkpoint_$name" "cannot make the input"; return; }
    local before; before=$(md5sum < "ckpt_$name/run.h5")
    check "checkpoint_$name" 3 "$expect" "$ripples" resume "ckpt_$name" --duration 0.03
    if [ "$(md5sum < "ckpt_$name/run.h5")" != "$before" ]; then fail_case "checkpoint_$name" "run.h5 was changed"; fi
  }
  resume_case flipped_byte_middle "ckpt_flipped_byte_middle/checkpoint.h5': is corrupt: checksum mismatch" \
    flip_byte checkpoint.h5 $((ckpt_size / 2))
  resume_case flipped_byte_superblock "checkpoint.h5': is corrupt: checksum mismatch" flip_byte checkpoint.h5 530
  resume_case truncated "checkpoint.h5': is truncated: $((ckpt_size / 2)) of $ckpt_size bytes" \
    truncate -s $((ckpt_size / 2)) checkpoint.h5
  resume_case wrong_length "checkpoint.h5': is corrupt: $((ckpt_size + 7)) bytes, but its ripples header says $ckpt_size" \
    truncate -s $((ckpt_size + 7)) checkpoint.h5
  resume_case empty "checkpoint.h5': is empty \(0 bytes\), not a ripples checkpoint" truncate -s 0 checkpoint.h5
  resume_case unsealed "checkpoint.h5': was not written by ripples \(no ripples header\): an HDF5 file.*start the run again" \
    /usr/bin/python3 -c 'b = bytearray(open("checkpoint.h5", "rb").read()); b[:512] = bytes(512); open("checkpoint.h5", "wb").write(b)'
  resume_case a_bed "checkpoint.h5': not a ripples checkpoint" cp "$fuzz/bed/rough.h5" checkpoint.h5
  # The reference: the good checkpoint resumes.
  check checkpoint_resumes 0 "done: " "$ripples" resume ckpt_run --duration 0.03
  # A finished run resumed again with its own duration runs no step (its last step lands within
  # dt / 2 of time.duration, past it or before: not refused as "before the checkpoint").
  check resume_finished 0 "done: " "$ripples" resume ckpt_run
else
  fail_case checkpoint_cases "the run that writes the checkpoint failed"
fi

# ---- Sweep files and the studies' options: refused with exit 2 before anything runs, naming the
# key or the option (no run folder is made).
printf '[grid]\n"wind.u_star" = 4\n' > sw_scalar.toml
check sweep_grid_scalar 2 "sw_scalar.toml: grid.wind.u_star: expected a non-empty array of values" \
  "$ripples" sweep sw_scalar.toml -o sw_scalar
printf '[grid]\n"wind.u_star" = []\n' > sw_empty.toml
check sweep_grid_empty 2 "grid.wind.u_star: expected a non-empty array of values" "$ripples" sweep sw_empty.toml -o sw_empty
printf '[grid]\n"wind.nope" = [1]\n' > sw_key.toml
check sweep_unknown_key 2 "sweep run 000_nope=1: .*unknown key 'wind.nope'" "$ripples" sweep sw_key.toml -o sw_key
printf '[[run]]\n"domain.lx" = -1\n' > sw_range.toml
check sweep_out_of_range 2 "sweep run 000_lx=-1: .*domain.lx = -1: must be > 0" "$ripples" sweep sw_range.toml -o sw_range
printf 'jobs = 0\n[set]\n"time.duration" = 1\n' > sw_jobs.toml
check sweep_jobs 2 "sw_jobs.toml: jobs: expected an integer >= 1" "$ripples" sweep sw_jobs.toml -o sw_jobs
printf 'cases = "x.toml"\n' > sw_top.toml
check sweep_top_key 2 "unknown key 'cases' \\(allowed: case, jobs, set, grid, run\\)" "$ripples" sweep sw_top.toml -o sw_top
printf 'case = "missing.toml"\n' > sw_case.toml
check sweep_missing_case 2 "case file .*missing.toml: cannot read: no such file" "$ripples" sweep sw_case.toml -o sw_case
printf 'not toml [[' > sw_syntax.toml
check sweep_syntax 2 "sw_syntax.toml: TOML syntax error at line 1" "$ripples" sweep sw_syntax.toml -o sw_syntax
for d in sw_scalar sw_empty sw_key sw_range sw_jobs sw_top sw_case sw_syntax; do
  if [ -e "$d" ]; then fail_case "sweep_$d" "the refused sweep made its folder"; fi
done
check option_not_a_number 2 "Could not convert: --duration = abc" "$ripples" run --duration abc
check option_negative_duration 2 "time.duration = -5: must be >= 0" "$ripples" run --duration -5 -o neg
check option_nan_duration 2 "time.duration = nan: must be a finite number" "$ripples" run --duration nan -o nan
check option_jobs_not_a_number 2 "Could not convert: -j = x|--jobs" "$ripples" sweep sw_jobs.toml -o sw_j -j x
check threshold_one_wind 2 "give at least two values of --u-star" "$ripples" threshold -o th1 --u-star 4
check threshold_twice_one_wind 2 "--u-star lists 4 twice" "$ripples" threshold -o th2 --u-star 4 5 4
check threshold_negative_wind 2 "wind.u_star = -1: must be >= 0" "$ripples" threshold -o th3 --u-star -1 2
check dispersion_mode_zero 2 "bed.wavenumber_mode = 0: must be >= 1" "$ripples" dispersion -o di1 --modes 0 2 3
check dispersion_too_few_modes 2 "give at least three --modes" "$ripples" dispersion -o di2 --modes 2 3
for d in th1 th2 th3 di1 di2; do
  if [ -e "$d/summary.csv" ]; then fail_case "$d" "the refused study ran"; fi
done

# Threshold files (wind.threshold_file): missing, not one, or measured for another (s, R).
printf 'density_ratio = 500\nreynolds = 22\n' > th_nokey.toml
printf 'u_threshold = "a"\n' > th_type.toml
printf 'u_threshold = [1.3, 0.1]\ndensity_ratio = 100\nreynolds = 22\n' > th_other.toml
for f in th_nokey th_type th_other th_missing; do
  printf '[wind]\nu_star_over_threshold = 3\nthreshold_file = "%s.toml"\n[time]\nduration = 0.1\n' "$f" > "c_$f.toml"
done
check threshold_file_no_key 2 "th_nokey.toml\": not a threshold file \\(needs density_ratio, reynolds, u_threshold" \
  "$ripples" run c_th_nokey.toml -o o1
check threshold_file_wrong_type 2 "th_type.toml\": not a threshold file" "$ripples" run c_th_type.toml -o o2
check threshold_file_other_case 2 "measured at density_ratio = 100, reynolds = 22, but this case has density_ratio = 500" \
  "$ripples" run c_th_other.toml -o o3
check threshold_file_missing 2 "th_missing.toml: cannot read: no such file" "$ripples" run c_th_missing.toml -o o4

# Per-grain skins in a box too short for their cells: narrowed, said, and the run goes on.
printf '[domain]\nlx = 8\n[bed]\ncount = 30\n[neighbor]\nskin_max = 2\n[time]\nduration = 0.2\n[wind]\nenabled = false\n[output]\nsnapshot_interval = 0\n' > narrow.toml
check skin_max_narrowed 0 "neighbor.skin_max = 2 d narrowed to 1.467 d: the cell grid needs 3 columns" "$ripples" run narrow.toml -o narrow

# A given time.dt longer than the contact time of the grains themselves (explicit grains smaller
# than grain_size.diameter_min, which the configuration check alone cannot see): refused before a
# step, exit 2. (time.dt = 0.5 against the size distribution: tests/data/cli/bad/.)
printf '[domain]\nlx = 20\nheight = 20\nfloor = "flat"\n[bed]\nsource = "grains"\n[[bed.grain]]\ndiameter = 0.3\nx = 5\nz = 1\n[time]\ndt = 0.01\nduration = 1\n[wind]\nenabled = false\n' > small_grain_dt.toml
check small_grain_dt 2 "time.dt = 0.01 is longer than the contact time of the two lightest grains \\(t_c = 0.005387" \
  "$ripples" run small_grain_dt.toml -o small_grain_dt
if [ -e small_grain_dt/run.h5 ]; then fail_case small_grain_dt "a run file was written"; fi

echo "$((n - fail)) passed, $fail failed, $skipped skipped"
[ "$fail" -eq 0 ]
