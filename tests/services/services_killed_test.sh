#!/usr/bin/env bash
# A stabilizer process killed with SIGKILL in the middle of a run, once per
# policy of cosim.on_stabilizer_lost, one process per service on this host:
#   abort     the plant notices within its heartbeat lease (DDS liveliness,
#             100 ms) and ends the run; the record says who, when and after
#             how many ms; the controller does not wait for the dead
#             stabilizer's events
#   fallback  the plant's own CPSS (the same settings, stepped on every
#             state from step 0) answers from the step of the loss: the trace
#             is byte-identical to the in-process reference, no step missing
#             or twice
#   wait      a stabilizer restarted with the same id joins the run at the
#             step the plant waits at; the run ends stable, every step once,
#             identical to the reference up to the loss
# Then the other two services killed:
#   the plant     the controller fails the run within a second, naming the
#                 plant (its heartbeat), and the stabilizer returns to idle:
#                 a new plant serves the next run with it
#   the controller  the plant ends the run once the controller's
#                 participant is dropped (its 3 s lease), and both services
#                 serve the next run
# And the plant paused (SIGSTOP 0.5 s, its heartbeat lapses while it lives):
# the stabilizer keeps the run, which ends stable with the reference trace.
# Every process is bounded by `timeout`, every wait by a count.
set -euo pipefail
STABNET=$1
SCENARIO=$2
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
DOMAIN=53
CPSS="{kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, T3: 0, T4: 0, VSmax: 0.1, VSmin: -0.1}"

# The shipped co-simulation of disturbance (a), long enough (150,000 steps of
# 2 ms, several seconds of wall time) for a kill 2.5 s after the start to
# land inside the run.
make_scenario() {  # policy
  sed -e 's/^simulation: {t_end: 15, output_step: 0.01}/simulation: {t_end: 300, output_step: 0.01}/' \
      -e 's/^  exchange_step: 0.01 .*/  exchange_step: 0.002/' \
      -e "s/^cosim:/cosim:\n  on_stabilizer_lost: $1/" "$SCENARIO" > "$WORK/lost_$1.yaml"
  if [ "$1" = fallback ]; then sed -i "s/^  on_stabilizer_lost: fallback/&\n  fallback_stabilizer: $CPSS/" "$WORK/lost_$1.yaml"; fi
  grep -q "t_end: 300" "$WORK/lost_$1.yaml" && grep -q "exchange_step: 0.002" "$WORK/lost_$1.yaml" ||
    { echo "could not derive the test scenario from $SCENARIO"; exit 1; }
}

# Starts a plant, a CPSS stabilizer and `stabnet run --mode external`, kills
# the stabilizer (the stabnet process itself, not a `timeout` around it) 3 s
# after the start, optionally restarts it 0.5 s later, and waits for the run.
run_and_kill() {  # policy restart(0/1)
  local policy=$1 restart=$2 partition="lost-$1-$$"
  timeout 120 "$STABNET" plant --once --local --domain $DOMAIN --partition "$partition" --id lost-plant > "$WORK/$policy-plant.log" 2>&1 &
  pids+=($!)
  "$STABNET" stabilizer --kind cpss --local --domain $DOMAIN --partition "$partition" --id lost-cpss > "$WORK/$policy-stabilizer.log" 2>&1 &
  local victim=$!
  pids+=($victim)
  set +e
  timeout 120 "$STABNET" run "$WORK/lost_$policy.yaml" --mode external --local --domain $DOMAIN --partition "$partition" \
    --out "$WORK/$policy" > "$WORK/$policy-run.log" 2>&1 &
  local run=$!
  set -e
  # Discovery takes well under a second on this host; the run then lasts
  # several seconds.
  sleep 3
  if ! kill -0 $run 2>/dev/null; then echo "$policy: the run ended before the kill (too fast for this test)"; exit 1; fi
  kill -KILL $victim
  killed=$(date +%s.%N)
  if [ "$restart" = 1 ]; then
    sleep 0.5
    timeout 120 "$STABNET" stabilizer --kind cpss --once --local --domain $DOMAIN --partition "$partition" --id lost-cpss \
      > "$WORK/$policy-restarted.log" 2>&1 &
    pids+=($!)
  fi
  set +e
  wait $run
  rc=$?
  set -e
  ended=$(date +%s.%N)
  after_kill=$(python3 -c 'import sys; print(f"{float(sys.argv[1]) - float(sys.argv[2]):.2f}")' "$ended" "$killed")
  echo "$policy: run ended ${after_kill} s after the kill, exit code $rc"
  grep "^outcome" "$WORK/$policy-run.log" || true
}

reason_of() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["reason"])' "$WORK/$1/cosim_cpss_a_summary.json"; }

for p in abort fallback wait; do make_scenario $p; done
timeout 120 "$STABNET" run "$WORK/lost_abort.yaml" --mode direct --out "$WORK/direct" > /dev/null
reference="$WORK/direct/cosim_cpss_a.csv"

