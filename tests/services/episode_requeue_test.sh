#!/usr/bin/env bash
# A neural stabilizer service killed (SIGKILL) in the middle of a training
# episode of the published 1-step controller (`stabnet orchestrate --mode
# external`): the plant hears it through the service's heartbeat lease and
# aborts the run, the orchestrator runs the episode again from the same
# starting weights on the other ann service, and the experiment completes.
# controller.json's episode says why it was run again (episodes[].requeued),
# and the controller is the one the embedded run trains (the same
# computation wherever it runs). One process per service on this host
# (--local). The ann services answer 4 ms late (fault injection), so that an
# episode of 1,200 steps lasts about 5 s and the kill lands inside it. Every
# process is bounded by `timeout`, every wait by a count.
set -euo pipefail
STABNET=$1
SRC=$2
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
DOMAIN=66
PARTITION="episode-requeue-$$-$RANDOM"
DDS=(--local --domain $DOMAIN --partition "$PARTITION")
S="$SRC/scenarios"
cat > "$WORK/short.yaml" <<YAML
experiment: episode_requeue
description: a 1-step controller training episode run again when its service is killed
identification:
  scenario: $S/kharrazi2015_identification.yaml
  signal: {kind: multisine, band_low_Hz: 0.1, band_high_Hz: 3.0, min: -0.05, max: 0.05, sinusoids: 30, trials: 10}
identifier: {delays: 2, hidden: 10, restarts: 1, max_epochs: 200}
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
report: {baseline: cpss}
seeds: [6]
YAML

timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode embedded --domain $DOMAIN --partition "$PARTITION-ref" \
  --out "$WORK/embedded" --no-figures > "$WORK/embedded.log" 2>&1

timeout 300 "$STABNET" plant "${DDS[@]}" --id eq-plant > "$WORK/plant.log" 2>&1 &
pids+=($!)
timeout 300 "$STABNET" stabilizer --kind cpss "${DDS[@]}" --id eq-cpss > "$WORK/cpss.log" 2>&1 &
pids+=($!)
declare -A ann_pid
for id in eq-ann-1 eq-ann-2; do
  # The stabnet process itself, not a `timeout` around it, is the one to kill.
  timeout 300 "$STABNET" stabilizer --kind ann "${DDS[@]}" --id $id --answer-delay-ms 4 --slow-every 1 > "$WORK/$id.log" 2>&1 &
  pids+=($!)
  ann_pid[$id]=$!
done
timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode external "${DDS[@]}" --out "$WORK/external" --no-figures \
  > "$WORK/orchestrate.log" 2>&1 &
orch=$!
pids+=($orch)

# Wait (at most 120 s) for an ann service to take the training episode's run, then kill it.
victim=""
for _ in $(seq 1200); do
  for id in eq-ann-1 eq-ann-2; do
    grep -q "^run train-6-n1-1@.*: prepared (ann, training episode)" "$WORK/$id.log" && victim=$id
  done
  [ -n "$victim" ] && break
  kill -0 $orch 2>/dev/null || break
  sleep 0.1
done
[ -n "$victim" ] || { echo "no ann service took the training episode"; exit 1; }
sleep 1
grep -q "^run train-6-n1-1@.*: finished" "$WORK/$victim.log" && { echo "the episode ended before the kill: make it longer"; exit 1; }
target=$(pgrep -P "${ann_pid[$victim]}" stabnet || true)
[ -n "$target" ] || { echo "no stabnet process under the timeout of $victim"; exit 1; }
kill -KILL "$target"
echo "killed $victim (pid $target) in the middle of the training episode"
wait $orch
survivor=eq-ann-1
[ "$victim" = eq-ann-1 ] && survivor=eq-ann-2
grep -q "episode run again (attempt 2 of 3)" "$WORK/orchestrate.log" || { echo "no re-run in the orchestrator's log"; exit 1; }
grep -q "^run train-6-n1-1-a2@.*: prepared (ann, training episode)" "$WORK/$survivor.log" || {
  echo "the survivor $survivor did not run the episode again"; exit 1; }
grep -q "^run train-6-n1-1-a2@.*: finished" "$WORK/$survivor.log"
grep -q "report .*report.html" "$WORK/orchestrate.log"
python3 - "$WORK/external/seed_6/n1/controller.json" "$WORK/embedded/seed_6/n1/controller.json" "$victim" <<'PY'
import json, sys
ext, emb = (json.load(open(p)) for p in sys.argv[1:3])
victim = sys.argv[3]
episodes = ext["training"]["episodes"]
why = episodes[0].get("requeued", [])
if len(why) != 1 or victim not in why[0]:
    sys.exit(f"controller.json: episodes[0].requeued is {why}, not one entry naming {victim}")
if any("requeued" in e for e in emb["training"]["episodes"]):
    sys.exit("the embedded run's episodes say they were run again")
del episodes[0]["requeued"]
if ext != emb:
    sys.exit("the controller trained in the episode run again differs from the embedded run's")
print(f"episode run again after {victim} was killed; the controller is the embedded run's")
PY
