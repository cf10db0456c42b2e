#!/usr/bin/env bash
# Multi-process lockstep on this host: a plant process, a stabilizer process
# and a controller process find each other on DDS (shared memory and
# 127.0.0.1 only: --local) and the trajectory equals the in-process
# reference byte for byte. Then SIGTERM ends an idle service cleanly.
# Every process is bounded by `timeout` and killed on exit.
set -euo pipefail
STABNET=$1
SCENARIO=$2
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
PARTITION="mp-test-$$"
DOMAIN=23

timeout 60 "$STABNET" plant --once --local --domain $DOMAIN --partition "$PARTITION" --id mp-plant > "$WORK/plant.log" 2>&1 &
pids+=($!)
timeout 60 "$STABNET" stabilizer --kind cpss --once --local --domain $DOMAIN --partition "$PARTITION" --id mp-cpss > "$WORK/stabilizer.log" 2>&1 &
pids+=($!)
timeout 60 "$STABNET" run "$SCENARIO" --mode external --local --domain $DOMAIN --partition "$PARTITION" --out "$WORK/external"
timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct"
name=$(basename "$SCENARIO" .yaml)
cmp "$WORK/external/$name.csv" "$WORK/direct/$name.csv"
echo "multi-process trajectory identical to the in-process reference ($(wc -l < "$WORK/direct/$name.csv") rows)"
# The --once services must have ended by themselves.
for p in "${pids[@]}"; do
  if ! timeout 10 tail --pid="$p" -f /dev/null; then echo "a --once service did not exit"; exit 1; fi
done
pids=()

# Long-lived services: the same scenario run twice (the same run name) is
# two runs, each with its own run id on the wire; both equal the reference.
timeout 60 "$STABNET" plant --local --domain $DOMAIN --partition "$PARTITION-again" --id again-plant > "$WORK/plant-again.log" 2>&1 &
pids+=($!)
timeout 60 "$STABNET" stabilizer --kind cpss --local --domain $DOMAIN --partition "$PARTITION-again" --id again-cpss > "$WORK/stabilizer-again.log" 2>&1 &
pids+=($!)
for i in 1 2; do
  timeout 60 "$STABNET" run "$SCENARIO" --mode external --local --domain $DOMAIN --partition "$PARTITION-again" --out "$WORK/again$i" > "$WORK/again$i.log"
  cmp "$WORK/again$i/$name.csv" "$WORK/direct/$name.csv"
done
id1=$(grep -o '"dds_run_id": "[^"]*"' "$WORK/again1/${name}_summary.json")
id2=$(grep -o '"dds_run_id": "[^"]*"' "$WORK/again2/${name}_summary.json")
if [ -z "$id1" ] || [ "$id1" = "$id2" ]; then echo "the two runs did not get run ids of their own: $id1 / $id2"; exit 1; fi
echo "the same scenario twice on long-lived services: two runs ($id1, $id2), both identical to the reference"
for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
wait 2>/dev/null || true
pids=()

# SIGTERM: an idle service exits 0 within a few seconds.
timeout 30 "$STABNET" plant --local --domain $DOMAIN --partition "$PARTITION-term" --id term-plant > "$WORK/term.log" 2>&1 &
term=$!
pids+=($term)
sleep 1
kill -TERM $term
start=$(date +%s)
set +e
wait $term
rc=$?
set -e
pids=()
elapsed=$(( $(date +%s) - start ))
if [ $rc -ne 0 ] || [ $elapsed -gt 5 ]; then echo "SIGTERM: exit code $rc after ${elapsed}s"; cat "$WORK/term.log"; exit 1; fi
echo "SIGTERM: clean exit in ${elapsed}s"
