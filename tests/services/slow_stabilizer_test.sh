#!/usr/bin/env bash
# A slow stabilizer: a stabilizer process that answers every 100th step
# 15 ms late (fault injection: stabnet stabilizer --answer-delay-ms 15
# --slow-every 100), against a plant process whose deadline is the exchange
# step (10 ms). The plant waits for every late answer (a lockstep), counts
# each such step as a deadline miss and records the slowest wait; the
# trajectory is byte-identical to the in-process reference. DDS: shared
# memory and 127.0.0.1 only, a partition of this run's own.
set -euo pipefail
STABNET=$1
SCENARIO=$2
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
PARTITION="slow-test-$$-$RANDOM"
DOMAIN=29
DELAY_MS=15
EVERY=100

timeout 120 "$STABNET" plant --once --local --domain $DOMAIN --partition "$PARTITION" --id slow-plant > "$WORK/plant.log" 2>&1 &
pids+=($!)
timeout 120 "$STABNET" stabilizer --kind cpss --once --local --domain $DOMAIN --partition "$PARTITION" --id slow-cpss \
  --answer-delay-ms $DELAY_MS --slow-every $EVERY > "$WORK/stabilizer.log" 2>&1 &
pids+=($!)
timeout 120 "$STABNET" run "$SCENARIO" --mode external --local --domain $DOMAIN --partition "$PARTITION" --out "$WORK/external" \
  > "$WORK/run.log"
timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null
name=$(basename "$SCENARIO" .yaml)
cmp "$WORK/external/$name.csv" "$WORK/direct/$name.csv"
grep -q "fault injection: every $EVERY. step answered $DELAY_MS ms late" "$WORK/stabilizer.log"
python3 - "$WORK/external/${name}_summary.json" "$WORK/direct/$name.csv" $DELAY_MS $EVERY <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
rows = sum(1 for _ in open(sys.argv[2])) - 1
delay_s, every = float(sys.argv[3]) / 1e3, int(sys.argv[4])
c = s["samples"]
steps = s["steps"]
slow = sum(1 for k in range(steps) if k % every == 0)  # the states answered late (the final state gets no answer)
problems = []
if s["outcome"] == "aborted":
    problems.append("the run was aborted: " + s["reason"])
if not 0.005 <= s["answer_deadline_s"] <= 0.02:
    problems.append(f"deadline {s['answer_deadline_s']} s, expected the exchange step")
# Every late step is a miss; other steps may miss on a loaded machine, but
# not most of them (then the count would mean nothing).
if not slow <= c["deadline_misses"] <= slow + steps // 4:
    problems.append(f"{c['deadline_misses']} deadline misses for {slow} steps answered {delay_s * 1e3:g} ms late of {steps}")
if not c["slowest_answer_s"] >= delay_s:
    problems.append(f"slowest answer {c['slowest_answer_s']} s, below the injected {delay_s} s")
if c["dropped_duplicate"] + c["dropped_stale"] + c["dropped_future"] + c["dropped_other_run"] + c["bad_values"] > 0:
    problems.append(f"samples dropped or replaced: {c}")
if problems:
    sys.exit("slow stabilizer: " + "; ".join(problems))
print(f"slow stabilizer: {slow} of {steps} steps answered {delay_s * 1e3:g} ms late; the plant counted "
      f"{c['deadline_misses']} deadline misses (slowest {c['slowest_answer_s'] * 1e3:.1f} ms), sent "
      f"{c['retransmitted_states']} states again meanwhile; trace identical to the reference ({rows} rows)")
PY
grep "^answers " "$WORK/run.log"
for p in "${pids[@]}"; do
  if ! timeout 10 tail --pid="$p" -f /dev/null; then echo "a --once service did not exit"; exit 1; fi
done
pids=()
