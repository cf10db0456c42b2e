#!/usr/bin/env bash
# A stabilizer of another IDL layout: Fast DDS 2.9 matches topics by type
# name alone, so a service built from another version of idl/stabnet.idl is
# matched, and its samples are read with our layout. Here
# stabnet_rogue_layout_stabilizer (tests/services/rogue_layout.idl:
# StabilizerOutput with time_s and upss_pu swapped) answers every state
# under the id of the run's real CPSS, racing it for every step, with a
# constant output of 0.0123 pu (read with our layout: time_s = 0.0123,
# upss_pu = the step's time). Not 0.05 or any multiple of the exchange step:
# at the step whose time it equals, the swapped sample reads as a correct
# one (time and value both 0.05), i.e. a second stabilizer under the real
# one's id, which this check cannot and does not claim to catch. The plant must drop every such answer (its time is not
# its state's: dropped_inconsistent), say so in the run's result, and end on
# the trajectory of the in-process reference, byte for byte. DDS: shared
# memory and 127.0.0.1 only, a partition of this run's own.
set -euo pipefail
STABNET=$1
ROGUE=$2
QOS=$3
SCENARIO=$4
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
PARTITION="rogue-layout-$$-$RANDOM"
DOMAIN=63
ID=rogue-test-cpss

timeout 120 "$STABNET" plant --once --local --domain $DOMAIN --partition "$PARTITION" --id rogue-test-plant > "$WORK/plant.log" 2>&1 &
pids+=($!)
timeout 120 "$STABNET" stabilizer --kind cpss --once --local --domain $DOMAIN --partition "$PARTITION" --id $ID \
  > "$WORK/stabilizer.log" 2>&1 &
pids+=($!)
timeout 120 "$ROGUE" "$QOS" $DOMAIN "$PARTITION" $ID 0.0123 90 > "$WORK/rogue.log" 2>&1 &
rogue=$!
pids+=($rogue)
for _ in $(seq 100); do grep -q '^ready' "$WORK/rogue.log" && break; sleep 0.1; done
grep -q '^ready' "$WORK/rogue.log" || { echo "the rogue stabilizer did not start"; cat "$WORK/rogue.log"; exit 1; }
timeout 120 "$STABNET" run "$SCENARIO" --mode external --local --domain $DOMAIN --partition "$PARTITION" --out "$WORK/external" \
  > "$WORK/run.log"
timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null
timeout 30 tail --pid="$rogue" -f /dev/null || { echo "the rogue stabilizer did not end"; exit 1; }
name=$(basename "$SCENARIO" .yaml)
cmp "$WORK/external/$name.csv" "$WORK/direct/$name.csv" || { echo "the trace differs from the reference"; exit 1; }
python3 - "$WORK/external/${name}_summary.json" "$WORK/rogue.log" <<'PY'
import json, re, sys
s = json.load(open(sys.argv[1]))
rogue = open(sys.argv[2]).read()
m = re.search(r"rogue answered (\d+) states", rogue)
c = s["samples"]
problems = []
if not m or int(m.group(1)) < 100:
    problems.append("the rogue answered too few states to test anything: " + rogue.strip())
if c["dropped_inconsistent"] < 1:
    problems.append(f"no answer dropped as inconsistent: {c}")
if c["bad_values"] > 0:
    problems.append(f"{c['bad_values']} values replaced: an answer of the rogue was taken for a value")
if "another layout" not in s.get("reason", ""):
    problems.append("the result does not say what happened: " + repr(s.get("reason", "")))
if s["outcome"] != "stable":
    problems.append("outcome " + s["outcome"])
if problems:
    sys.exit("rogue layout: " + "; ".join(problems))
answered = int(m.group(1))
print(f"rogue layout: the rogue answered {answered} states; the plant dropped {c['dropped_inconsistent']} as inconsistent, "
      f"{c['dropped_stale']} as stale (they came after the real answer had closed the step) and "
      f"{c['dropped_duplicate']} as duplicates; trace identical to the reference")
print("result: " + s["reason"])
PY
for p in "${pids[@]}"; do
  if ! timeout 10 tail --pid="$p" -f /dev/null; then echo "a --once service did not exit"; exit 1; fi
done
pids=()
