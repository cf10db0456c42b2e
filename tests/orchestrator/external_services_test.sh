#!/usr/bin/env bash
# The orchestrator with every service in its own process: a plant and the
# none, cpss and ann stabilizers are started as separate `stabnet` processes
# (the ann one without a model: the trained models reach it over DDS), then
# `stabnet orchestrate --mode external` runs a shortened study through them.
# Its traces must equal the in-process (direct) run byte for byte, and a
# second session on the same services must give the same again.
# Then the orchestrator is killed in each of its phases, and the services
# must serve the next session with the same results.
# Shared memory and 127.0.0.1 only (--local); every process is bounded by
# `timeout` and killed on exit.
set -euo pipefail
STABNET=$1
SRC=$2
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
PARTITION="orch-ext-$$"
DOMAIN=26
DDS=(--local --domain $DOMAIN --partition "$PARTITION")

S="$SRC/scenarios"
cat > "$WORK/short.yaml" <<YAML
experiment: short_external
description: shortened study, every service in its own process
identification: {scenario: $S/kharrazi2015_identification.yaml}
identifier: {max_epochs: 30}
controller:
  training: [$S/kharrazi2015_training.yaml]
  episodes: 1
  variants: [{name: n1, horizon: 1}, {name: n10, horizon: 10, effort_weight: 0.1}]
validation:
  scenarios: [$S/kharrazi2015_a.yaml, $S/kharrazi2015_c.yaml]
  stabilizers:
    - {name: none, kind: none}
    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}
    - {name: n1, kind: ann, variant: n1}
    - {name: n10, kind: ann, variant: n10}
seeds: [5]
YAML

timeout 420 "$STABNET" plant "${DDS[@]}" --id ext-plant > "$WORK/plant.log" 2>&1 &
pids+=($!)
for kind in none cpss ann; do
  timeout 420 "$STABNET" stabilizer --kind $kind "${DDS[@]}" --id ext-$kind > "$WORK/stabilizer-$kind.log" 2>&1 &
  pids+=($!)
done
timeout 200 "$STABNET" orchestrate "$WORK/short.yaml" --mode external "${DDS[@]}" --out "$WORK/ext" --no-figures > "$WORK/orchestrate.log"
grep -q "report .*report.html" "$WORK/orchestrate.log"
grep -q '"via": "dds-external ext-plant + ext-ann"' "$WORK/ext/metrics.json"
# Phases 1-3 ran through the service processes too: the identification and
# the training episodes on ext-plant, the identifier trained by ext-ann (a
# training job), the controllers learnt inside ext-ann.
grep -q "identification.*over DDS" "$WORK/orchestrate.log"
grep -q "training on service ext-ann over DDS" "$WORK/orchestrate.log"
grep -q "episode 1 .*(over DDS)" "$WORK/orchestrate.log"
grep -q '"trained_by": "ext-ann"' "$WORK/ext/seed_5/identifier.json"
# ... with the same record and models as every phase in this process.
timeout 200 "$STABNET" orchestrate "$WORK/short.yaml" --mode direct --out "$WORK/scratch" --no-figures > "$WORK/scratch.log"
for f in identification.csv identifier_validation.csv n1/controller.json n10/controller.json n1/controller_training.csv; do
  cmp "$WORK/ext/seed_5/$f" "$WORK/scratch/seed_5/$f"
