#!/bin/bash
# Wall time of `deadreckon replay` (release) on the time-fault logs of tests/hazards/time_faults.rs:
# the 10-minute simulated log with one `3999999.990,SPD,17.0` line a third of the way in, the
# clean log, the same log with a two-hour pause, and the 40 mutated logs. Prints each log's
# seconds, rows and reader summary, then the maximum over the mutated logs. BIN picks another binary (an older build, for a before/after).
#
#   cargo build --release && benches/time_faults.sh [DIR]
set -eu
dir=${1:-$(mktemp -d)}
bin=${BIN:-target/release/deadreckon}
limit=${LIMIT:-60}
DR_TIME_FAULT_LOGS=$dir cargo test -q --test hazards time_faults::write_time_fault_logs -- --ignored >/dev/null
max=0
for f in "$dir"/clean.log "$dir"/corrupt.log "$dir"/pause.log "$dir"/mutant-*.log; do
  /usr/bin/time -f %e -o "$f.time" timeout "$limit" "$bin" replay "$f" >"$f.csv" 2>"$f.err" || true
  s=$(tail -1 "$f.time")
  rows=$(( $(wc -l <"$f.csv") - 1 ))
  printf '%-16s %6s s %6d rows  %s\n' "$(basename "$f")" "$s" "$rows" \
    "$(grep '^summary:' "$f.err" | sed 's/ gnss_accepted.*//')"
  case "$(basename "$f")" in mutant-*) max=$(python3 -c "print(max($max, $s))");; esac
done
echo "max over the 40 mutated logs: $max s"
