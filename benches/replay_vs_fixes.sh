#!/bin/bash
# The replay target of issue 4: `deadreckon replay` against `deadreckon fixes` on the same
# one-hour log, user CPU time, runs interleaved (the machines are shared: a ratio within one
# run, and the minimum and median of each command).
#
#   cargo build --release && cargo run --release -p deadreckon-tools --bin make_bench_log -- /tmp/bench-1h.log
#   benches/replay_vs_fixes.sh /tmp/bench-1h.log [RUNS]
set -eu
log=${1:?usage: $0 LOG [RUNS]}
runs=${2:-12}
bin=${BIN:-target/release/deadreckon}
TIMEFORMAT=%3U
fixes=() replay=()
for _ in $(seq "$runs"); do
  fixes+=("$( { time "$bin" fixes "$log" >/dev/null 2>&1; } 2>&1 )")
  replay+=("$( { time "$bin" replay "$log" >/dev/null 2>&1; } 2>&1 )")
done
python3 - "${fixes[*]}" "${replay[*]}" <<'PY'
import statistics as st, sys
f = [float(x) for x in sys.argv[1].split()]
r = [float(x) for x in sys.argv[2].split()]
print(f"fixes  user s: min {min(f):.3f} median {st.median(f):.3f}")
print(f"replay user s: min {min(r):.3f} median {st.median(r):.3f}")
print(f"replay / fixes: {min(r) / min(f):.2f} (min / min), {st.median(r) / st.median(f):.2f} (median / median)")
print(f"real time / replay (1 h log): {3600 / min(r):.0f}x (min), {3600 / st.median(r):.0f}x (median)")
PY
