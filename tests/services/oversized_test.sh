#!/usr/bin/env bash
# Sequences beyond the IDL's bounds, sent by a controller built with larger
# ones (stabnet_rogue_oversized_controller, tests/services/rogue_oversized.idl),
# to a plant and a CPSS service. Fast DDS 2.9's generated code does not check
# a received sequence against its bound, and the readers' payloads grow
# (PREALLOCATED_WITH_REALLOC), so both PREPAREs arrive, and both services
# once prepared for them. Now:
#  - a scenario of 262,495 bytes (the bound is 262,144) and one of 300,000:
#    both services refuse it (IDLE, the field and both sizes in the
#    message), before any parsing;
#  - nine stabilizer ids (the bound is 8): refused the same way;
# and then a legitimate run on the same services ends on the reference
# trajectory, byte for byte. DDS: shared memory and 127.0.0.1 only, a
# partition of this run's own.
set -euo pipefail
STABNET=$1
ROGUE=$2
QOS=$3
SCENARIO=$4
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
PARTITION="oversized-$$-$RANDOM"
DOMAIN=64
PLANT=oversized-plant
CPSS=oversized-cpss

timeout 120 "$STABNET" plant --local --domain $DOMAIN --partition "$PARTITION" --id $PLANT > "$WORK/plant.log" 2>&1 &
pids+=($!)
timeout 120 "$STABNET" stabilizer --kind cpss --local --domain $DOMAIN --partition "$PARTITION" --id $CPSS \
  > "$WORK/stabilizer.log" 2>&1 &
pids+=($!)

rogue() {  # RUN_ID SCENARIO_BYTES IDS SECONDS
  timeout 40 "$ROGUE" "$QOS" $DOMAIN "$PARTITION" "$1" $PLANT $CPSS "$SCENARIO" "$2" "$3" "$4" > "$WORK/rogue-$1.log" 2>&1
  cat "$WORK/rogue-$1.log"
}
refused_by_both() {  # RUN_ID TEXT
  for id in $PLANT $CPSS; do
    grep -q "^status $id IDLE message: $2" "$WORK/rogue-$1.log" \
      || { echo "$id did not refuse run $1 naming '$2'"; exit 1; }
    if grep -q "^status $id READY" "$WORK/rogue-$1.log"; then echo "$id prepared for run $1"; exit 1; fi
  done
}

rogue over-bound 262495 1 5
refused_by_both over-bound "run_control.scenario_yaml: 262495 bytes, more than the protocol's bound of 262144"

rogue far-over-bound 300000 1 5
refused_by_both far-over-bound "run_control.scenario_yaml: 300000 bytes, more than the protocol's bound of 262144"

rogue nine-ids 0 9 5
refused_by_both nine-ids "run_control.stabilizer_ids: 9 ids, more than the protocol's bound of 8"

timeout 120 "$STABNET" run "$SCENARIO" --mode external --local --domain $DOMAIN --partition "$PARTITION" --out "$WORK/external" \
  > "$WORK/run.log"
timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null
name=$(basename "$SCENARIO" .yaml)
cmp "$WORK/external/$name.csv" "$WORK/direct/$name.csv" || { echo "the trace differs from the reference"; exit 1; }
echo "oversized: 262,495 and 300,000 bytes of scenario, 9 stabilizer ids: refused by both services; then a run: trace identical to the reference"
