#!/usr/bin/env bash
# The figures the README quotes, as one JSON object on stdout:
#
#     tools/figures.sh > docs/figures.json
#
# Runs of the drift benchmark on simulated drives (nothing outside the repository is read):
# the default 30-minute mixed drive with seed 1 and 60 s outages; eight drives (seeds 1-8)
# pooled with 30, 60 and 120 s outages; and the same eight drives with 60 s outages for each
# reduced sensor set (`drives8_SENSORS`). Every key under "drift" is what
# `deadreckon drift --json` writes for that run. DEADRECKON names the binary to run
# (default: a release build of this repository). tests/golden/figures.rs runs this script and
# compares its output with docs/figures.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${DEADRECKON:-}"
if [ -z "$bin" ]; then
  cargo build --release --quiet
  bin=target/release/deadreckon
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

seed1="drift --outage 60"
drives8="drift --drives 8 --outage 30,60,120"
# shellcheck disable=SC2086 # the arguments are split on purpose
"$bin" $seed1 --json "$tmp/seed1.json" >/dev/null 2>&1
# shellcheck disable=SC2086
"$bin" $drives8 --json "$tmp/drives8.json" >/dev/null 2>&1

printf '{\n"generated_by": "tools/figures.sh",\n"drift": {\n'
printf '"seed1_60s": {"command": "deadreckon %s", "figures": %s},\n' "$seed1" "$(cat "$tmp/seed1.json")"
printf '"drives8": {"command": "deadreckon %s", "figures": %s},\n' "$drives8" "$(cat "$tmp/drives8.json")"
# The same eight drives with fewer sensors, 60 s outages: one key per sensor set.
sets="gnss,speed,gyro gnss,speed,compass gnss,speed,compass,accel gnss,gyro,compass,accel gnss,speed gnss"
last=${sets##* }
for s in $sets; do
  cmd="drift --drives 8 --outage 60 --sensors $s"
  # shellcheck disable=SC2086
  "$bin" $cmd --json "$tmp/$s.json" >/dev/null 2>&1
  sep=","
  [ "$s" = "$last" ] && sep=""
  printf '"drives8_%s": {"command": "deadreckon %s", "figures": %s}%s\n' "$s" "$cmd" "$(cat "$tmp/$s.json")" "$sep"
done
printf '}\n}\n'