# --- abort -------------------------------------------------------------------
run_and_kill abort 0
[ "$rc" -eq 2 ] || { echo "abort: stabnet run should report an aborted run (exit code 2), got $rc"; exit 1; }
reason=$(reason_of abort)
echo "abort: reason: $reason"
echo "$reason" | grep -q "stabilizer 'lost-cpss' lost at step [0-9]* (t = [0-9.]* s): its DDS liveliness lease ran out [0-9]* ms after state" ||
  { echo "abort: the reason does not say which stabilizer was lost, when, and how soon"; exit 1; }
echo "$reason" | grep -q "on_stabilizer_lost: abort" || { echo "abort: the reason does not name the policy"; exit 1; }
detect_ms=$(echo "$reason" | sed -n 's/.*lease ran out \([0-9]*\) ms after.*/\1/p')
# The lease is 100 ms; on a loaded CI machine the figure may grow, but far
# from the 10 s stabilizer timeout that used to end such a run.
[ "$detect_ms" -le 1000 ] || { echo "abort: detected ${detect_ms} ms after the last state (lease 100 ms)"; exit 1; }
if python3 -c 'import sys; sys.exit(0 if float(sys.argv[1]) > 5 else 1)' "$after_kill"; then echo "abort: the run took ${after_kill} s to end after the kill (timeout 10 s)"; exit 1; fi
grep -q "none received: the process of lost-cpss was lost" "$WORK/abort-run.log" ||
  { echo "abort: the controller did not say that the dead stabilizer's events are missing"; exit 1; }
echo "abort: detected ${detect_ms} ms after the last state was sent, run over ${after_kill} s after the kill"

# --- fallback ----------------------------------------------------------------
run_and_kill fallback 0
[ "$rc" -eq 0 ] || { echo "fallback: the run should end stable (exit code 0), got $rc"; exit 1; }
reason=$(reason_of fallback)
echo "fallback: reason: $reason"
echo "$reason" | grep -q "the plant's fallback cpss answers for it from step [0-9]* to the end" ||
  { echo "fallback: the reason does not record the hand-over"; exit 1; }
cmp "$WORK/fallback/cosim_cpss_a.csv" "$reference"
echo "fallback: trace byte-identical to the in-process reference ($(wc -l < "$reference") rows)"

# --- wait (and a restarted stabilizer) -----------------------------------------
run_and_kill wait 1
[ "$rc" -eq 0 ] || { echo "wait: the run should end stable after the restart (exit code 0), got $rc"; exit 1; }
reason=$(reason_of wait)
echo "wait: reason: $reason"
echo "$reason" | grep -q "waiting up to 10 s" || { echo "wait: the reason does not record the loss"; exit 1; }
echo "$reason" | grep -q "answered again at step [0-9]*, [0-9.]* s after it was found lost" ||
  { echo "wait: the reason does not record the restarted stabilizer's return"; exit 1; }
lost_t=$(echo "$reason" | sed -n 's/.*lost at step [0-9]* (t = \([0-9.]*\) s).*/\1/p')
rows=$(wc -l < "$WORK/wait/cosim_cpss_a.csv")
[ "$rows" -eq "$(wc -l < "$reference")" ] || { echo "wait: $rows rows, the reference has $(wc -l < "$reference")"; exit 1; }
# Every step once and in order: the time column advances by one exchange step.
awk -F, 'NR > 2 && ($1 - prev < 0.0019 || $1 - prev > 0.0021) { print "wait: step missing or twice at row " NR; exit 1 } NR > 1 { prev = $1 }' \
  "$WORK/wait/cosim_cpss_a.csv"
# Up to the loss the restarted run is the reference; after it a fresh CPSS
# (its filters at rest) drives the plant, so the two part.
cmp <(awk -F, -v t="$lost_t" 'NR == 1 || $1 < t' "$WORK/wait/cosim_cpss_a.csv") <(awk -F, -v t="$lost_t" 'NR == 1 || $1 < t' "$reference")
echo "wait: restarted stabilizer joined; every step once ($rows rows), identical to the reference up to t = $lost_t s"

# --- the plant killed ----------------------------------------------------------
partition="lost-plant-$$"
"$STABNET" plant --local --domain $DOMAIN --partition "$partition" --id dead-plant > "$WORK/plantkill-plant.log" 2>&1 &
victim=$!
pids+=($victim)
timeout 120 "$STABNET" stabilizer --kind cpss --local --domain $DOMAIN --partition "$partition" --id kept-cpss \
  > "$WORK/plantkill-stabilizer.log" 2>&1 &
pids+=($!)
set +e
timeout 120 "$STABNET" run "$WORK/lost_abort.yaml" --mode external --local --domain $DOMAIN --partition "$partition" \
  --out "$WORK/plantkill" > "$WORK/plantkill-run.log" 2>&1 &
run=$!
set -e
sleep 3
kill -0 $run 2>/dev/null || { echo "plant: the run ended before the kill"; exit 1; }
kill -KILL $victim
killed=$(date +%s.%N)
set +e
wait $run
rc=$?
set -e
after_kill=$(python3 -c 'import sys, time; print(f"{time.time() - float(sys.argv[1]):.2f}")' "$killed")
[ "$rc" -ne 0 ] || { echo "plant: the controller should fail the run"; exit 1; }
grep -q "plant dead-plant lost (its DDS heartbeat lease ran out) after step [0-9]*" "$WORK/plantkill-run.log" ||
  { echo "plant: the controller's error does not name the lost plant"; cat "$WORK/plantkill-run.log"; exit 1; }
