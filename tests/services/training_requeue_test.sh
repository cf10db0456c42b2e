#!/usr/bin/env bash
# A neural stabilizer service killed (SIGKILL) while it trains the
# identifier for `stabnet orchestrate --mode external`: the orchestrator
# hears it through the service's heartbeat lease, re-queues the job on the
# other idle ann service, and the experiment completes; identifier.json
# names the lost service (training.requeued_after_lost), and the identifier
# is the one the embedded run trains (the same computation wherever it
# runs). One process per service on this host (--local). Every process is
# bounded by `timeout`, every wait by a count.
set -euo pipefail
STABNET=$1
SRC=$2
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
DOMAIN=59
PARTITION="requeue-$$-$RANDOM"
DDS=(--local --domain $DOMAIN --partition "$PARTITION")
S="$SRC/scenarios"
cat > "$WORK/short.yaml" <<YAML
experiment: training_requeue
description: identifier training re-queued when its service is killed
identification:
  scenario: $S/kharrazi2015_identification.yaml
  signal: {kind: multisine, band_low_Hz: 0.1, band_high_Hz: 3.0, min: -0.05, max: 0.05, sinusoids: 30, trials: 10}
# Long enough (several seconds) for the kill to land inside it.
identifier: {delays: 2, hidden: 10, restarts: 4, max_epochs: 1000}
controller:
  training: [$S/kharrazi2015_training.yaml]
  episodes: 1
  umax: 0.1
  variants:
    - {name: n1, horizon: 1, learning_rate: 0.05}
validation:
  scenarios: [$S/kharrazi2015_a.yaml]
  stabilizers:
    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}
    - {name: n1, kind: ann, variant: n1}
report: {baseline: cpss, candidate: n1}
seeds: [5]
YAML

timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode embedded --domain $DOMAIN --partition "$PARTITION-ref" \
  --out "$WORK/embedded" --no-figures > "$WORK/embedded.log" 2>&1

timeout 300 "$STABNET" plant "${DDS[@]}" --id rq-plant > "$WORK/plant.log" 2>&1 &
pids+=($!)
timeout 300 "$STABNET" stabilizer --kind cpss "${DDS[@]}" --id rq-cpss > "$WORK/cpss.log" 2>&1 &
pids+=($!)
declare -A ann_pid
for id in rq-ann-1 rq-ann-2; do
  # The stabnet process itself, not a `timeout` around it, is the one to kill.
  timeout 300 "$STABNET" stabilizer --kind ann "${DDS[@]}" --id $id > "$WORK/$id.log" 2>&1 &
  pids+=($!)
  ann_pid[$id]=$!
done
timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode external "${DDS[@]}" --out "$WORK/external" --no-figures \
  > "$WORK/orchestrate.log" 2>&1 &
orch=$!
pids+=($orch)

# Wait (at most 120 s) for the identifier job to go to a service, then kill that service.
victim=""
for _ in $(seq 1200); do
  victim=$(sed -n 's/.*identifier.*: training on service \(rq-ann-[12]\) over DDS.*/\1/p' "$WORK/orchestrate.log" | head -n 1)
  [ -n "$victim" ] && break
  kill -0 $orch 2>/dev/null || break
  sleep 0.1
done
[ -n "$victim" ] || { echo "the identifier job never went to an ann service"; exit 1; }
sleep 0.3
target=$(pgrep -P "${ann_pid[$victim]}" stabnet || true)
[ -n "$target" ] || { echo "no stabnet process under the timeout of $victim"; exit 1; }
kill -KILL "$target"
echo "killed $victim (pid $target) while it trained the identifier"
wait $orch
grep -q "training on service $victim over DDS" "$WORK/orchestrate.log"
grep -q "the service was lost before it answered (its heartbeat lease ran out); re-queued (attempt 2 of 3)" "$WORK/orchestrate.log" || {
  echo "no re-queue in the orchestrator's log"; exit 1; }
survivor=rq-ann-1
[ "$victim" = rq-ann-1 ] && survivor=rq-ann-2
grep -q "training on service $survivor over DDS" "$WORK/orchestrate.log"
grep -q "report .*report.html" "$WORK/orchestrate.log"
python3 - "$WORK/external/seed_5/identifier.json" "$WORK/embedded/seed_5/identifier.json" "$victim" "$survivor" <<'PY'
import json, sys
ext, emb = (json.load(open(p)) for p in sys.argv[1:3])
victim, survivor = sys.argv[3], sys.argv[4]
t = ext["training"]
if t.get("requeued_after_lost") != [victim]:
    sys.exit(f"identifier.json: training.requeued_after_lost is {t.get('requeued_after_lost')}, not ['{victim}']")
if t.get("trained_by") != survivor:
    sys.exit(f"identifier.json: trained_by {t.get('trained_by')}, not {survivor}")
def strip(j):
    if isinstance(j, dict):
        return {k: strip(v) for k, v in j.items() if k not in ("trained_by", "wall_s", "requeued_after_lost")}
    if isinstance(j, list):
        return [strip(v) for v in j]
    return j
if strip(ext) != strip(emb):
    sys.exit("the re-queued identifier differs from the embedded run's")
print(f"identifier job re-queued from {victim} (killed) to {survivor}; the identifier is the embedded run's")
PY
