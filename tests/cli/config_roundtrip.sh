#!/usr/bin/env bash
# `ripples config` prints the full effective configuration; reading it back prints the same text.
set -eu
ripples=$1
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$ripples" config > "$work/a.toml"
"$ripples" config "$work/a.toml" > "$work/b.toml"
diff "$work/a.toml" "$work/b.toml"
for key in lx height floor kn gamma_n kt gamma_t mu dt steps_per_contact skin count seed dir; do
  grep -qE "^$key = " "$work/a.toml" || { echo "key $key missing from ripples config"; exit 1; }
done
echo "1 passed, 0 failed"
