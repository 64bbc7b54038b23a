#!/usr/bin/env bash
# Writes the fixed held-out set of independent drives into DIR (outside the repository).
#
#   tools/drives/make_heldout.sh DIR
#
# Nine configurations x three seeds (701, 702, 703); every drive is 20 minutes, 50 Hz
# sensors, 1 Hz GNSS, five 60 s outages, at the default place (Christchurch). One seed
# gives the same road, driving and sensor errors in every configuration, so the
# configurations of a seed differ only in what their options change. Each LOG gets
# LOG.json (settings, drawn errors, outage windows, the crate's --mount string); DIR gets
# MANIFEST.tsv (name, seed, config, SHA-256 of the log, the gen_drive.py options). See
# tools/drives/README.md.
set -euo pipefail

if [[ $# -ne 1 ]]; then
    echo "usage: $0 DIR" >&2
    exit 2
fi
dir=$1
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$dir"

SEEDS=(701 702 703)
COMMON=(--minutes 20 --sensor-hz 50 --gnss-hz 1 --outages 5 --outage-s 60)

# name | options (beyond COMMON)
CONFIGS=(
    "a-nmea|--gnss nmea"
    "b-fix|--gnss fix"
    "c-fix-late|--gnss fix --fix-delay-s 0.4"
    "d-nogyro|--gnss fix --sensors mag,acc,spd"
    "e-nogyro-iron|--gnss fix --sensors mag,acc,spd --hard-iron 15,-10,5"
    "f-noodo|--gnss fix --sensors mag,acc,gyr"
    "g-gnss-only|--gnss fix --sensors none"
    "h-loose-compass|--gnss fix --loose-compass"
    "i-phone-flipped|--gnss fix --mount phone-landscape --gyro-flip"
)

manifest="$dir/MANIFEST.tsv"
printf 'name\tseed\tconfig\tsha256\toptions\n' > "$manifest"
for seed in "${SEEDS[@]}"; do
    for entry in "${CONFIGS[@]}"; do
        cfg=${entry%%|*}
        opts=${entry#*|}
        name="$cfg-$seed"
        # shellcheck disable=SC2086
        python3 "$here/gen_drive.py" "${COMMON[@]}" $opts --seed "$seed" \
            --out "$dir/$name.log" 2> "$dir/$name.stderr"
        sum=$(sha256sum "$dir/$name.log" | cut -d' ' -f1)
        printf '%s\t%s\t%s\t%s\t%s\n' "$name" "$seed" "$cfg" "$sum" "${COMMON[*]} $opts" \
            >> "$manifest"
        echo "$name: $(tail -n 1 "$dir/$name.stderr")"
    done
done