if python3 -c 'import sys; sys.exit(0 if float(sys.argv[1]) > 5 else 1)' "$after_kill"; then
  echo "plant: the controller took ${after_kill} s to give up (it used to wait 60 s)"; exit 1
fi
timeout 120 "$STABNET" plant --once --local --domain $DOMAIN --partition "$partition" --id new-plant > "$WORK/plantkill-plant2.log" 2>&1 &
pids+=($!)
timeout 60 "$STABNET" run "$SCENARIO" --mode external --local --domain $DOMAIN --partition "$partition" --out "$WORK/plantkill2" \
  > "$WORK/plantkill-run2.log" 2>&1
grep -q "^outcome    stable" "$WORK/plantkill-run2.log" || { echo "plant: the next run did not complete"; exit 1; }
echo "plant killed: the controller failed the run ${after_kill} s after the kill naming it; the stabilizer served the next run"

# --- the controller killed -------------------------------------------------------
partition="lost-controller-$$"
timeout 120 "$STABNET" plant --local --domain $DOMAIN --partition "$partition" --id kept-plant > "$WORK/ctlkill-plant.log" 2>&1 &
pids+=($!)
timeout 120 "$STABNET" stabilizer --kind cpss --local --domain $DOMAIN --partition "$partition" --id kept-cpss2 \
  > "$WORK/ctlkill-stabilizer.log" 2>&1 &
pids+=($!)
# The default policy (wait): this part is about the controller.
"$STABNET" run "$WORK/lost_wait.yaml" --mode external --local --domain $DOMAIN --partition "$partition" \
  --out "$WORK/ctlkill" > "$WORK/ctlkill-run.log" 2>&1 &
victim=$!
pids+=($victim)
sleep 3
kill -KILL $victim
start=$(date +%s)
timeout 60 "$STABNET" run "$SCENARIO" --mode external --local --domain $DOMAIN --partition "$partition" --out "$WORK/ctlkill2" \
  > "$WORK/ctlkill-run2.log" 2>&1
grep -q "^outcome    stable" "$WORK/ctlkill-run2.log" || { echo "controller: the next run did not complete"; exit 1; }
cmp "$WORK/ctlkill2/cosim_cpss_a.csv" <(timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/ctlkill-direct" > /dev/null && cat "$WORK/ctlkill-direct/cosim_cpss_a.csv")
why="aborted: its controller left during the run (its DDS participant was removed or its lease ran out)"
grep -q "^run .*: $why" "$WORK/ctlkill-plant.log" ||
  { echo "controller: the plant's log does not say why the orphaned run ended"; cat "$WORK/ctlkill-plant.log"; exit 1; }
echo "controller killed: the plant ended the orphaned run ($why); the next run, $(( $(date +%s) - start )) s later, identical to the reference"

# --- the plant paused, not dead ------------------------------------------------
# SIGSTOP for 0.5 s: its heartbeat lease (100 ms) runs out while it is alive,
# as on a starved machine. The stabilizer must keep the run (it used to end
# it at once, and the plant, resumed, aborted it 10 s later: "stabilizer
# silent for 10 s"); the run ends stable with the reference's trace.
partition="paused-plant-$$"
timeout 120 "$STABNET" plant --once --local --domain $DOMAIN --partition "$partition" --id paused-plant > "$WORK/pause-plant.log" 2>&1 &
paused=$!
pids+=($paused)
timeout 120 "$STABNET" stabilizer --kind cpss --once --local --domain $DOMAIN --partition "$partition" --id paused-cpss \
  > "$WORK/pause-stabilizer.log" 2>&1 &
pids+=($!)
set +e
timeout 120 "$STABNET" run "$WORK/lost_wait.yaml" --mode external --local --domain $DOMAIN --partition "$partition" \
  --out "$WORK/pause" > "$WORK/pause-run.log" 2>&1 &
run=$!
set -e
sleep 3
kill -0 $run 2>/dev/null || { echo "pause: the run ended before the pause"; exit 1; }
# The plant itself, not the timeout around it.
plant_pid=$(pgrep -P $paused)
kill -STOP "$plant_pid"
sleep 0.5
kill -CONT "$plant_pid"
set +e
wait $run
rc=$?
set -e
[ "$rc" -eq 0 ] || { echo "pause: the run should end stable after the pause, got exit code $rc"; cat "$WORK/pause-run.log"; exit 1; }
if grep -q "the run ended here" "$WORK/pause-stabilizer.log" "$WORK/pause-run.log"; then
  echo "pause: the stabilizer ended the run of a plant that was only paused"; cat "$WORK/pause-stabilizer.log"; exit 1
fi
cmp "$WORK/pause/cosim_cpss_a.csv" "$reference"
echo "plant paused 0.5 s: the run went on, trace byte-identical to the in-process reference ($(reason_of pause))"
