#!/usr/bin/env bash
# Language speed against the peers, in one run: each program in
# benches/lang/ with rsx (release build), python3 and lua5.4 (when
# installed: `apt-get install lua5.4`). Best of 3 wall-clock runs; the
# printed results are checked to agree.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
RSX=target/release/rsx
best() {
  local best=""
  for _ in 1 2 3; do
    local t0 t1
    t0=$(date +%s.%N)
    "$@" > /tmp/rsx-bench.out
    t1=$(date +%s.%N)
    local d
    d=$(echo "$t1 - $t0" | bc)
    if [ -z "$best" ] || [ "$(echo "$d < $best" | bc)" = 1 ]; then best=$d; fi
  done
  printf "%.3f" "$best"
}
printf "%-8s %10s %10s %10s\n" program rsx python3 lua5.4
for p in fib loop lists maps; do
  r=$(best "$RSX" run "benches/lang/$p.rsx"); ro=$(cat /tmp/rsx-bench.out)
  py=$(best python3 "benches/lang/$p.py"); po=$(cat /tmp/rsx-bench.out)
  [ "$ro" = "$po" ] || { echo "$p: rsx printed '$ro', python3 '$po'" >&2; exit 1; }
  if command -v lua5.4 >/dev/null; then
    lu=$(best lua5.4 "benches/lang/$p.lua"); lo=$(cat /tmp/rsx-bench.out)
    [ "$(echo "$ro" | tr -s ' \t' ' ')" = "$(echo "$lo" | tr -s ' \t' ' ')" ] || { echo "$p: rsx '$ro', lua '$lo'" >&2; exit 1; }
  else
    lu="-"
  fi
  printf "%-8s %9ss %9ss %9ss\n" "$p" "$r" "$py" "$lu"
done
