#!/usr/bin/env bash
# Another DDS implementation takes the stabilizer role: a Cyclone DDS
# program (tests/interop/cyclone_stabilizer.c, types from Cyclone's own IDL
# compiler on idl/stabnet.idl) against stabnet's Fast DDS plant and
# controller, over UDP on 127.0.0.1 only (Cyclone: loopback interface, no
# multicast, unicast discovery to 127.0.0.1; stabnet: --local).
#  1. As the "none" stabilizer (u = 0) the trajectory equals stabnet's
#     in-process run of the same scenario byte for byte.
#  2. With u(k) = 0.02 sin(0.05 k) every value it sent is the one the plant
#     applied over the next step, to the last bit.
#  3. A Cyclone DDS recorder of stabnet/plant_record, beside stabnet's own
#     controller, gets every state of that run, equal to the trace.
# Every process is bounded by `timeout` and killed on exit.
set -euo pipefail
STABNET=$1
CYCLONE_STABILIZER=$2
CYCLONE_RECORDER=$3
SCENARIO=$4
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
DOMAIN=27
source "$(dirname "$0")/cyclone_loopback.sh"  # CYCLONEDDS_URI: 127.0.0.1 only

# The scenario with the "none" stabilizer: the kind the Cyclone program announces.
sed 's/^  stabilizer: {kind: [a-z]*.*/  stabilizer: {kind: none}/; s/^name: .*/name: interop_none/' "$SCENARIO" > "$WORK/none.yaml"
grep -q "stabilizer: {kind: none}" "$WORK/none.yaml"

run_with_cyclone() {  # partition amplitude outdir [record]
  timeout 60 "$STABNET" plant --once --local --domain $DOMAIN --partition "$1" --id interop-plant > "$WORK/plant-$1.log" 2>&1 &
  pids+=($!)
  timeout 60 "$CYCLONE_STABILIZER" $DOMAIN "$1" cyclone-none none "$2" "$WORK/answers-$1.txt" > "$WORK/cyclone-$1.log" 2>&1 &
  local cyc=$!
  pids+=($cyc)
  if [ "${4:-}" = record ]; then
    timeout 60 "$CYCLONE_RECORDER" $DOMAIN "$1" "$WORK/recorded.txt" > "$WORK/recorder.log" 2>&1 &
    recorder=$!
    pids+=($recorder)
    # The record is volatile: start the run once the recorder has matched the plant.
    for _ in $(seq 200); do grep -q matched "$WORK/recorder.log" && break; sleep 0.1; done
    grep -q matched "$WORK/recorder.log"
  fi
  timeout 60 "$STABNET" run "$WORK/none.yaml" --mode external --local --domain $DOMAIN --partition "$1" --out "$3" > "$WORK/run-$1.log"
  grep -q "outcome    stable" "$WORK/run-$1.log"
  grep -q '"stabilizer_id": "cyclone-none"' "$3/interop_none_summary.json"
  timeout 10 tail --pid=$cyc -f /dev/null  # the Cyclone stabilizer ends by itself on the final state
  grep -q "ended, 1500 steps answered" "$WORK/cyclone-$1.log"
}

run_with_cyclone "interop-zero-$$" 0 "$WORK/zero"
timeout 60 "$STABNET" run "$WORK/none.yaml" --mode direct --out "$WORK/direct" > /dev/null
cmp "$WORK/zero/interop_none.csv" "$WORK/direct/interop_none.csv"
echo "Cyclone DDS stabilizer (none): trajectory identical to the in-process run ($(wc -l < "$WORK/direct/interop_none.csv") rows)"

run_with_cyclone "interop-sine-$$" 0.02 "$WORK/sine" record
# Row k+1 of the trace holds the UPSS applied over step k (its last column).
awk -F, 'NR > 2 { print NR - 3, $NF }' "$WORK/sine/interop_none.csv" | head -n 1500 > "$WORK/applied.txt"
[ "$(wc -l < "$WORK/answers-interop-sine-$$.txt")" -eq 1500 ]
cmp "$WORK/answers-interop-sine-$$.txt" "$WORK/applied.txt"
! cmp -s "$WORK/sine/interop_none.csv" "$WORK/direct/interop_none.csv"  # it did act on the plant
echo "Cyclone DDS stabilizer (sine): all 1500 values sent were applied by the Fast DDS plant, bit for bit"

# The Cyclone recorder's rows: the trace's columns without delta_deg (column 4).
timeout 10 tail --pid=$recorder -f /dev/null
grep -q "1501 rows" "$WORK/recorder.log"
awk -F, 'NR > 1 { printf "%d", NR - 2; for (i = 1; i <= NF; i++) if (i != 4) printf " %s", $i; printf "\n" }' "$WORK/sine/interop_none.csv" > "$WORK/trace_rows.txt"
cmp "$WORK/recorded.txt" "$WORK/trace_rows.txt"
echo "Cyclone DDS recorder: all $(wc -l < "$WORK/recorded.txt") states of the run, equal to the trace"
