#!/usr/bin/env bash
# The spin-up (wind.spin_up_u_star, wind.spin_up_time) and the no-transport warning, end to end on
# a small bed (500 grains over 40 d): from rest, u* = 3 (2.3 u_th) moves no sand and the run says
# so once it has blown for 50 sqrt(d/g); after a spin-up at u* = 8 the same wind carries sand and
# the last progress line shows its own u_*.
set -u
ripples=$1 data=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
base=$(sed -e 's/^u_star = 6$/u_star = 3/' -e 's/^duration = 20$/duration = 55/' -e 's/^progress_interval = 0$/progress_interval = 1/' "$data/cli/small_transport.toml")
printf '%s\n' "$base" > "$work/rest.toml"
printf '%s\n' "$base" | sed 's/^u_star = 3$/u_star = 3\nspin_up_u_star = 8\nspin_up_time = 15/' > "$work/spun.toml"
"$ripples" run "$work/rest.toml" -o "$work/rest" > "$work/rest.log" 2>&1 || { echo "FAIL: the run from rest failed"; cat "$work/rest.log"; exit 1; }
if grep -q "\[transport\] warning: q_s = .* has moved no sand" "$work/rest.log"; then
  echo "ok   from rest at u* = 3: $(grep '\[transport\] warning' "$work/rest.log" | cut -c1-100)..."
else
  echo "FAIL: no warning from the run that moved no sand"; grep "\[run\] t\|transport" "$work/rest.log"; fail=1
fi
"$ripples" run "$work/spun.toml" -o "$work/spun" > "$work/spun.log" 2>&1 || { echo "FAIL: the spun-up run failed"; cat "$work/spun.log"; exit 1; }
grep -q "after a spin-up at u_\* = 8 for 15 sqrt(d/g)" "$work/spun.log" || { echo "FAIL: the [wind] line does not name the spin-up"; fail=1; }
last=$(grep "^\[run\] t = " "$work/spun.log" | tail -1)
q=$(sed -n 's/.*| q_s \([-0-9.e+]*\)$/\1/p' <<<"$last")
if grep -q "| u_\* 3 |" <<<"$last" && awk -v q="$q" 'BEGIN { exit !(q > 0.05) }'; then
  echo "ok   after the spin-up: $last"
else
  echo "FAIL: after the spin-up, expected u_* 3 and q_s > 0.05: $last"; fail=1
fi
grep -q "\[transport\] warning" "$work/spun.log" && { echo "FAIL: the spun-up run warned"; fail=1; }
exit $fail
