#!/usr/bin/env bash
# Each tests/data/cli/bad/*.toml must stop `ripples run` before any work with exit code 2 and a
# message matching its "# expect:" line; a missing file and a bad command line too.
set -u
ripples=$1 data=$2
fail=0 n=0
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
check() {  # name, expected regex, expected code, command...
  local name=$1 expect=$2 code=$3; shift 3
  n=$((n + 1))
  local out rc
  out=$(cd "$work" && "$@" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ]; then echo "FAIL $name: exit $rc, expected $code: $out"; fail=$((fail + 1)); return; fi
  if ! grep -qE -- "$expect" <<<"$out"; then echo "FAIL $name: message '$out' does not match '$expect'"; fail=$((fail + 1)); return; fi
  if [ -e "$work/out" ]; then echo "FAIL $name: output written before the check"; fail=$((fail + 1)); rm -rf "$work/out"; return; fi
  echo "ok   $name: $out"
}
for f in "$data"/cli/bad/*.toml; do
  expect=$(sed -n 's/^# expect: //p' "$f")
  check "$(basename "$f" .toml)" "$expect" 2 "$ripples" run "$f"
  check "$(basename "$f" .toml) (config)" "$expect" 2 "$ripples" config "$f"
done
check missing_file "nonexistent.toml: cannot read" 2 "$ripples" run nonexistent.toml
check directory "cannot read" 2 "$ripples" run "$data"
check bad_subcommand "subcommand|frobnicate" 2 "$ripples" frobnicate
check bad_option "--bogus" 2 "$ripples" run --bogus
printf '[output]\ndir = "/dev/null/x"\n[time]\nduration = 0.01\n' > "$work/unwritable.toml"
check unwritable_output 'output.dir = "/dev/null/x": cannot create it' 3 "$ripples" run "$work/unwritable.toml"
echo "$((n - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]