done
echo "phases over DDS give the in-process dataset and models byte for byte"
# The same experiment in-process, from the same trained models (phases reused).
cp -r "$WORK/ext" "$WORK/direct"
rm -rf "$WORK/direct/traces"
timeout 200 "$STABNET" orchestrate "$WORK/short.yaml" --mode direct --out "$WORK/direct" --no-figures > "$WORK/direct.log"
grep -q "phases reused" "$WORK/direct.log"
n=0
for f in "$WORK"/ext/traces/*.csv; do
  cmp "$f" "$WORK/direct/traces/$(basename "$f")"
  n=$((n + 1))
done
[ $n -eq 8 ] || { echo "expected 8 traces, got $n"; exit 1; }
echo "orchestrator over external service processes: $n runs, traces identical to the in-process runs"

# The same experiment again, a second session on the same long-lived
# services: its runs, training job and models get ids of their own (the
# services still hold the first session's commands, results and models,
# transient-local), so it runs as a new session, with the same results.
timeout 200 "$STABNET" orchestrate "$WORK/short.yaml" --mode external "${DDS[@]}" --out "$WORK/ext2" --no-figures > "$WORK/orchestrate2.log"
for f in identification.csv n1/controller.json n10/controller.json; do cmp "$WORK/ext/seed_5/$f" "$WORK/ext2/seed_5/$f"; done
for f in "$WORK"/ext/traces/*.csv; do cmp "$f" "$WORK/ext2/traces/$(basename "$f")"; done
echo "a second session on the same services: same dataset, models and traces"

# The orchestrator killed (SIGKILL) in the middle of a phase: in the
# identification run, in the identifier's training job on ext-ann, in a
# controller training episode, in the validation. Each time the services must
# end or finish what they were doing for it on their own and serve the next
# session, whose dataset, models and traces are those of the first session.
kill_orchestrator_at() {  # PATTERN LABEL: kill as soon as the log has PATTERN
  local log="$WORK/killed-$2.log" orch i
  "$STABNET" orchestrate "$WORK/short.yaml" --mode external "${DDS[@]}" --out "$WORK/killed-$2" --no-figures > "$log" 2>&1 &
  orch=$!
  pids+=($orch)
  for i in $(seq 1 3000); do  # at most 60 s
    grep -q -- "$1" "$log" && break
    kill -0 $orch 2> /dev/null || break
    sleep 0.02
  done
  kill -KILL $orch 2> /dev/null || true
  wait $orch 2> /dev/null || true
  grep -q -- "$1" "$log" || { echo "orchestrator killed: '$1' never came"; cat "$log"; exit 1; }
  if grep -q "^done" "$log"; then echo "orchestrator killed: the session ended before the kill ($2): the test proves nothing"; exit 1; fi
  local start=$SECONDS
  timeout 200 "$STABNET" orchestrate "$WORK/short.yaml" --mode external "${DDS[@]}" --out "$WORK/after-$2" --no-figures \
    > "$WORK/after-$2.log" 2>&1 || { echo "orchestrator killed ($2): the next session failed"; cat "$WORK/after-$2.log"; exit 1; }
  # The models' training records hold their wall time: everything else must be equal.
  for f in identification.csv identifier.json n1/controller.json n10/controller.json; do
    cmp <(grep -v '"wall_s"' "$WORK/ext/seed_5/$f") <(grep -v '"wall_s"' "$WORK/after-$2/seed_5/$f") ||
      { diff "$WORK/ext/seed_5/$f" "$WORK/after-$2/seed_5/$f" | head -20; echo "orchestrator killed ($2): $f differs"; exit 1; }
  done
  for f in "$WORK"/ext/traces/*.csv; do cmp "$f" "$WORK/after-$2/traces/$(basename "$f")"; done
  echo "orchestrator killed in $2 (last line before the kill: $(tail -1 "$log" | cut -c1-90)); the next session, $((SECONDS - start)) s, gave the same dataset, models and traces"
}
kill_orchestrator_at "identification seed 5: .* over DDS" identification
kill_orchestrator_at "training on service ext-ann over DDS" identifier-training
kill_orchestrator_at "n1 seed 5 episode 1 " controller-training  # after n1's episode, in n10's or just before
kill_orchestrator_at "validation .* 1/8 runs" validation

# Without an ann stabilizer service the experiment fails fast, saying what is missing and what is there.
kill -TERM "${pids[3]}"
wait "${pids[3]}" 2>/dev/null || true
set +e
timeout 100 "$STABNET" orchestrate "$WORK/short.yaml" --mode external "${DDS[@]}" --out "$WORK/ext" --no-figures > "$WORK/missing.log" 2>&1
rc=$?
set -e
if [ $rc -eq 0 ] || ! grep -q "missing on this domain and partition after 10 s: a stabilizer of kind 'ann'; services seen: .*ext-plant" "$WORK/missing.log"; then
  echo "a missing stabilizer kind was not reported (rc $rc)"; cat "$WORK/missing.log"; exit 1
fi
echo "missing kind reported: $(grep missing "$WORK/missing.log")"
