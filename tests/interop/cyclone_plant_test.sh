#!/usr/bin/env bash
# Another DDS implementation takes the plant and controller roles: a Cyclone
# DDS program (tests/interop/cyclone_plant.c) prepares and drives stabnet's
# CPSS stabilizer service (Fast DDS, its own process) through 1500 lockstep
# steps of a synthetic speed signal, over UDP on 127.0.0.1 only. Every
# answer must equal the CPSS called in process on the same inputs, bit for
# bit (stabnet_cpss_replay), and the --once service must end by itself.
# Every process is bounded by `timeout` and killed on exit.
set -euo pipefail
STABNET=$1
CYCLONE_PLANT=$2
REPLAY=$3
SCENARIO=$4
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
DOMAIN=28
PARTITION="interop-plant-$$"
source "$(dirname "$0")/cyclone_loopback.sh"  # CYCLONEDDS_URI: 127.0.0.1 only

timeout 60 "$STABNET" stabilizer --kind cpss --once --local --domain $DOMAIN --partition "$PARTITION" --id interop-cpss > "$WORK/stabilizer.log" 2>&1 &
service=$!
pids+=($service)
timeout 60 "$CYCLONE_PLANT" $DOMAIN "$PARTITION" interop-cpss "$SCENARIO" 1500 "$WORK/record.txt" > "$WORK/plant.log" 2>&1
grep -q "ended, 1500 steps" "$WORK/plant.log"
[ "$(wc -l < "$WORK/record.txt")" -eq 1500 ]
"$REPLAY" "$SCENARIO" "$WORK/record.txt"
# The answers are not all zero: the CPSS acted on the signal.
awk '$6 != 0 { n++ } END { exit !(n > 1000) }' "$WORK/record.txt"
timeout 10 tail --pid=$service -f /dev/null  # the --once service ended by itself
echo "Cyclone DDS plant: 1500 answers of stabnet's CPSS service, identical to the CPSS in process ($(cat "$WORK/plant.log" | tail -1))"
