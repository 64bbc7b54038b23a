#!/usr/bin/env bash
# Cost per input of `live` against `replay` on the same log: instruction counts under
# callgrind (every thread), divided by the records read. Usage:
#   benches/live_cost.sh [MINUTES] [SCENARIO]
# Builds the release binary, simulates a drive, runs
#   deadreckon replay LOG > /dev/null
#   deadreckon live --in LOG --emit csv --out /dev/null
# (the same CSV rows, a file read as fast as it can be) and prints both and the ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
minutes="${1:-10}"
scenario="${2:-highway}"
cargo build --release --quiet
bin=target/release/deadreckon
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" simulate "$scenario" --minutes "$minutes" --seed 7 --out "$tmp/drive.log"
ir() {
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$@" >/dev/null 2>"$tmp/err" || { cat "$tmp/err"; exit 1; }
  grep -E "^summary:|^totals:" "$tmp/cg.out" | awk '{print $2}' | tail -1
}
replay_ir=$(ir "$bin" replay "$tmp/drive.log")
live_ir=$(ir "$bin" live --in "$tmp/drive.log" --emit csv --out /dev/null)
records=$("$bin" live --in "$tmp/drive.log" --emit csv --out /dev/null 2>&1 | tr ' ' '\n' | sed -n 's/^in0_records=//p')
awk -v r="$replay_ir" -v l="$live_ir" -v n="$records" 'BEGIN {
  printf "records %d\nreplay %.0f instructions (%.0f per record)\nlive   %.0f instructions (%.0f per record)\nlive/replay %.3f\n", n, r, r/n, l, l/n, l/r }'
